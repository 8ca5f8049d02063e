<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ChangingStiffnessQuarterCar" guid="{c1a05d4d-594b-39d7-e4b4-2e16ed9d5a3e}" description="Changing-stiffness 3-DOF quarter car (spring k1 in parallel with spring k2 - mass m3 - variable damper c1; tyre k3, c2), exact first-order-hold solver" author="suspension project" version="0.1.0" generationTool="suspension-fmu 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="ChangingStiffnessQuarterCar" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="ChangingStiffnessQuarterCar" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <ScalarVariable name="c1" valueReference="1" description="Variable damper coefficient c1 (Table 2: 2239.2128 at 2 orifice openings); ignored while the parameter openings is not 0" causality="input" variability="continuous">
      <Real unit="N.s/m" displayUnit="kN.s/m" min="0.0" max="1000000.0" start="2239.2128"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="z" valueReference="2" description="Sprung-mass displacement from static equilibrium" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="z_dot" valueReference="3" description="Sprung-mass velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="z_ddot" valueReference="4" description="Sprung-mass acceleration" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2" displayUnit="g_n"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="y" valueReference="5" description="Unsprung-mass displacement from static equilibrium" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="y_dot" valueReference="6" description="Unsprung-mass velocity (a road jump changes it at once by c2*dx/m2)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="z1" valueReference="7" description="Displacement of the m3 point between spring 2 and damper 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="z1_dot" valueReference="8" description="Velocity of the m3 point" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="travel" valueReference="9" description="Suspension travel z - y" causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="damper_force" valueReference="10" description="Damper force c1*(z1_dot - y_dot)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="spring1_force" valueReference="11" description="Main spring force k1*(z - y)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="spring2_force" valueReference="12" description="Central spring force k2*(z - z1)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="tire_force" valueReference="13" description="Dynamic tyre force k3*(y - x) + c2*(y_dot - x_dot), tension positive" causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="m1" valueReference="14" description="Sprung mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" displayUnit="g" min="0.001" max="100000.0" start="200.0"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="m2" valueReference="15" description="Unsprung mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" displayUnit="g" min="0.001" max="100000.0" start="12.0"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="m3" valueReference="16" description="Mass between spring 2 and damper 1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" displayUnit="g" min="0.001" max="100000.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="k1" valueReference="17" description="Peripheral (main) spring stiffness" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" displayUnit="N/mm" min="0.0" max="100000000.0" start="5190.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="k2" valueReference="18" description="Central spring stiffness" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" displayUnit="N/mm" min="0.0" max="100000000.0" start="49050.0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="k3" valueReference="19" description="Tyre rate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" displayUnit="N/mm" min="0.0" max="100000000.0" start="365600.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="c2" valueReference="20" description="Tyre damping" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" displayUnit="kN.s/m" min="0.0" max="1000000.0" start="100.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="y_dot_shifted" valueReference="21" description="Continuous state y_dot - (c2/m2)*x: the wheel velocity the solver integrates (continuous across a road jump)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="der(z)" valueReference="22" description="Derivative of z" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s" derivative="3"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="der(z_dot)" valueReference="23" description="Derivative of z_dot" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" displayUnit="g_n" derivative="4"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="der(z1)" valueReference="24" description="Derivative of z1" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s" derivative="8"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="der(z1_dot)" valueReference="25" description="Derivative of z1_dot" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" displayUnit="g_n" derivative="9"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="der(y)" valueReference="26" description="Derivative of y" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" displayUnit="mm/s" derivative="6"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="der(y_dot_shifted)" valueReference="27" description="Derivative of y_dot_shifted" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" displayUnit="g_n" derivative="22"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="openings" valueReference="28" description="Orifice openings (Table 2): 0 = the damper is the input c1; 2, 4, 6, 8 or 10 = the damper is Table 2's c1 for that count for the whole run (the input c1 is then ignored)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" displayUnit="1" min="0.0" max="10.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="tire_contact" valueReference="29" description="Tyre contact: 0 = bonded (the paper's linear tyre, which pulls when the wheel would lift); 1 = slack (the wheel leaves the road instead of pulling; tire_force then reads the static load; in Model Exchange its contact switches are state events of the indicator tire_margin)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" displayUnit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="damper_points" valueReference="30" description="Damper law: 0 = linear, c1 (the paper's); n = 2..16 = the table of the first n points (damper_velocity_i, damper_force_i), piecewise linear, continued with the end slopes (the core's `table` law; the input c1 is then ignored, and the run uses the core's stiff nonlinear solver)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" displayUnit="1" min="0.0" max="16.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="damper_velocity_1" valueReference="31" description="Damper table: velocity z1_dot - y_dot of point 1 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="-1.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="damper_velocity_2" valueReference="32" description="Damper table: velocity z1_dot - y_dot of point 2 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="-0.8666666666666667"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="damper_velocity_3" valueReference="33" description="Damper table: velocity z1_dot - y_dot of point 3 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="-0.7333333333333334"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="damper_velocity_4" valueReference="34" description="Damper table: velocity z1_dot - y_dot of point 4 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="-0.6"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="damper_velocity_5" valueReference="35" description="Damper table: velocity z1_dot - y_dot of point 5 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="-0.4666666666666667"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="damper_velocity_6" valueReference="36" description="Damper table: velocity z1_dot - y_dot of point 6 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="-0.33333333333333337"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="damper_velocity_7" valueReference="37" description="Damper table: velocity z1_dot - y_dot of point 7 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="-0.19999999999999996"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="damper_velocity_8" valueReference="38" description="Damper table: velocity z1_dot - y_dot of point 8 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="-0.06666666666666665"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="damper_velocity_9" valueReference="39" description="Damper table: velocity z1_dot - y_dot of point 9 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="0.06666666666666665"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="damper_velocity_10" valueReference="40" description="Damper table: velocity z1_dot - y_dot of point 10 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="0.19999999999999996"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="damper_velocity_11" valueReference="41" description="Damper table: velocity z1_dot - y_dot of point 11 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="0.33333333333333326"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="damper_velocity_12" valueReference="42" description="Damper table: velocity z1_dot - y_dot of point 12 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="0.46666666666666656"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="damper_velocity_13" valueReference="43" description="Damper table: velocity z1_dot - y_dot of point 13 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="0.6000000000000001"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="damper_velocity_14" valueReference="44" description="Damper table: velocity z1_dot - y_dot of point 14 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="0.7333333333333334"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="damper_velocity_15" valueReference="45" description="Damper table: velocity z1_dot - y_dot of point 15 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="0.8666666666666667"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="damper_velocity_16" valueReference="46" description="Damper table: velocity z1_dot - y_dot of point 16 (strictly increasing over the points used)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="1.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="damper_force_1" valueReference="47" description="Damper table: force at damper_velocity_1 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="-2239.2128"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="damper_force_2" valueReference="48" description="Damper table: force at damper_velocity_2 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="-1940.6510933333332"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="damper_force_3" valueReference="49" description="Damper table: force at damper_velocity_3 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="-1642.0893866666665"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="damper_force_4" valueReference="50" description="Damper table: force at damper_velocity_4 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="-1343.52768"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="damper_force_5" valueReference="51" description="Damper table: force at damper_velocity_5 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="-1044.9659733333333"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="damper_force_6" valueReference="52" description="Damper table: force at damper_velocity_6 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="-746.4042666666667"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="damper_force_7" valueReference="53" description="Damper table: force at damper_velocity_7 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="-447.8425599999999"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="damper_force_8" valueReference="54" description="Damper table: force at damper_velocity_8 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="-149.28085333333328"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="damper_force_9" valueReference="55" description="Damper table: force at damper_velocity_9 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="149.28085333333328"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="damper_force_10" valueReference="56" description="Damper table: force at damper_velocity_10 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="447.8425599999999"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="damper_force_11" valueReference="57" description="Damper table: force at damper_velocity_11 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="746.4042666666664"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="damper_force_12" valueReference="58" description="Damper table: force at damper_velocity_12 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="1044.965973333333"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="damper_force_13" valueReference="59" description="Damper table: force at damper_velocity_13 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="1343.5276800000001"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="damper_force_14" valueReference="60" description="Damper table: force at damper_velocity_14 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="1642.0893866666665"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="damper_force_15" valueReference="61" description="Damper table: force at damper_velocity_15 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="1940.6510933333332"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="damper_force_16" valueReference="62" description="Damper table: force at damper_velocity_16 (tension positive, as damper_force)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" displayUnit="kN" min="-1000000000.0" max="1000000000.0" start="2239.2128"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="stops" valueReference="63" description="Travel stops: 0 = none (the paper's); 1 = elastic stops beyond stop_compression and stop_rebound of travel z - y (the core's [changing_stiffness.stops]; the run uses the core's stiff nonlinear solver)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" displayUnit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="stop_compression" valueReference="64" description="Travel stops: clearance in compression (travel below the static position), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="-10000.0" max="10000.0" start="0.05"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="stop_rebound" valueReference="65" description="Travel stops: clearance in rebound (travel above the static position), &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" displayUnit="mm" min="-10000.0" max="10000.0" start="0.05"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="stop_stiffness" valueReference="66" description="Travel stops: stiffness beyond the clearances" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" displayUnit="N/mm" min="0.0" max="100000000.0" start="100000.0"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="tire_margin" valueReference="67" description="Event indicator of the slack tyre (Model Exchange's one state event) [N]: on the road the tyre's compressive force, static load - tire_force (crosses 0 at lift-off); in the air max(tyre spring force - static load, tire_force - static load), how far the tyre is from pushing again (compressed, and its spring and damper force positive; crosses 0 downwards at landing). With the bonded tyre (tire_contact = 0) the static load, constant: it never crosses zero" causality="local" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="3"/>
      <Unknown index="4" dependencies="4"/>
      <Unknown index="5" dependencies="3 6 8"/>
      <Unknown index="6" dependencies="6"/>
      <Unknown index="7" dependencies="1 22"/>
      <Unknown index="8" dependencies="8"/>
      <Unknown index="9" dependencies="9"/>
      <Unknown index="10" dependencies="3 6"/>
      <Unknown index="11" dependencies="1 2 9 22"/>
      <Unknown index="12" dependencies="3 6"/>
      <Unknown index="13" dependencies="3 8"/>
      <Unknown index="14" dependencies="1 6 22"/>
    </Outputs>
    <Derivatives>
      <Unknown index="23" dependencies="4"/>
      <Unknown index="24" dependencies="3 6 8"/>
      <Unknown index="25" dependencies="9"/>
      <Unknown index="26" dependencies="1 2 3 8 9 22"/>
      <Unknown index="27" dependencies="1 22"/>
      <Unknown index="28" dependencies="1 2 3 6 9 22"/>
    </Derivatives>
    <InitialUnknowns>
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
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
