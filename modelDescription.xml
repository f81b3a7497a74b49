<?xml version="1.0" encoding="UTF-8"?>
<!-- The one source of the FMU's interface: build_fmu.py generates the C header
     of value references and the GUID from this file. Change the GUID whenever
     the interface changes. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="SeatSuspension"
  guid="{3f0c5d2e-8a41-4c6b-9e57-1d2b7a90c4e3}"
  description="Nonlinear driver seat suspension (spring with elastic bump stops, bleed/blow-off shock absorber on an inclined axis, stick-slip linkage friction, cushion; or a semi-active MR damper, or a force actuator beside the damper, with command inputs) carrying a rigid, 1-DOF or 2-DOF seated driver or a tree of up to six body masses, excited by the cab-floor vertical acceleration. After Y. Afework, Concordia University, 1991."
  author="seatfmu developers"
  version="0.2.0"
  license="MIT"
  generationTool="seatfmu build_fmu.py"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="SeatSuspension"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="false"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false">
    <!-- The one list of the C sources: build_fmu.py, fmpy's builder and the
         FMU's own CMakeLists.txt all read it from here. The FMI 3.0 FMU is
         built from the same list with fmi3_cosim.c for fmi2_cosim.c. -->
    <SourceFiles>
      <File name="fmi2_cosim.c"/>
      <File name="fmu_instance.c"/>
      <File name="fmu_vars.c"/>
      <File name="fmu_values.c"/>
      <File name="fmu_state.c"/>
      <File name="fmu_registry.c"/>
      <File name="model.c"/>
      <File name="body_tree.c"/>
      <File name="solver.c"/>
    </SourceFiles>
  </CoSimulation>

  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
    <Unit name="J"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="V"><BaseUnit kg="1" m="2" s="-3" A="-1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="Hz"><BaseUnit s="-1"/></Unit>
  </UnitDefinitions>


  <LogCategories>
    <Category name="logStatusWarning" description="Warnings (always logged)"/>
    <Category name="logStatusError" description="Errors with their reason (always logged)"/>
    <Category name="logEvents" description="Located mode switches: stick/slip, stop contact, damper stage"/>
    <Category name="logSolver" description="Integrator statistics per communication step"/>
    <Category name="logCalls" description="FMI function calls"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>

  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="a_floor" valueReference="0" causality="input" variability="continuous"
      description="Cab-floor vertical acceleration at the seat mounting, positive up">
      <Real unit="m/s2" start="0"/>
    </ScalarVariable>

    <!-- outputs: indices 2 to 20 -->
    <ScalarVariable name="a_seat" valueReference="1" causality="output" variability="continuous" initial="calculated"
      description="Seat acceleration at the driver-seat interface (on m0), positive up">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="a_suspension" valueReference="2" causality="output" variability="continuous" initial="calculated"
      description="Acceleration of the suspension (seat-frame) mass ms, positive up; equals a_floor while the friction locks the suspension">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="travel" valueReference="3" causality="output" variability="continuous" initial="calculated"
      description="Suspension travel x1 = z1 - z0 from mid-ride, positive = extension">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="travel_velocity" valueReference="4" causality="output" variability="continuous" initial="calculated"
      description="Suspension travel rate dx1/dt">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="cushion_deflection" valueReference="5" causality="output" variability="continuous" initial="calculated"
      description="Cushion deflection x2 = z2 - z1 from static equilibrium, negative = compressed further">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="body1_deflection" valueReference="6" causality="output" variability="continuous" initial="calculated"
      description="Deflection x3 = z3 - z2 of body mass m1 relative to m0; 0 for the rigid driver">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="body2_deflection" valueReference="7" causality="output" variability="continuous" initial="calculated"
      description="Deflection x4 = z4 - z2 of body mass m2 relative to m0; 0 unless the driver is two_dof">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="a_body1" valueReference="8" causality="output" variability="continuous" initial="calculated"
      description="Absolute acceleration of body mass m1; 0 for the rigid driver">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="a_body2" valueReference="9" causality="output" variability="continuous" initial="calculated"
      description="Absolute acceleration of body mass m2; 0 unless the driver is two_dof">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="F_spring" valueReference="10" causality="output" variability="continuous" initial="calculated"
      description="Suspension spring force including the bump stops, Fk (acts on ms as -Fk)">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="F_damper" valueReference="11" causality="output" variability="continuous" initial="calculated"
      description="Vertical component Fd of the shock-absorber force (acts on ms as -Fd)">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="F_friction" valueReference="12" causality="output" variability="continuous" initial="calculated"
      description="Linkage friction force Ff (acts on ms as -Ff); while locked, the force that holds the suspension">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="F_cushion" valueReference="13" causality="output" variability="continuous" initial="calculated"
      description="Cushion force Fc (acts on ms as +Fc and on m0 as -Fc)">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="F_suspension" valueReference="14" causality="output" variability="continuous" initial="calculated"
      description="Total suspension force Fs = Fk + Fd + Ff">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="damper_angle" valueReference="15" causality="output" variability="continuous" initial="calculated"
      description="Angle of the shock-absorber axis to the seat base">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="stop_contact" valueReference="200" causality="output" variability="discrete" initial="calculated"
      description="Bump-stop contact: -1 compression stop, 0 free travel, +1 extension stop">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="stop_impacts" valueReference="201" causality="output" variability="discrete" initial="calculated"
      description="Number of entries into either bump stop since the start">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="damper_stage" valueReference="202" causality="output" variability="discrete" initial="calculated"
      description="Shock-absorber stage: 0 bleed (|Vr| &lt;= Vs), 1 blow-off">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="friction_locked" valueReference="300" causality="output" variability="discrete" initial="calculated"
      description="True while static friction locks the suspension (it moves with the floor)">
      <Boolean/>
    </ScalarVariable>

    <!-- outputs of the body tree and contact element (added in 0.2) -->
    <ScalarVariable name="body3_deflection" valueReference="16" causality="output" variability="continuous" initial="calculated"
      description="Deflection of body mass 3 from its parent (body_tree only; 0 otherwise)">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="body4_deflection" valueReference="17" causality="output" variability="continuous" initial="calculated"
      description="Deflection of body mass 4 from its parent (body_tree only; 0 otherwise)">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="body5_deflection" valueReference="18" causality="output" variability="continuous" initial="calculated"
      description="Deflection of body mass 5 from its parent (body_tree only; 0 otherwise)">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="a_body3" valueReference="19" causality="output" variability="continuous" initial="calculated"
      description="Absolute acceleration of body mass 3 (body_tree only; 0 otherwise)">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="a_body4" valueReference="20" causality="output" variability="continuous" initial="calculated"
      description="Absolute acceleration of body mass 4 (body_tree only; 0 otherwise)">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="a_body5" valueReference="21" causality="output" variability="continuous" initial="calculated"
      description="Absolute acceleration of body mass 5 (body_tree only; 0 otherwise)">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="a_body0" valueReference="22" causality="output" variability="continuous" initial="calculated"
      description="Absolute acceleration of the mass m0 on the cushion; equals a_seat unless a contact element is set">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="contact_deflection" valueReference="23" causality="output" variability="continuous" initial="calculated"
      description="Deflection of the contact element, z(m0) minus the driver-seat interface point; 0 without a contact element">
      <Real unit="m"/>
    </ScalarVariable>

    <!-- parameters: start values = ISRI seat (thesis Table 4.3), rigid driver -->
    <ScalarVariable name="driver" valueReference="210" causality="parameter" variability="fixed" initial="exact"
      description="Seated-body model on the cushion. Codes: 1 = rigid (the rigid mass m0), 2 = one_dof (m0 with m1 on K1, C1), 3 = two_dof (m0 with m1 on K1, C1 and m2 on K2, C2, both hanging from m0), 4 = body_tree (m0 with body_count masses body_mass_i, each on body_k_i, body_c_i from its parent body_parent_i, and the contact element contact_k, contact_c)">
      <Integer start="1" min="1" max="4"/>
    </ScalarVariable>
    <ScalarVariable name="damper_mount" valueReference="211" causality="parameter" variability="fixed" initial="exact"
      description="How the shock-absorber axis is mounted. Codes: 1 = fixed_angle (behind-the-seat: damper angle theta constant), 2 = variable_angle (under-the-seat: theta = atan((MH + travel)/HD))">
      <Integer start="2" min="1" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="m0" valueReference="100" causality="parameter" variability="fixed" initial="exact"
      description="Mass on the cushion: the whole rigid driver load, or the frame (buttocks, legs) of a body model">
      <Real unit="kg" start="56.2" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="ms" valueReference="101" causality="parameter" variability="fixed" initial="exact"
      description="Suspension (seat-frame) mass">
      <Real unit="kg" start="15" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="m1" valueReference="102" causality="parameter" variability="fixed" initial="exact"
      description="Body mass m1 (upper body in one_dof, pelvis and abdomen in two_dof)">
      <Real unit="kg" start="29.25" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="m2" valueReference="103" causality="parameter" variability="fixed" initial="exact"
      description="Body mass m2 (head and chest, two_dof only)">
      <Real unit="kg" start="5.85" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="K1" valueReference="104" causality="parameter" variability="fixed" initial="exact"
      description="Body stiffness between m0 and m1">
      <Real unit="N/m" start="23297.7" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="C1" valueReference="105" causality="parameter" variability="fixed" initial="exact"
      description="Body damping between m0 and m1">
      <Real unit="N.s/m" start="364.7" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="K2" valueReference="106" causality="parameter" variability="fixed" initial="exact"
      description="Body stiffness between m0 and m2 (two_dof only)">
      <Real unit="N/m" start="14728.4" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="C2" valueReference="107" causality="parameter" variability="fixed" initial="exact"
      description="Body damping between m0 and m2 (two_dof only)">
      <Real unit="N.s/m" start="145.9" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Kc" valueReference="108" causality="parameter" variability="fixed" initial="exact"
      description="Cushion stiffness">
      <Real unit="N/m" start="70000" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Cc" valueReference="109" causality="parameter" variability="fixed" initial="exact"
      description="Cushion damping">
      <Real unit="N.s/m" start="150" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="K1A" valueReference="110" causality="parameter" variability="fixed" initial="exact"
      description="Suspension spring rate within the free travel">
      <Real unit="N/m" start="4900" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="K1B_ext" valueReference="111" causality="parameter" variability="fixed" initial="exact"
      description="Total suspension rate beyond the extension stop (travel &gt; beta)">
      <Real unit="N/m" start="10000" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="K1B_comp" valueReference="112" causality="parameter" variability="fixed" initial="exact"
      description="Total suspension rate beyond the compression stop (travel &lt; -beta)">
      <Real unit="N/m" start="10000" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="beta" valueReference="113" causality="parameter" variability="fixed" initial="exact"
      description="Half the free travel: the stops sit at travel = +beta and -beta">
      <Real unit="m" start="0.0375" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="114" causality="parameter" variability="fixed" initial="exact"
      description="Shock-absorber angle to the seat base (at mid-ride for the variable_angle mount)">
      <Real unit="rad" start="1.1" min="0" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="MH" valueReference="115" causality="parameter" variability="fixed" initial="exact"
      description="Vertical span of the shock absorber at mid-ride (variable_angle mount); our choice, not from the thesis">
      <Real unit="m" start="0.15" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="C1A" valueReference="116" causality="parameter" variability="fixed" initial="exact"
      description="Shock-absorber bleed damping (axial, |Vr| &lt;= Vs)">
      <Real unit="N.s/m" start="710" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="C1B" valueReference="117" causality="parameter" variability="fixed" initial="exact"
      description="Shock-absorber blow-off damping (axial, |Vr| &gt; Vs)">
      <Real unit="N.s/m" start="592" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="Vs" valueReference="118" causality="parameter" variability="fixed" initial="exact"
      description="Axial damper velocity at the bleed/blow-off transition">
      <Real unit="m/s" start="0.032" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="FCD" valueReference="119" causality="parameter" variability="fixed" initial="exact"
      description="Sliding (Coulomb) friction force of the linkage">
      <Real unit="N" start="20" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="stiction_ratio" valueReference="120" causality="parameter" variability="fixed" initial="exact"
      description="Static over sliding friction, at least 1: the suspension stays locked while the holding force is within stiction_ratio*FCD">
      <Real unit="1" start="1" min="1"/>
    </ScalarVariable>
    <ScalarVariable name="rtol" valueReference="121" causality="parameter" variability="fixed" initial="exact"
      description="Relative error tolerance of the internal adaptive Runge-Kutta integrator">
      <Real unit="1" start="1e-6" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="atol" valueReference="122" causality="parameter" variability="fixed" initial="exact"
      description="Absolute error tolerance of the internal integrator: the same number for every state, in m for the relative positions (suspension travel, m0 and each body mass relative to its parent, the contact interface point relative to the seat frame) and in m/s for their rates (unit 1: SI values of mixed units). Each state i has the error weight atol + rtol |y_i|">
      <Real unit="1" start="1e-9" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="max_internal_steps" valueReference="212" causality="parameter" variability="fixed" initial="exact"
      description="Cap on internal integrator steps (accepted and rejected, and mode switches) in one fmi2DoStep; exceeding it ends the step with fmi2Discard (the instance stays at the step's start, in the FMI 2.0 stepFailed state, so that a master can restore a saved state and retry with a shorter step). At most 1000000: a work budget that keeps the worst step within a few seconds">
      <Integer start="100000" min="1" max="1000000"/>
    </ScalarVariable>
    <!-- the body tree (driver = 4) and its contact element (added in 0.2) -->
    <ScalarVariable name="body_count" valueReference="213" causality="parameter" variability="fixed" initial="exact"
      description="Number of body masses hanging in the tree above m0 (driver = 4, body_tree, only)">
      <Integer start="0" min="0" max="5"/>
    </ScalarVariable>
    <ScalarVariable name="body_mass_1" valueReference="130" causality="parameter" variability="fixed" initial="exact"
      description="Body mass 1 of the tree (used when driver = 4 and body_count >= 1)">
      <Real unit="kg" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_parent_1" valueReference="214" causality="parameter" variability="fixed" initial="exact"
      description="Parent of body mass 1: 0 = m0">
      <Integer start="0" min="0" max="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_k_1" valueReference="135" causality="parameter" variability="fixed" initial="exact"
      description="Stiffness of the spring between body mass 1 and its parent">
      <Real unit="N/m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_c_1" valueReference="140" causality="parameter" variability="fixed" initial="exact"
      description="Damping between body mass 1 and its parent">
      <Real unit="N.s/m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_mass_2" valueReference="131" causality="parameter" variability="fixed" initial="exact"
      description="Body mass 2 of the tree (used when driver = 4 and body_count >= 2)">
      <Real unit="kg" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_parent_2" valueReference="215" causality="parameter" variability="fixed" initial="exact"
      description="Parent of body mass 2: 0 = m0, or an earlier body mass 1..1">
      <Integer start="0" min="0" max="1"/>
    </ScalarVariable>
    <ScalarVariable name="body_k_2" valueReference="136" causality="parameter" variability="fixed" initial="exact"
      description="Stiffness of the spring between body mass 2 and its parent">
      <Real unit="N/m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_c_2" valueReference="141" causality="parameter" variability="fixed" initial="exact"
      description="Damping between body mass 2 and its parent">
      <Real unit="N.s/m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_mass_3" valueReference="132" causality="parameter" variability="fixed" initial="exact"
      description="Body mass 3 of the tree (used when driver = 4 and body_count >= 3)">
      <Real unit="kg" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_parent_3" valueReference="216" causality="parameter" variability="fixed" initial="exact"
      description="Parent of body mass 3: 0 = m0, or an earlier body mass 1..2">
      <Integer start="0" min="0" max="2"/>
    </ScalarVariable>
    <ScalarVariable name="body_k_3" valueReference="137" causality="parameter" variability="fixed" initial="exact"
      description="Stiffness of the spring between body mass 3 and its parent">
      <Real unit="N/m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_c_3" valueReference="142" causality="parameter" variability="fixed" initial="exact"
      description="Damping between body mass 3 and its parent">
      <Real unit="N.s/m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_mass_4" valueReference="133" causality="parameter" variability="fixed" initial="exact"
      description="Body mass 4 of the tree (used when driver = 4 and body_count >= 4)">
      <Real unit="kg" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_parent_4" valueReference="217" causality="parameter" variability="fixed" initial="exact"
      description="Parent of body mass 4: 0 = m0, or an earlier body mass 1..3">
      <Integer start="0" min="0" max="3"/>
    </ScalarVariable>
    <ScalarVariable name="body_k_4" valueReference="138" causality="parameter" variability="fixed" initial="exact"
      description="Stiffness of the spring between body mass 4 and its parent">
      <Real unit="N/m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_c_4" valueReference="143" causality="parameter" variability="fixed" initial="exact"
      description="Damping between body mass 4 and its parent">
      <Real unit="N.s/m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_mass_5" valueReference="134" causality="parameter" variability="fixed" initial="exact"
      description="Body mass 5 of the tree (used when driver = 4 and body_count >= 5)">
      <Real unit="kg" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_parent_5" valueReference="218" causality="parameter" variability="fixed" initial="exact"
      description="Parent of body mass 5: 0 = m0, or an earlier body mass 1..4">
      <Integer start="0" min="0" max="4"/>
    </ScalarVariable>
    <ScalarVariable name="body_k_5" valueReference="139" causality="parameter" variability="fixed" initial="exact"
      description="Stiffness of the spring between body mass 5 and its parent">
      <Real unit="N/m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="body_c_5" valueReference="144" causality="parameter" variability="fixed" initial="exact"
      description="Damping between body mass 5 and its parent">
      <Real unit="N.s/m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="contact_k" valueReference="124" causality="parameter" variability="fixed" initial="exact"
      description="Stiffness of the contact element (buttock tissue) in series with the cushion, between the driver-seat interface point and m0 (body_tree only); 0 = none: the cushion acts on m0 directly">
      <Real unit="N/m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="contact_c" valueReference="125" causality="parameter" variability="fixed" initial="exact"
      description="Damping of the contact element in series with the cushion (body_tree only; used when contact_k > 0)">
      <Real unit="N.s/m" start="0" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="HD" valueReference="123" causality="calculatedParameter" variability="fixed" initial="calculated"
      description="Horizontal distance between the shock-absorber mounts, MH / tan(theta)">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- semi-active and active seats (added in 0.3, issue 28) -->
    <ScalarVariable name="damper_command" valueReference="24" causality="input" variability="continuous"
      description="Command of the MR damper (damper_model = 2): its normalised coil input, 0 (off) to 1 (full, mr_v_max); held over each communication step; outside 0..1 it saturates, as an amplifier does, and the step is counted in command_saturated">
      <Real unit="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="actuator_force" valueReference="25" causality="input" variability="continuous"
      description="Force command of the actuator (damper_model = 3), vertical, between the floor and the seat frame ms, positive pushing the seat up; held over each communication step; beyond +-actuator_force_max it saturates and the step is counted in command_saturated">
      <Real unit="N" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="v_floor" valueReference="26" causality="output" variability="continuous" initial="calculated"
      description="Cab-floor vertical velocity, the exact integral of a_floor from 0 at the start time (as an integrating sensor reads it: a floor acceleration with a mean drifts it)">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v_suspension" valueReference="27" causality="output" variability="continuous" initial="calculated"
      description="Absolute vertical velocity of the suspension (seat-frame) mass ms: v_floor + travel_velocity">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v_seat" valueReference="28" causality="output" variability="continuous" initial="calculated"
      description="Absolute vertical velocity of the seat at the driver-seat interface (where a_seat is taken), from v_floor">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="F_actuator" valueReference="29" causality="output" variability="continuous" initial="calculated"
      description="Actuator force on ms (vertical, positive up; the floor takes its reaction); 0 unless damper_model = 3; a force pushing further into the stop in contact fades to 0 over actuator_stop_depth">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="actuator_power" valueReference="30" causality="output" variability="continuous" initial="calculated"
      description="Mechanical power of the actuator, F_actuator * travel_velocity: positive while it does work on the seat, negative while it absorbs it">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="actuator_energy" valueReference="31" causality="output" variability="continuous" initial="calculated"
      description="Mechanical energy the actuator has delivered since the start, the integral of the positive part of actuator_power (what a drive without recuperation draws, before its losses)">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="damper_velocity" valueReference="32" causality="output" variability="continuous" initial="calculated"
      description="Velocity along the shock-absorber axis, Vr = travel_velocity * sin(damper_angle), positive extending">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="F_damper_axial" valueReference="33" causality="output" variability="continuous" initial="calculated"
      description="Shock-absorber force along its axis (passive or MR damper), positive resisting extension; F_damper is its vertical component">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="command_saturated" valueReference="203" causality="output" variability="discrete" initial="calculated"
      description="Number of communication steps so far whose command (damper_command with damper_model = 2, actuator_force with damper_model = 3) was outside its range and saturated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="damper_model" valueReference="219" causality="parameter" variability="fixed" initial="exact"
      description="Shock absorber. Codes: 1 = passive (the bleed/blow-off damper C1A, C1B, Vs), 2 = mr (semi-active magnetorheological damper, modified Bouc-Wen model of Spencer et al. 1997 with the coil's first-order lag, driven by damper_command; replaces the passive damper), 3 = active (force actuator driven by actuator_force, beside the passive damper)">
      <Integer start="1" min="1" max="3"/>
    </ScalarVariable>
    <ScalarVariable name="mr_c0a" valueReference="145" causality="parameter" variability="fixed" initial="exact"
      description="MR damper (modified Bouc-Wen): viscous damping c0 at zero command (Spencer et al. 1997: 21.0 N s/cm), before mr_force_scale">
      <Real unit="N.s/m" start="2100" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="mr_c0b" valueReference="146" causality="parameter" variability="fixed" initial="exact"
      description="MR damper: increase of c0 per volt of the filtered coil input (Spencer et al. 1997: 3.50 N s/cm/V), before mr_force_scale">
      <Real unit="N.s/m" start="350" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="mr_k0" valueReference="147" causality="parameter" variability="fixed" initial="exact"
      description="MR damper: stiffness k0 that controls the stiffness at large velocities (Spencer et al. 1997: 46.9 N/cm), before mr_force_scale">
      <Real unit="N/m" start="4690" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="mr_c1a" valueReference="148" causality="parameter" variability="fixed" initial="exact"
      description="MR damper: damping c1 for the roll-off at low velocity, at zero command (Spencer et al. 1997: 283 N s/cm), before mr_force_scale">
      <Real unit="N.s/m" start="28300" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="mr_c1b" valueReference="149" causality="parameter" variability="fixed" initial="exact"
      description="MR damper: increase of c1 per volt (Spencer et al. 1997: 2.95 N s/cm/V), before mr_force_scale">
      <Real unit="N.s/m" start="295" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="mr_k1" valueReference="150" causality="parameter" variability="fixed" initial="exact"
      description="MR damper: accumulator stiffness k1 (Spencer et al. 1997: 5.00 N/cm; its preload k1 x0 is part of the static equilibrium), before mr_force_scale">
      <Real unit="N/m" start="500" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="mr_alpha_a" valueReference="151" causality="parameter" variability="fixed" initial="exact"
      description="MR damper: Bouc-Wen gain alpha at zero command (Spencer et al. 1997: 140 N/cm), before mr_force_scale">
      <Real unit="N/m" start="14000" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="mr_alpha_b" valueReference="152" causality="parameter" variability="fixed" initial="exact"
      description="MR damper: increase of alpha per volt (Spencer et al. 1997: 695 N/cm/V), before mr_force_scale">
      <Real unit="N/m" start="69500" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="mr_gamma" valueReference="153" causality="parameter" variability="fixed" initial="exact"
      description="MR damper: Bouc-Wen shape parameter gamma (Spencer et al. 1997: 363 cm^-2), in m^-n">
      <Real unit="1" start="3630000" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="mr_beta" valueReference="154" causality="parameter" variability="fixed" initial="exact"
      description="MR damper: Bouc-Wen shape parameter beta (Spencer et al. 1997: 363 cm^-2), in m^-n">
      <Real unit="1" start="3630000" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="mr_A" valueReference="155" causality="parameter" variability="fixed" initial="exact"
      description="MR damper: Bouc-Wen parameter A (Spencer et al. 1997: 301)">
      <Real unit="1" start="301" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="mr_n" valueReference="220" causality="parameter" variability="fixed" initial="exact"
      description="MR damper: Bouc-Wen exponent n (Spencer et al. 1997: 2); an integer, so that |z|^n is exact on every CPU">
      <Integer start="2" min="1" max="4"/>
    </ScalarVariable>
    <ScalarVariable name="mr_eta" valueReference="156" causality="parameter" variability="fixed" initial="exact"
      description="MR damper: rate of the coil's first-order lag, du/dt = -mr_eta (u - v) (Spencer et al. 1997: 190 s^-1)">
      <Real unit="1/s" start="190" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="mr_v_max" valueReference="157" causality="parameter" variability="fixed" initial="exact"
      description="MR damper: coil input v at damper_command = 1 (Spencer et al. 1997 tested 0 to 2.25 V)">
      <Real unit="V" start="2.25" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="mr_force_scale" valueReference="158" causality="parameter" variability="fixed" initial="exact"
      description="MR damper: factor on every force coefficient (c0, c1, k0, k1, alpha), which scales the force and leaves the hysteresis shape: 0.25 brings Spencer's prototype (about 1.5 kN at full command) to a seat damper: in a 2.5 Hz, 1 cm sine (0.16 m/s peak) about the passive damper's force at zero command (110 N against 97 N) and 3.7 times it at full command">
      <Real unit="1" start="0.25" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="actuator_force_max" valueReference="159" causality="parameter" variability="fixed" initial="exact"
      description="Actuator (damper_model = 3): force limit; actuator_force beyond +-actuator_force_max saturates">
      <Real unit="N" start="1000" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="actuator_bandwidth" valueReference="160" causality="parameter" variability="fixed" initial="exact"
      description="Actuator: -3 dB bandwidth of its first-order force response to the command; 0 = ideal (the force follows the command at once: direct feedthrough)">
      <Real unit="Hz" start="20" min="0"/>
    </ScalarVariable>
    <ScalarVariable name="actuator_stop_depth" valueReference="161" causality="parameter" variability="fixed" initial="exact"
      description="Actuator: its stroke ends at the stops; a force pushing further into the stop in contact fades linearly to 0 over this depth of stop compression (a continuous force, so that a push against the stop settles instead of chattering at its edge)">
      <Real unit="m" start="0.002" min="0"/>
    </ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <!-- Absolute accelerations depend on the states only, so outputs have no
         direct feedthrough from a_floor. The exception is the locked
         (sticking) friction mode: the suspension then moves with the floor, so
         a_suspension = a_floor, and the holding friction force, the total
         suspension force and the lock flag itself depend on a_floor. With a
         contact element (body_tree) a_seat is the massless interface point's
         acceleration, which follows the suspension's through the cushion
         damping, so it too depends on a_floor while locked. The actuator's
         force (damper_model = 3) acts on ms at once when actuator_bandwidth
         = 0 (the command itself): the same outputs, and the actuator's force
         and power, depend on the input actuator_force. -->
    <Outputs>
      <Unknown index="2" dependencies="1 80" dependenciesKind="dependent dependent"/>
      <Unknown index="3" dependencies="1 80" dependenciesKind="dependent dependent"/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies="1 80" dependenciesKind="dependent dependent"/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies="1 80" dependenciesKind="dependent dependent"/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies="1 80" dependenciesKind="dependent dependent"/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="83" dependencies=""/>
      <Unknown index="84" dependencies="80" dependenciesKind="dependent"/>
      <Unknown index="85" dependencies="80" dependenciesKind="dependent"/>
      <Unknown index="86" dependencies=""/>
      <Unknown index="87" dependencies=""/>
      <Unknown index="88" dependencies=""/>
      <Unknown index="89" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="78"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
