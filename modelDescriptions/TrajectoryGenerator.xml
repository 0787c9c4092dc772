<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="TrajectoryGenerator" guid="{0992cf1d-4f8a-409f-a84d-ca9cb412eb2e}"
  description="Waypoint-to-waypoint trajectory generator (thesis 3.5, 4.3): reference pose, twist and acceleration of one segment in the base frame; stateless, outputs are a function of the segment inputs and time; before seg_t0 the start state is held, after seg_t0 + seg_duration the end pose at rest (zero twist and acceleration)"
  generationTool="hand-written" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="TrajectoryGenerator" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="1"/>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="events: segment warnings, initialisation"/>
    <Category name="logStatusWarning" description="messages with status Warning"/>
    <Category name="logStatusError" description="messages with status Error"/>
    <Category name="logStatusFatal" description="messages with status Fatal"/>
    <Category name="logAll" description="all messages"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1.5" stepSize="0.001"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="profile" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="time law: 1 quintic (p, v, a at both ends), 2 septic (p, v, a and zero jerk at both ends), 3 cubic (p, v at both ends), 4 trapezoidal (straight path, velocity trapezoid, at rest at both ends)"><Integer start="1" min="1" max="4"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="trapezoid_accel_fraction" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="trapezoidal profile: fraction of the duration spent accelerating (and decelerating), in (0, 0.5]"><Real unit="1" start="0.25" min="0" max="0.5"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="seg_t0" valueReference="3" causality="input" variability="continuous" description="segment start time"><Real unit="s" start="0.2"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="seg_duration" valueReference="4" causality="input" variability="continuous" description="segment duration (not positive: hold the start state, with a warning)"><Real unit="s" start="1.0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="start_p[1]" valueReference="5" causality="input" variability="continuous" description="start position, base frame"><Real unit="m" start="0.3069"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="start_p[2]" valueReference="6" causality="input" variability="continuous" description="start position, base frame"><Real unit="m" start="0.0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="start_p[3]" valueReference="7" causality="input" variability="continuous" description="start position, base frame"><Real unit="m" start="0.5903"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="start_quat[1]" valueReference="8" causality="input" variability="continuous" description="start orientation quaternion (w, x, y, z), frame axes to base axes; normalised if not unit"><Real unit="1" start="0.0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="start_quat[2]" valueReference="9" causality="input" variability="continuous" description="start orientation quaternion (w, x, y, z), frame axes to base axes; normalised if not unit"><Real unit="1" start="0.9238795325112867"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="start_quat[3]" valueReference="10" causality="input" variability="continuous" description="start orientation quaternion (w, x, y, z), frame axes to base axes; normalised if not unit"><Real unit="1" start="-0.3826834323650898"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="start_quat[4]" valueReference="11" causality="input" variability="continuous" description="start orientation quaternion (w, x, y, z), frame axes to base axes; normalised if not unit"><Real unit="1" start="0.0"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="start_v[1]" valueReference="12" causality="input" variability="continuous" description="start linear velocity, base frame"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="start_v[2]" valueReference="13" causality="input" variability="continuous" description="start linear velocity, base frame"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="start_v[3]" valueReference="14" causality="input" variability="continuous" description="start linear velocity, base frame"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="start_omega[1]" valueReference="15" causality="input" variability="continuous" description="start angular velocity, base frame"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="start_omega[2]" valueReference="16" causality="input" variability="continuous" description="start angular velocity, base frame"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="start_omega[3]" valueReference="17" causality="input" variability="continuous" description="start angular velocity, base frame"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="start_a[1]" valueReference="18" causality="input" variability="continuous" description="start linear acceleration, base frame"><Real unit="m/s2" start="0"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="start_a[2]" valueReference="19" causality="input" variability="continuous" description="start linear acceleration, base frame"><Real unit="m/s2" start="0"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="start_a[3]" valueReference="20" causality="input" variability="continuous" description="start linear acceleration, base frame"><Real unit="m/s2" start="0"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="start_alpha[1]" valueReference="21" causality="input" variability="continuous" description="start angular acceleration, base frame"><Real unit="rad/s2" start="0"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="start_alpha[2]" valueReference="22" causality="input" variability="continuous" description="start angular acceleration, base frame"><Real unit="rad/s2" start="0"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="start_alpha[3]" valueReference="23" causality="input" variability="continuous" description="start angular acceleration, base frame"><Real unit="rad/s2" start="0"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="end_p[1]" valueReference="24" causality="input" variability="continuous" description="end position, base frame"><Real unit="m" start="0.3069"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="end_p[2]" valueReference="25" causality="input" variability="continuous" description="end position, base frame"><Real unit="m" start="0.1"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="end_p[3]" valueReference="26" causality="input" variability="continuous" description="end position, base frame"><Real unit="m" start="0.5903"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="end_quat[1]" valueReference="27" causality="input" variability="continuous" description="end orientation quaternion (w, x, y, z), frame axes to base axes; normalised if not unit"><Real unit="1" start="0.0"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="end_quat[2]" valueReference="28" causality="input" variability="continuous" description="end orientation quaternion (w, x, y, z), frame axes to base axes; normalised if not unit"><Real unit="1" start="0.9762960071199334"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="end_quat[3]" valueReference="29" causality="input" variability="continuous" description="end orientation quaternion (w, x, y, z), frame axes to base axes; normalised if not unit"><Real unit="1" start="-0.21643961393810288"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="end_quat[4]" valueReference="30" causality="input" variability="continuous" description="end orientation quaternion (w, x, y, z), frame axes to base axes; normalised if not unit"><Real unit="1" start="0.0"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="end_v[1]" valueReference="31" causality="input" variability="continuous" description="end linear velocity, base frame"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="end_v[2]" valueReference="32" causality="input" variability="continuous" description="end linear velocity, base frame"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="end_v[3]" valueReference="33" causality="input" variability="continuous" description="end linear velocity, base frame"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="end_omega[1]" valueReference="34" causality="input" variability="continuous" description="end angular velocity, base frame"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="end_omega[2]" valueReference="35" causality="input" variability="continuous" description="end angular velocity, base frame"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="end_omega[3]" valueReference="36" causality="input" variability="continuous" description="end angular velocity, base frame"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="end_a[1]" valueReference="37" causality="input" variability="continuous" description="end linear acceleration, base frame"><Real unit="m/s2" start="0"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="end_a[2]" valueReference="38" causality="input" variability="continuous" description="end linear acceleration, base frame"><Real unit="m/s2" start="0"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="end_a[3]" valueReference="39" causality="input" variability="continuous" description="end linear acceleration, base frame"><Real unit="m/s2" start="0"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="end_alpha[1]" valueReference="40" causality="input" variability="continuous" description="end angular acceleration, base frame"><Real unit="rad/s2" start="0"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="end_alpha[2]" valueReference="41" causality="input" variability="continuous" description="end angular acceleration, base frame"><Real unit="rad/s2" start="0"/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="end_alpha[3]" valueReference="42" causality="input" variability="continuous" description="end angular acceleration, base frame"><Real unit="rad/s2" start="0"/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="ref_p[1]" valueReference="43" causality="output" variability="continuous" initial="calculated" description="reference position, base frame"><Real unit="m"/></ScalarVariable>
    <!-- 44 --><ScalarVariable name="ref_p[2]" valueReference="44" causality="output" variability="continuous" initial="calculated" description="reference position, base frame"><Real unit="m"/></ScalarVariable>
    <!-- 45 --><ScalarVariable name="ref_p[3]" valueReference="45" causality="output" variability="continuous" initial="calculated" description="reference position, base frame"><Real unit="m"/></ScalarVariable>
    <!-- 46 --><ScalarVariable name="ref_quat[1]" valueReference="46" causality="output" variability="continuous" initial="calculated" description="reference orientation quaternion (w, x, y, z), continuous along the segment"><Real unit="1"/></ScalarVariable>
    <!-- 47 --><ScalarVariable name="ref_quat[2]" valueReference="47" causality="output" variability="continuous" initial="calculated" description="reference orientation quaternion (w, x, y, z), continuous along the segment"><Real unit="1"/></ScalarVariable>
    <!-- 48 --><ScalarVariable name="ref_quat[3]" valueReference="48" causality="output" variability="continuous" initial="calculated" description="reference orientation quaternion (w, x, y, z), continuous along the segment"><Real unit="1"/></ScalarVariable>
    <!-- 49 --><ScalarVariable name="ref_quat[4]" valueReference="49" causality="output" variability="continuous" initial="calculated" description="reference orientation quaternion (w, x, y, z), continuous along the segment"><Real unit="1"/></ScalarVariable>
    <!-- 50 --><ScalarVariable name="ref_v[1]" valueReference="50" causality="output" variability="continuous" initial="calculated" description="reference linear velocity, base frame"><Real unit="m/s"/></ScalarVariable>
    <!-- 51 --><ScalarVariable name="ref_v[2]" valueReference="51" causality="output" variability="continuous" initial="calculated" description="reference linear velocity, base frame"><Real unit="m/s"/></ScalarVariable>
    <!-- 52 --><ScalarVariable name="ref_v[3]" valueReference="52" causality="output" variability="continuous" initial="calculated" description="reference linear velocity, base frame"><Real unit="m/s"/></ScalarVariable>
    <!-- 53 --><ScalarVariable name="ref_omega[1]" valueReference="53" causality="output" variability="continuous" initial="calculated" description="reference angular velocity, base frame"><Real unit="rad/s"/></ScalarVariable>
    <!-- 54 --><ScalarVariable name="ref_omega[2]" valueReference="54" causality="output" variability="continuous" initial="calculated" description="reference angular velocity, base frame"><Real unit="rad/s"/></ScalarVariable>
    <!-- 55 --><ScalarVariable name="ref_omega[3]" valueReference="55" causality="output" variability="continuous" initial="calculated" description="reference angular velocity, base frame"><Real unit="rad/s"/></ScalarVariable>
    <!-- 56 --><ScalarVariable name="ref_a[1]" valueReference="56" causality="output" variability="continuous" initial="calculated" description="reference linear acceleration, base frame"><Real unit="m/s2"/></ScalarVariable>
    <!-- 57 --><ScalarVariable name="ref_a[2]" valueReference="57" causality="output" variability="continuous" initial="calculated" description="reference linear acceleration, base frame"><Real unit="m/s2"/></ScalarVariable>
    <!-- 58 --><ScalarVariable name="ref_a[3]" valueReference="58" causality="output" variability="continuous" initial="calculated" description="reference linear acceleration, base frame"><Real unit="m/s2"/></ScalarVariable>
    <!-- 59 --><ScalarVariable name="ref_alpha[1]" valueReference="59" causality="output" variability="continuous" initial="calculated" description="reference angular acceleration, base frame"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 60 --><ScalarVariable name="ref_alpha[2]" valueReference="60" causality="output" variability="continuous" initial="calculated" description="reference angular acceleration, base frame"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 61 --><ScalarVariable name="ref_alpha[3]" valueReference="61" causality="output" variability="continuous" initial="calculated" description="reference angular acceleration, base frame"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 62 --><ScalarVariable name="seg_progress" valueReference="62" causality="output" variability="continuous" initial="calculated" description="(time - seg_t0) / seg_duration clamped to [0, 1]; 0 while holding a segment of duration not positive"><Real unit="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="43" dependencies="3 4 5 12 18 24 31 37"/>
      <Unknown index="44" dependencies="3 4 6 13 19 25 32 38"/>
      <Unknown index="45" dependencies="3 4 7 14 20 26 33 39"/>
      <Unknown index="46" dependencies="3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="47" dependencies="3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="48" dependencies="3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="49" dependencies="3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="50" dependencies="3 4 5 12 18 24 31 37"/>
      <Unknown index="51" dependencies="3 4 6 13 19 25 32 38"/>
      <Unknown index="52" dependencies="3 4 7 14 20 26 33 39"/>
      <Unknown index="53" dependencies="3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="54" dependencies="3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="55" dependencies="3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="56" dependencies="3 4 5 12 18 24 31 37"/>
      <Unknown index="57" dependencies="3 4 6 13 19 25 32 38"/>
      <Unknown index="58" dependencies="3 4 7 14 20 26 33 39"/>
      <Unknown index="59" dependencies="3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="60" dependencies="3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="61" dependencies="3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="62" dependencies="3 4"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="43" dependencies="1 2 3 4 5 12 18 24 31 37"/>
      <Unknown index="44" dependencies="1 2 3 4 6 13 19 25 32 38"/>
      <Unknown index="45" dependencies="1 2 3 4 7 14 20 26 33 39"/>
      <Unknown index="46" dependencies="1 2 3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="47" dependencies="1 2 3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="48" dependencies="1 2 3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="49" dependencies="1 2 3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="50" dependencies="1 2 3 4 5 12 18 24 31 37"/>
      <Unknown index="51" dependencies="1 2 3 4 6 13 19 25 32 38"/>
      <Unknown index="52" dependencies="1 2 3 4 7 14 20 26 33 39"/>
      <Unknown index="53" dependencies="1 2 3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="54" dependencies="1 2 3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="55" dependencies="1 2 3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="56" dependencies="1 2 3 4 5 12 18 24 31 37"/>
      <Unknown index="57" dependencies="1 2 3 4 6 13 19 25 32 38"/>
      <Unknown index="58" dependencies="1 2 3 4 7 14 20 26 33 39"/>
      <Unknown index="59" dependencies="1 2 3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="60" dependencies="1 2 3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="61" dependencies="1 2 3 4 8 9 10 11 15 16 17 21 22 23 27 28 29 30 34 35 36 40 41 42"/>
      <Unknown index="62" dependencies="1 2 3 4"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
