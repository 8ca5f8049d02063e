<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="PassiveQuarterCar" instantiationToken="{8d3e98f9-7a75-1223-5a45-8fc092e18a32}" description="Passive 2-DOF quarter car, the paper's comparison (spring ks and damper c4 between m1 and m4; tyre k5, c_tire), exact first-order-hold solver" author="suspension project" version="0.1.0" generationTool="suspension-fmu 0.1.0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="PassiveQuarterCar" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="PassiveQuarterCar" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000.0"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
      <DisplayUnit name="1" factor="1.0"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Mode changes: instantiation, initialisation, termination, reset, FMU state"/>
    <Category name="logStatusWarning" description="Calls that return fmi3Warning"/>
    <Category name="logStatusDiscard" description="Calls that return fmi3Discard"/>
    <Category name="logStatusError" description="Calls that return fmi3Error, with the reason"/>
    <Category name="logStatusFatal" description="Calls that return fmi3Fatal"/>
    <Category name="logAll" description="Everything, including every fmi3DoStep"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="2.0" tolerance="1e-8" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000" description="Simulation time" causality="independent" variability="continuous" unit="s" displayUnit="ms"/>
    <Float64 name="x" valueReference="0" description="Road displacement under the tyre, up positive" causality="input" variability="continuous" unit="m" displayUnit="mm" min="-10000.0" max="10000.0" start="0.0"/>
    <Float64 name="z" valueReference="1" description="Sprung-mass displacement from static equilibrium" causality="output" variability="continuous" initial="calculated" unit="m" displayUnit="mm"/>
    <Float64 name="z_dot" valueReference="2" description="Sprung-mass velocity" causality="output" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s"/>
    <Float64 name="z_ddot" valueReference="3" description="Sprung-mass acceleration" causality="output" variability="continuous" initial="calculated" unit="m/s2" displayUnit="g_n"/>
    <Float64 name="y" valueReference="4" description="Unsprung-mass displacement from static equilibrium" causality="output" variability="continuous" initial="calculated" unit="m" displayUnit="mm"/>
    <Float64 name="y_dot" valueReference="5" description="Unsprung-mass velocity (a road jump changes it at once by c_tire*dx/m4)" causality="output" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s"/>
    <Float64 name="travel" valueReference="6" description="Suspension travel z - y" causality="output" variability="continuous" initial="calculated" unit="m" displayUnit="mm"/>
    <Float64 name="damper_force" valueReference="7" description="Damper force c4*(z_dot - y_dot)" causality="output" variability="continuous" initial="calculated" unit="N" displayUnit="kN"/>
    <Float64 name="spring1_force" valueReference="8" description="Suspension spring force ks*(z - y) (the core's spring1_force)" causality="output" variability="continuous" initial="calculated" unit="N" displayUnit="kN"/>
    <Float64 name="tire_force" valueReference="9" description="Dynamic tyre force k5*(y - x) + c_tire*(y_dot - x_dot), tension positive" causality="output" variability="continuous" initial="calculated" unit="N" displayUnit="kN"/>
    <Float64 name="m1" valueReference="10" description="Sprung mass" causality="parameter" variability="fixed" initial="exact" unit="kg" displayUnit="g" min="0.001" max="100000.0" start="200.0"/>
    <Float64 name="m4" valueReference="11" description="Unsprung mass" causality="parameter" variability="fixed" initial="exact" unit="kg" displayUnit="g" min="0.001" max="100000.0" start="37.5"/>
    <Float64 name="ks" valueReference="12" description="Suspension spring (not given by the paper: k1 = 5190 N/m like for like; k1 + k2 = 54240 N/m is the CS car's locked stiffness)" causality="parameter" variability="fixed" initial="exact" unit="N/m" displayUnit="N/mm" min="0.0" max="100000000.0" start="5190.0"/>
    <Float64 name="c4" valueReference="13" description="Suspension damping" causality="parameter" variability="fixed" initial="exact" unit="N.s/m" displayUnit="kN.s/m" min="0.0" max="1000000.0" start="1697.0"/>
    <Float64 name="k5" valueReference="14" description="Tyre rate" causality="parameter" variability="fixed" initial="exact" unit="N/m" displayUnit="N/mm" min="0.0" max="100000000.0" start="270800.0"/>
    <Float64 name="c_tire" valueReference="15" description="Tyre damping (not in the paper: 0)" causality="parameter" variability="fixed" initial="exact" unit="N.s/m" displayUnit="kN.s/m" min="0.0" max="1000000.0" start="0.0"/>
    <Float64 name="y_dot_shifted" valueReference="16" description="Continuous state y_dot - (c_tire/m4)*x: the wheel velocity the solver integrates (continuous across a road jump)" causality="local" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s"/>
    <Float64 name="der(z)" valueReference="17" description="Derivative of z" causality="local" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s" derivative="1"/>
    <Float64 name="der(z_dot)" valueReference="18" description="Derivative of z_dot" causality="local" variability="continuous" initial="calculated" unit="m/s2" displayUnit="g_n" derivative="2"/>
    <Float64 name="der(y)" valueReference="19" description="Derivative of y" causality="local" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s" derivative="4"/>
    <Float64 name="der(y_dot_shifted)" valueReference="20" description="Derivative of y_dot_shifted" causality="local" variability="continuous" initial="calculated" unit="m/s2" displayUnit="g_n" derivative="16"/>
    <Float64 name="tire_contact" valueReference="21" description="Tyre contact: 0 = bonded (the linear tyre, which pulls when the wheel would lift); 1 = slack (the wheel leaves the road instead of pulling; tire_force then reads the static load; in Model Exchange its contact switches are state events of the indicator tire_margin)" causality="parameter" variability="fixed" initial="exact" unit="1" displayUnit="1" min="0.0" max="1.0" start="0.0"/>
    <Float64 name="tire_margin" valueReference="22" description="Event indicator of the slack tyre (Model Exchange's one state event) [N]: on the road the tyre's compressive force, static load (m1 + m4)*g - tire_force (crosses 0 at lift-off); in the air max(k5*(y - x) - static load, tire_force - static load), how far the tyre is from pushing again (compressed, and its spring and damper force positive; crosses 0 downwards at landing). With the bonded tyre (tire_contact = 0) the static load, constant: it never crosses zero" causality="local" variability="continuous" initial="calculated" unit="N" displayUnit="kN"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies="1"/>
    <Output valueReference="2" dependencies="2"/>
    <Output valueReference="3" dependencies="0 1 2 4 16"/>
    <Output valueReference="4" dependencies="4"/>
    <Output valueReference="5" dependencies="0 16"/>
    <Output valueReference="6" dependencies="1 4"/>
    <Output valueReference="7" dependencies="0 2 16"/>
    <Output valueReference="8" dependencies="1 4"/>
    <Output valueReference="9" dependencies="0 4 16"/>
    <ContinuousStateDerivative valueReference="17" dependencies="2"/>
    <ContinuousStateDerivative valueReference="18" dependencies="0 1 2 4 16"/>
    <ContinuousStateDerivative valueReference="19" dependencies="0 16"/>
    <ContinuousStateDerivative valueReference="20" dependencies="0 1 2 4 16"/>
    <InitialUnknown valueReference="1"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="16"/>
    <InitialUnknown valueReference="17"/>
    <InitialUnknown valueReference="18"/>
    <InitialUnknown valueReference="19"/>
    <InitialUnknown valueReference="20"/>
    <EventIndicator valueReference="22"/>
  </ModelStructure>
</fmiModelDescription>
