<?xml version="1.0" encoding="UTF-8"?>
<!-- The one source of SeatFloor.fmu's interface: build_fmu.py (build_floor)
     generates variables.h and parameters.h from it. Its output is named as
     the SeatSuspension input it connects to. Change the GUID whenever the
     interface changes. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="SeatFloor"
  guid="{3f0c9a52-8e1d-4b7a-9c64-5d2e7a1b0f31}"
  description="A floor acceleration signal for a co-simulation of SeatSuspension.fmu: the sum of four sines, a_floor = sum of amplitude_i sin(2 pi frequency_i (t - t_start) + phase_i), its value at each communication point (an SSP package feeds every master the same input with it)."
  author="seatfmu developers"
  version="0.1.0"
  license="MIT"
  generationTool="seatfmu build_fmu.py"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="SeatFloor"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="false"
    canGetAndSetFMUstate="false"
    canSerializeFMUstate="false"
    providesDirectionalDerivative="false">
    <SourceFiles>
      <File name="seat_floor.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusWarning" description="Warnings (always logged)"/>
    <Category name="logStatusError" description="Errors with their reason (always logged)"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>

  <ModelVariables>
    <!-- 1: the output -->
    <ScalarVariable name="a_floor" valueReference="0" causality="output" variability="continuous" initial="calculated"
      description="Floor vertical acceleration, positive up (SeatSuspension's input a_floor)">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 2 on: parameters -->
    <ScalarVariable name="amplitude_1" valueReference="10" causality="parameter" variability="fixed" initial="exact"
      description="Amplitude of floor component 1">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="frequency_1" valueReference="11" causality="parameter" variability="fixed" initial="exact"
      description="Frequency of floor component 1">
      <Real unit="Hz" start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="phase_1" valueReference="12" causality="parameter" variability="fixed" initial="exact"
      description="Phase of floor component 1 at the start time">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="amplitude_2" valueReference="13" causality="parameter" variability="fixed" initial="exact"
      description="Amplitude of floor component 2">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="frequency_2" valueReference="14" causality="parameter" variability="fixed" initial="exact"
      description="Frequency of floor component 2">
      <Real unit="Hz" start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="phase_2" valueReference="15" causality="parameter" variability="fixed" initial="exact"
      description="Phase of floor component 2 at the start time">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="amplitude_3" valueReference="16" causality="parameter" variability="fixed" initial="exact"
      description="Amplitude of floor component 3">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="frequency_3" valueReference="17" causality="parameter" variability="fixed" initial="exact"
      description="Frequency of floor component 3">
      <Real unit="Hz" start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="phase_3" valueReference="18" causality="parameter" variability="fixed" initial="exact"
      description="Phase of floor component 3 at the start time">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="amplitude_4" valueReference="19" causality="parameter" variability="fixed" initial="exact"
      description="Amplitude of floor component 4">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="frequency_4" valueReference="20" causality="parameter" variability="fixed" initial="exact"
      description="Frequency of floor component 4">
      <Real unit="Hz" start="1" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="phase_4" valueReference="21" causality="parameter" variability="fixed" initial="exact"
      description="Phase of floor component 4 at the start time">
      <Real unit="rad" start="0"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
