<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="PassiveQuarterCar" guid="{74f30c56-e923-44cd-8003-c07e38b9d518}" description="Passive 2-DOF quarter car, the paper's comparison (spring ks and damper c4 between m1 and m4; tyre k5, c_tire), exact first-order-hold solver" author="suspension project" version="0.1.0" generationTool="suspension-fmu 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="PassiveQuarterCar" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="PassiveQuarterCar" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
  <DefaultExperiment startTime="0.0" stopTime="2.0" tolerance="1e-8" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="x" valueReference="0" description="Road displacement under the tyre, up positive" causality="input" variability="continuous">
      <Real unit="m" displayUnit="mm" min="-10000.0" max="10000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="z" valueReference="1" description="Sprung-mass displacement from static equilibrium" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="z_dot" valueReference="2" description="Sprung-mass velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="z_ddot" valueReference="3" description="Sprung-mass acceleration" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2" displayUnit="g_n"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="y" valueReference="4" description="Unsprung-mass displacement from static equilibrium" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="y_dot" valueReference="5" description="Unsprung-mass velocity (a road jump changes it at once by c_tire*dx/m4)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="travel" valueReference="6" description="Suspension travel z - y" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="damper_force" valueReference="7" description="Damper force c4*(z_dot - y_dot)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="spring1_force" valueReference="8" description="Suspension spring force ks*(z - y) (the core's spring1_force)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="tire_force" valueReference="9" description="Dynamic tyre force k5*(y - x) + c_tire*(y_dot - x_dot), tension positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="m1" valueReference="10" description="Sprung mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" displayUnit="g" min="0.001" max="100000.0" start="200.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="m4" valueReference="11" description="Unsprung mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" displayUnit="g" min="0.001" max="100000.0" start="37.5"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="ks" valueReference="12" description="Suspension spring (not given by the paper: k1 = 5190 N/m like for like; k1 + k2 = 54240 N/m is the CS car's locked stiffness)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" displayUnit="N/mm" min="0.0" max="100000000.0" start="5190.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="c4" valueReference="13" description="Suspension damping" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" displayUnit="kN.s/m" min="0.0" max="1000000.0" start="1697.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="k5" valueReference="14" description="Tyre rate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" displayUnit="N/mm" min="0.0" max="100000000.0" start="270800.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="c_tire" valueReference="15" description="Tyre damping (not in the paper: 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" displayUnit="kN.s/m" min="0.0" max="1000000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="y_dot_shifted" valueReference="16" description="Continuous state y_dot - (c_tire/m4)*x: the wheel velocity the solver integrates (continuous across a road jump)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="der(z)" valueReference="17" description="Derivative of z" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s" derivative="2"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="der(z_dot)" valueReference="18" description="Derivative of z_dot" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" displayUnit="g_n" derivative="3"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="der(y)" valueReference="19" description="Derivative of y" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s" derivative="5"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="der(y_dot_shifted)" valueReference="20" description="Derivative of y_dot_shifted" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" displayUnit="g_n" derivative="17"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="tire_contact" valueReference="21" description="Tyre contact: 0 = bonded (the linear tyre, which pulls when the wheel would lift); 1 = slack (the wheel leaves the road instead of pulling; tire_force then reads the static load; in Model Exchange its contact switches are state events of the indicator tire_margin)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" displayUnit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="tire_margin" valueReference="22" description="Event indicator of the slack tyre (Model Exchange's one state event) [N]: on the road the tyre's compressive force, static load (m1 + m4)*g - tire_force (crosses 0 at lift-off); in the air max(k5*(y - x) - static load, tire_force - static load), how far the tyre is from pushing again (compressed, and its spring and damper force positive; crosses 0 downwards at landing). With the bonded tyre (tire_contact = 0) the static load, constant: it never crosses zero" causality="local" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="2"/>
      <Unknown index="3" dependencies="3"/>
      <Unknown index="4" dependencies="1 2 3 5 17"/>
      <Unknown index="5" dependencies="5"/>
      <Unknown index="6" dependencies="1 17"/>
      <Unknown index="7" dependencies="2 5"/>
      <Unknown index="8" dependencies="1 3 17"/>
      <Unknown index="9" dependencies="2 5"/>
      <Unknown index="10" dependencies="1 5 17"/>
    </Outputs>
    <Derivatives>
      <Unknown index="18" dependencies="3"/>
      <Unknown index="19" dependencies="1 2 3 5 17"/>
      <Unknown index="20" dependencies="1 17"/>
      <Unknown index="21" dependencies="1 2 3 5 17"/>
    </Derivatives>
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
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
