<?xml version="1.0" encoding="UTF-8"?>
<!-- The seat on a laboratory floor sine in libcosim (Open Simulation Platform):
     the FloorSine FMU's a_floor drives SeatSuspension's a_floor; the seat is
     the SIFRA seat (its preset's values) with the FMU's rigid 56.2 kg load.
     The FMUs' paths are relative to this file: run_osp.py puts both beside
     a copy of it and runs it with CosimExecution.from_osp_config_file. -->
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>0.001</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
    <Simulator name="floor" source="FloorSine.fmu">
      <InitialValues>
        <InitialValue variable="frequency"><Real value="2.0"/></InitialValue>
        <InitialValue variable="amplitude_pp"><Real value="0.025"/></InitialValue>
      </InitialValues>
    </Simulator>
    <Simulator name="seat" source="SeatSuspension.fmu">
      <InitialValues>
        <!-- the sifra preset (seatfmu/fmu/presets/sifra.ssv) where it differs from the start values -->
        <InitialValue variable="damper_mount"><Integer value="1"/></InitialValue>
        <InitialValue variable="ms"><Real value="10.0"/></InitialValue>
        <InitialValue variable="Kc"><Real value="82300.0"/></InitialValue>
        <InitialValue variable="Cc"><Real value="300.0"/></InitialValue>
        <InitialValue variable="K1A"><Real value="5300.0"/></InitialValue>
        <InitialValue variable="K1B_ext"><Real value="69000.0"/></InitialValue>
        <InitialValue variable="K1B_comp"><Real value="69000.0"/></InitialValue>
        <InitialValue variable="beta"><Real value="0.05"/></InitialValue>
        <InitialValue variable="theta"><Real value="1.22"/></InitialValue>
        <InitialValue variable="FCD"><Real value="15.0"/></InitialValue>
      </InitialValues>
    </Simulator>
  </Simulators>
  <Connections>
    <VariableConnection>
      <Variable simulator="floor" name="a_floor"/>
      <Variable simulator="seat" name="a_floor"/>
    </VariableConnection>
  </Connections>
</OspSystemStructure>
