<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="ChangingStiffnessQuarterCar" instantiationToken="{d0709b4f-e8e2-3726-b2ab-ad4edebc646c}" description="Changing-stiffness 3-DOF quarter car (spring k1 in parallel with spring k2 - mass m3 - variable damper c1; tyre k3, c2), exact first-order-hold solver" author="suspension project" version="0.1.0" generationTool="suspension-fmu 0.1.0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="ChangingStiffnessQuarterCar" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="ChangingStiffnessQuarterCar" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false" providesEvaluateDiscreteStates="false"/>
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
    <Float64 name="c1" valueReference="1" description="Variable damper coefficient c1 (Table 2: 2239.2128 at 2 orifice openings); ignored while the parameter openings is not 0" causality="input" variability="continuous" unit="N.s/m" displayUnit="kN.s/m" min="0.0" max="1000000.0" start="2239.2128"/>
    <Float64 name="z" valueReference="2" description="Sprung-mass displacement from static equilibrium" causality="output" variability="continuous" initial="calculated" unit="m" displayUnit="mm"/>
    <Float64 name="z_dot" valueReference="3" description="Sprung-mass velocity" causality="output" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s"/>
    <Float64 name="z_ddot" valueReference="4" description="Sprung-mass acceleration" causality="output" variability="continuous" initial="calculated" unit="m/s2" displayUnit="g_n"/>
    <Float64 name="y" valueReference="5" description="Unsprung-mass displacement from static equilibrium" causality="output" variability="continuous" initial="calculated" unit="m" displayUnit="mm"/>
    <Float64 name="y_dot" valueReference="6" description="Unsprung-mass velocity (a road jump changes it at once by c2*dx/m2)" causality="output" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s"/>
    <Float64 name="z1" valueReference="7" description="Displacement of the m3 point between spring 2 and damper 1" causality="output" variability="continuous" initial="calculated" unit="m" displayUnit="mm"/>
    <Float64 name="z1_dot" valueReference="8" description="Velocity of the m3 point" causality="output" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s"/>
    <Float64 name="travel" valueReference="9" description="Suspension travel z - y" causality="output" variability="continuous" initial="calculated" unit="m" displayUnit="mm"/>
    <Float64 name="damper_force" valueReference="10" description="Damper force c1*(z1_dot - y_dot)" causality="output" variability="continuous" initial="calculated" unit="N" displayUnit="kN"/>
    <Float64 name="spring1_force" valueReference="11" description="Main spring force k1*(z - y)" causality="output" variability="continuous" initial="calculated" unit="N" displayUnit="kN"/>
    <Float64 name="spring2_force" valueReference="12" description="Central spring force k2*(z - z1)" causality="output" variability="continuous" initial="calculated" unit="N" displayUnit="kN"/>
    <Float64 name="tire_force" valueReference="13" description="Dynamic tyre force k3*(y - x) + c2*(y_dot - x_dot), tension positive" causality="output" variability="continuous" initial="calculated" unit="N" displayUnit="kN"/>
    <Float64 name="m1" valueReference="14" description="Sprung mass" causality="parameter" variability="fixed" initial="exact" unit="kg" displayUnit="g" min="0.001" max="100000.0" start="200.0"/>
    <Float64 name="m2" valueReference="15" description="Unsprung mass" causality="parameter" variability="fixed" initial="exact" unit="kg" displayUnit="g" min="0.001" max="100000.0" start="12.0"/>
    <Float64 name="m3" valueReference="16" description="Mass between spring 2 and damper 1" causality="parameter" variability="fixed" initial="exact" unit="kg" displayUnit="g" min="0.001" max="100000.0" start="1.0"/>
    <Float64 name="k1" valueReference="17" description="Peripheral (main) spring stiffness" causality="parameter" variability="fixed" initial="exact" unit="N/m" displayUnit="N/mm" min="0.0" max="100000000.0" start="5190.0"/>
    <Float64 name="k2" valueReference="18" description="Central spring stiffness" causality="parameter" variability="fixed" initial="exact" unit="N/m" displayUnit="N/mm" min="0.0" max="100000000.0" start="49050.0"/>
    <Float64 name="k3" valueReference="19" description="Tyre rate" causality="parameter" variability="fixed" initial="exact" unit="N/m" displayUnit="N/mm" min="0.0" max="100000000.0" start="365600.0"/>
    <Float64 name="c2" valueReference="20" description="Tyre damping" causality="parameter" variability="fixed" initial="exact" unit="N.s/m" displayUnit="kN.s/m" min="0.0" max="1000000.0" start="100.0"/>
    <Float64 name="y_dot_shifted" valueReference="21" description="Continuous state y_dot - (c2/m2)*x: the wheel velocity the solver integrates (continuous across a road jump)" causality="local" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s"/>
    <Float64 name="der(z)" valueReference="22" description="Derivative of z" causality="local" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s" derivative="2"/>
    <Float64 name="der(z_dot)" valueReference="23" description="Derivative of z_dot" causality="local" variability="continuous" initial="calculated" unit="m/s2" displayUnit="g_n" derivative="3"/>
    <Float64 name="der(z1)" valueReference="24" description="Derivative of z1" causality="local" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s" derivative="7"/>
    <Float64 name="der(z1_dot)" valueReference="25" description="Derivative of z1_dot" causality="local" variability="continuous" initial="calculated" unit="m/s2" displayUnit="g_n" derivative="8"/>
    <Float64 name="der(y)" valueReference="26" description="Derivative of y" causality="local" variability="continuous" initial="calculated" unit="m/s" displayUnit="mm/s" derivative="5"/>
    <Float64 name="der(y_dot_shifted)" valueReference="27" description="Derivative of y_dot_shifted" causality="local" variability="continuous" initial="calculated" unit="m/s2" displayUnit="g_n" derivative="21"/>
    <Float64 name="openings" valueReference="28" description="Orifice openings (Table 2): 0 = the damper is the input c1; 2, 4, 6, 8 or 10 = the damper is Table 2's c1 for that count for the whole run (the input c1 is then ignored)" causality="parameter" variability="fixed" initial="exact" unit="1" displayUnit="1" min="0.0" max="10.0" start="0.0"/>
    <Float64 name="tire_contact" valueReference="29" description="Tyre contact: 0 = bonded (the paper's linear tyre, which pulls when the wheel would lift); 1 = slack (the wheel leaves the road instead of pulling; tire_force then reads the static load; in Model Exchange its contact switches are state events of the indicator tire_margin)" causality="parameter" variability="fixed" initial="exact" unit="1" displayUnit="1" min="0.0" max="1.0" start="0.0"/>
    <Float64 name="damper_points" valueReference="30" description="Damper law: 0 = linear, c1 (the paper's); n = 2..16 = the table of the first n points (damper_velocity_i, damper_force_i), piecewise linear, continued with the end slopes (the core's `table` law; the input c1 is then ignored, and the run uses the core's stiff nonlinear solver). FMI 3.0: the points are the arrays damper_table_velocity and damper_table_force" causality="parameter" variability="fixed" initial="exact" unit="1" displayUnit="1" min="0.0" max="16.0" start="0.0"/>
    <Float64 name="damper_table_velocity" valueReference="31" description="Damper table: velocities z1_dot - y_dot of the points (the first damper_points are used, strictly increasing)" causality="parameter" variability="fixed" initial="exact" unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="-1.0 -0.8666666666666667 -0.7333333333333334 -0.6 -0.4666666666666667 -0.33333333333333337 -0.19999999999999996 -0.06666666666666665 0.06666666666666665 0.19999999999999996 0.33333333333333326 0.46666666666666656 0.6000000000000001 0.7333333333333334 0.8666666666666667 1.0">
      <Dimension start="16"/>
    </Float64>
    <Float64 name="damper_table_force" valueReference="47" description="Damper table: forces at damper_table_velocity (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact" unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="-2239.2128 -1940.6510933333332 -1642.0893866666665 -1343.52768 -1044.9659733333333 -746.4042666666667 -447.8425599999999 -149.28085333333328 149.28085333333328 447.8425599999999 746.4042666666664 1044.965973333333 1343.5276800000001 1642.0893866666665 1940.6510933333332 2239.2128">
      <Dimension start="16"/>
    </Float64>
    <Float64 name="stops" valueReference="63" description="Travel stops: 0 = none (the paper's); 1 = elastic stops beyond stop_compression and stop_rebound of travel z - y (the core's [changing_stiffness.stops]; the run uses the core's stiff nonlinear solver)" causality="parameter" variability="fixed" initial="exact" unit="1" displayUnit="1" min="0.0" max="1.0" start="0.0"/>
    <Float64 name="stop_compression" valueReference="64" description="Travel stops: clearance in compression (travel below the static position), &gt; 0" causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="mm" min="-10000.0" max="10000.0" start="0.05"/>
    <Float64 name="stop_rebound" valueReference="65" description="Travel stops: clearance in rebound (travel above the static position), &gt; 0" causality="parameter" variability="fixed" initial="exact" unit="m" displayUnit="mm" min="-10000.0" max="10000.0" start="0.05"/>
    <Float64 name="stop_stiffness" valueReference="66" description="Travel stops: stiffness beyond the clearances" causality="parameter" variability="fixed" initial="exact" unit="N/m" displayUnit="N/mm" min="0.0" max="100000000.0" start="100000.0"/>
    <Float64 name="tire_margin" valueReference="67" description="Event indicator of the slack tyre (Model Exchange's one state event) [N]: on the road the tyre's compressive force, static load - tire_force (crosses 0 at lift-off); in the air max(tyre spring force - static load, tire_force - static load), how far the tyre is from pushing again (compressed, and its spring and damper force positive; crosses 0 downwards at landing). With the bonded tyre (tire_contact = 0) the static load, constant: it never crosses zero" causality="local" variability="continuous" initial="calculated" unit="N" displayUnit="kN"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies="2"/>
    <Output valueReference="3" dependencies="3"/>
    <Output valueReference="4" dependencies="2 5 7"/>
    <Output valueReference="5" dependencies="5"/>
    <Output valueReference="6" dependencies="0 21"/>
    <Output valueReference="7" dependencies="7"/>
    <Output valueReference="8" dependencies="8"/>
    <Output valueReference="9" dependencies="2 5"/>
    <Output valueReference="10" dependencies="0 1 8 21"/>
    <Output valueReference="11" dependencies="2 5"/>
    <Output valueReference="12" dependencies="2 7"/>
    <Output valueReference="13" dependencies="0 5 21"/>
    <ContinuousStateDerivative valueReference="22" dependencies="3"/>
    <ContinuousStateDerivative valueReference="23" dependencies="2 5 7"/>
    <ContinuousStateDerivative valueReference="24" dependencies="8"/>
    <ContinuousStateDerivative valueReference="25" dependencies="0 1 2 7 8 21"/>
    <ContinuousStateDerivative valueReference="26" dependencies="0 21"/>
    <ContinuousStateDerivative valueReference="27" dependencies="0 1 2 5 8 21"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="21"/>
    <InitialUnknown valueReference="22"/>
    <InitialUnknown valueReference="23"/>
    <InitialUnknown valueReference="24"/>
    <InitialUnknown valueReference="25"/>
    <InitialUnknown valueReference="26"/>
    <InitialUnknown valueReference="27"/>
    <EventIndicator valueReference="67"/>
  </ModelStructure>
</fmiModelDescription>
