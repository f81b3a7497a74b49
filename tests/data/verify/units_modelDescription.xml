<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Units" guid="{00000000-0000-0000-0000-000000000001}">
  <CoSimulation modelIdentifier="Units"/>
  <UnitDefinitions>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="g"><BaseUnit m="1" s="-2" factor="9.80665"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="ft/s2"/>
    <Unit name="mm"><BaseUnit m="1" factor="0.001"/></Unit>
  </UnitDefinitions>
  <ModelVariables>
    <ScalarVariable name="acc_si" valueReference="0" causality="output"><Real unit="m/s2"/></ScalarVariable>
    <ScalarVariable name="acc_g" valueReference="1" causality="output"><Real unit="g"/></ScalarVariable>
    <ScalarVariable name="force" valueReference="2" causality="output"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="acc_undefined" valueReference="3" causality="output"><Real unit="ft/s2"/></ScalarVariable>
    <ScalarVariable name="acc_plain" valueReference="4" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="travel_mm" valueReference="5" causality="output"><Real unit="mm"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure/>
</fmiModelDescription>
