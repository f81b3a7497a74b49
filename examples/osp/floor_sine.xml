<?xml version="1.0" encoding="UTF-8"?>
<!-- modelDescription.xml of the FloorSine FMU (floor_sine.c), built by run_osp.py. -->
<fmiModelDescription fmiVersion="2.0" modelName="FloorSine" guid="{6f2b0c1e-5d1a-4c3e-9a57-1f0e2b7c9d31}"
                     description="Laboratory floor sine: a_floor = -(2 pi f)^2 (pp/2) sin(2 pi f t)"
                     generationTool="seatfmu examples/osp" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="FloorSine" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <ScalarVariable name="a_floor" valueReference="0" causality="output" variability="continuous"
                    description="Floor vertical acceleration at the end of the step">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="frequency" valueReference="1" causality="parameter" variability="fixed"
                    description="Sine frequency">
      <Real unit="Hz" start="1.5" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="amplitude_pp" valueReference="2" causality="parameter" variability="fixed"
                    description="Floor displacement peak to peak">
      <Real unit="m" start="0.025" min="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1" dependencies="2 3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
