<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="SemiActiveController" guid="{0b6296e0-35e9-157d-aac7-2eb18d50047d}" description="Semi-active damper controller (skyhook on-off and continuous, groundhook, hybrid, acceleration-driven damping) of the changing-stiffness suspension: car sensors in, damper coefficient c1 out, sampled at each communication step (Co-Simulation only: a sampled controller has no Model Exchange form)" author="suspension project" version="0.1.0" generationTool="suspension-fmu 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="SemiActiveController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="mm/s" factor="1000.0"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
      <DisplayUnit name="g_n" factor="0.10197162129779283"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
      <DisplayUnit name="kN.s/m" factor="0.001"/>
    </Unit>
    <Unit name="N.s/m/s">
      <BaseUnit kg="1" s="-2"/>
      <DisplayUnit name="kN.s/m/s" factor="0.001"/>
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
    <ScalarVariable name="z_dot" valueReference="0" description="Sprung-mass velocity (connect the car's z_dot)" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="z_ddot" valueReference="1" description="Sprung-mass acceleration (connect the car's z_ddot; any finite number, only its sign is used, by add)" causality="input" variability="continuous">
      <Real unit="m/s2" displayUnit="g_n" min="-1.7976931348623157e308" max="1.7976931348623157e308" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="y_dot" valueReference="2" description="Unsprung-mass velocity (connect the car's y_dot)" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="z1_dot" valueReference="3" description="Velocity of the damper's upper end, m3 (connect the changing-stiffness car's z1_dot; for the passive car, its z_dot): the damper velocity is z1_dot - y_dot, at most 1e4 m/s in magnitude" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="mm/s" min="-10000.0" max="10000.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="c1" valueReference="4" description="Damper coefficient to hold over the next step: the law's demand at the inputs of the last step's start, clamped to [c1_min, c1_max] and rate-limited (before the first step: the demand at the initial inputs)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.s/m" displayUnit="kN.s/m"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="law" valueReference="5" description="Control law (the core's order): 0 skyhook-on-off, 1 skyhook, 2 groundhook, 3 hybrid, 4 add (Karnopp 1974; Valasek 1997; Ahmadian &amp; Pare 2000; Savaresi 2005)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="4" start="1"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="c_sky" valueReference="6" description="Sky damping of skyhook" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" displayUnit="kN.s/m" min="0.0" max="1000000.0" start="2000.0"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="c_gnd" valueReference="7" description="Ground damping of groundhook" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" displayUnit="kN.s/m" min="0.0" max="1000000.0" start="2000.0"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="gain" valueReference="8" description="Gain G of hybrid" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" displayUnit="kN.s/m" min="0.0" max="1000000.0" start="2000.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="alpha" valueReference="9" description="Blend of hybrid: 1 skyhook, 0 groundhook" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" displayUnit="1" min="0.0" max="1.0" start="0.5"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="c1_min" valueReference="10" description="Lower bound of c1 (start: Table 2's smallest c1, at 10 openings)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" displayUnit="kN.s/m" min="0.0" max="1000000.0" start="330.0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="c1_max" valueReference="11" description="Upper bound of c1 (start: Table 2's largest c1, at 2 openings), at least c1_min" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" displayUnit="kN.s/m" min="0.0" max="1000000.0" start="2239.2128"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="rate_limit" valueReference="12" description="Largest change of c1 per second (0: none)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m/s" displayUnit="kN.s/m/s" min="0.0" max="1000000000.0" start="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
