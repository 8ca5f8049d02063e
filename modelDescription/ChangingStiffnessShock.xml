<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ChangingStiffnessShock" guid="{d9272ab6-2616-2457-2976-ecbb3f50dbbb}" description="Changing-stiffness shock absorber element (spring k1 in parallel with spring k2 - mass m3 - variable damper c1) between a chassis and a wheel mount, exact first-order-hold solver" author="suspension project" version="0.1.0" generationTool="suspension-fmu 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="ChangingStiffnessShock" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="ChangingStiffnessShock" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000.0"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000.0"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
      <DisplayUnit name="g_n" factor="0.10197162129779283"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
      <DisplayUnit name="g" factor="1000.0"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="kN" factor="0.001"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
      <DisplayUnit name="N/mm" factor="0.001"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
      <DisplayUnit name="kN.s/m" factor="0.001"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
      <DisplayUnit name="1" factor="1.0"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Mode changes: instantiation, initialisation, termination, reset, FMU state"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning"/>
    <Category name="logStatusDiscard" description="Calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Calls that return fmi2Error, with the reason"/>
    <Category name="logStatusFatal" description="Calls that return fmi2Fatal"/>
    <Category name="logAll" description="Everything, including every fmi2DoStep"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="1.0" tolerance="1e-8" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="c1" valueReference="0" description="Variable damper coefficient c1 (Table 2: 2239.2128 at 2 orifice openings); ignored while the parameter openings is not 0" causality="input" variability="continuous">
      <Real unit="N.s/m" displayUnit="kN.s/m" min="0.0" max="1000000.0" start="2239.2128"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="x_chassis" valueReference="1" description="Chassis mount displacement along the strut axis from the design position, up positive" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" min="-10000.0" max="10000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="v_chassis" valueReference="2" description="Chassis mount velocity along the strut axis" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="x_wheel" valueReference="3" description="Wheel mount displacement along the strut axis from the design position, up positive" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" min="-10000.0" max="10000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="v_wheel" valueReference="4" description="Wheel mount velocity along the strut axis" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="f_chassis" valueReference="5" description="Force on the chassis mount along the axis, up positive: -k1*travel - k2*(x_chassis - z1) + preload" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="f_wheel" valueReference="6" description="Force on the wheel mount along the axis, up positive: k1*travel + c1*(z1_dot - v_wheel) - preload" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="z1" valueReference="7" description="Displacement of m3" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="z1_dot" valueReference="8" description="Velocity of m3" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="damper_force" valueReference="9" description="Damper force c1*(z1_dot - v_wheel)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="travel" valueReference="10" description="Suspension travel x_chassis - x_wheel" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="m3" valueReference="11" description="Mass between spring 2 and damper 1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" displayUnit="g" min="0.001" max="100000.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="k1" valueReference="12" description="Peripheral (main) spring stiffness" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" displayUnit="N/mm" min="0.0" max="100000000.0" start="5190.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="k2" valueReference="13" description="Central spring stiffness" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" displayUnit="N/mm" min="0.0" max="100000000.0" start="49050.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="preload" valueReference="14" description="Main-spring force at the design position, compression positive (the static load it carries under gravity)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="der(z1)" valueReference="15" description="Derivative of z1" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s" derivative="8"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="der(z1_dot)" valueReference="16" description="Derivative of z1_dot" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" displayUnit="g_n" derivative="9"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="openings" valueReference="17" description="Orifice openings (Table 2): 0 = the damper is the input c1; 2, 4, 6, 8 or 10 = the damper is Table 2's c1 for that count for the whole run (the input c1 is then ignored)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" displayUnit="1" min="0.0" max="10.0" start="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies="2 4 8"/>
      <Unknown index="7" dependencies="1 2 4 5 9"/>
      <Unknown index="8" dependencies="8"/>
      <Unknown index="9" dependencies="9"/>
      <Unknown index="10" dependencies="1 5 9"/>
      <Unknown index="11" dependencies="2 4"/>
    </Outputs>
    <Derivatives>
      <Unknown index="16" dependencies="9"/>
      <Unknown index="17" dependencies="1 2 5 8 9"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
