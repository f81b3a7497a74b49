<?xml version="1.0" encoding="UTF-8"?>
<!-- The one source of SeatController.fmu's interface: build_fmu.py
     (build_controller) generates variables.h from it. Its inputs and outputs
     are named as the SeatSuspension variables they connect to. Change the
     GUID whenever the interface changes. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="SeatController"
  guid="{b6f1e0a4-5d2c-4f3e-8a71-2c9e4d6b8f10}"
  description="Sampled controller for a semi-active (MR) or active seat suspension: skyhook (on-off and continuous), groundhook, hybrid, and force-tracking skyhook for an actuator, with a sample time and a transport delay. Reads the seat's velocities (SeatSuspension outputs v_seat, travel_velocity, v_floor) and commands its damper_command or actuator_force."
  author="seatfmu developers"
  version="0.3.0"
  license="MIT"
  generationTool="seatfmu build_fmu.py"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="SeatController"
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
      <File name="seat_controller.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logStatusWarning" description="Warnings (always logged)"/>
    <Category name="logStatusError" description="Errors with their reason (always logged)"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>

  <ModelVariables>
    <!-- 1 to 3: inputs -->
    <ScalarVariable name="v_seat" valueReference="0" causality="input" variability="continuous"
      description="Absolute vertical velocity the skyhook acts on, positive up (SeatSuspension's v_seat, or v_suspension for the seat frame)">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="travel_velocity" valueReference="1" causality="input" variability="continuous"
      description="Suspension travel rate, positive extending (SeatSuspension's travel_velocity)">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="v_floor" valueReference="2" causality="input" variability="continuous"
      description="Floor vertical velocity, positive up, for the groundhook (SeatSuspension's v_floor)">
      <Real unit="m/s" start="0"/>
    </ScalarVariable>
    <!-- 4, 5: outputs -->
    <ScalarVariable name="damper_command" valueReference="3" causality="output" variability="discrete" initial="calculated"
      description="MR damper command 0..1 (laws 1 to 4; 0 with law 5); 0 until the first delayed sample arrives">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="actuator_force" valueReference="4" causality="output" variability="discrete" initial="calculated"
      description="Actuator force command, positive up (law 5: -c_sky v_seat; 0 with laws 1 to 4)">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- 6 on: parameters -->
    <ScalarVariable name="law" valueReference="100" causality="parameter" variability="fixed" initial="exact"
      description="Control law. Codes: 1 = skyhook_on_off (command 1 while v_seat travel_velocity &gt; 0, else 0), 2 = skyhook (continuous: the damping c_sky v_seat / travel_velocity where that is positive, over c_max, within 0..1), 3 = groundhook (continuous, on -v_floor with c_ground), 4 = hybrid (hybrid_ratio times the skyhook command plus the rest times the groundhook one), 5 = force_skyhook (actuator_force = -c_sky v_seat, for damper_model = 3)">
      <Integer start="1" min="1" max="5"/>
    </ScalarVariable>
    <ScalarVariable name="c_sky" valueReference="10" causality="parameter" variability="fixed" initial="exact"
      description="Skyhook damping coefficient">
      <Real unit="N.s/m" start="1500" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="c_ground" valueReference="11" causality="parameter" variability="fixed" initial="exact"
      description="Groundhook damping coefficient">
      <Real unit="N.s/m" start="1500" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="c_max" valueReference="12" causality="parameter" variability="fixed" initial="exact"
      description="Vertical damping the damper gives at full command: the continuous laws' command is the wanted damping over c_max">
      <Real unit="N.s/m" start="3000" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="hybrid_ratio" valueReference="13" causality="parameter" variability="fixed" initial="exact"
      description="Weight of the skyhook in the hybrid law (1 = skyhook, 0 = groundhook)">
      <Real unit="1" start="0.5" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="sample_time" valueReference="14" causality="parameter" variability="fixed" initial="exact"
      description="Sample period of the controller: it reads its inputs at the communication points on or after each multiple of sample_time from the start; 0 = at every communication point">
      <Real unit="s" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="delay" valueReference="15" causality="parameter" variability="fixed" initial="exact"
      description="Transport delay from a sample to its command at the outputs (a command becomes the output at the first communication point at least delay after its sample; besides it, a co-simulation adds one communication step)">
      <Real unit="s" start="0" min="0"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <!-- Sampled, without direct feedthrough: the outputs change only in
         fmi2DoStep, from inputs set before it. -->
    <Outputs>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
