<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="JointController" guid="{3b2f7c1e-8d4a-4e6b-9f1d-5a7c2e9b4d60}"
  description="Computed-torque PD joint controller (thesis 3.7, 4.5): tau = M(q)[ddq_des + K_d (dq_des - dq) + K_p (q_des - q)] + C(q, dq) dq + g(q), K_p = omega_n^2, K_d = 2 omega_n, with the controller's own robot model (base mounting, payload, mass multiplier), saturated at the effort limits; stateless, direct feedthrough"
  generationTool="hand-written" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="JointController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="life-cycle messages: model loaded, initialisation, reset"/>
    <Category name="logStatusWarning" description="messages with status Warning (first saturation of each joint)"/>
    <Category name="logStatusError" description="messages with status Error"/>
    <Category name="logStatusFatal" description="messages with status Fatal"/>
    <Category name="logAll" description="all messages"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.001"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="robot" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="shipped robot: panda, kinova_gen3 or ur10 (from resources/robots); ignored when urdf_path is set"><String start="panda"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="urdf_path" valueReference="2" causality="parameter" variability="fixed" initial="exact" description="a user's URDF file (absolute, or relative to the working directory); empty: use robot"><String start=""/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="base_link" valueReference="3" causality="parameter" variability="fixed" initial="exact" description="base link of the chain in urdf_path (required with urdf_path; empty for a shipped robot: its documented base)"><String start=""/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="tip_link" valueReference="4" causality="parameter" variability="fixed" initial="exact" description="flange link of the chain in urdf_path (required with urdf_path; empty for a shipped robot: its documented flange)"><String start=""/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="base_p_world[1]" valueReference="5" causality="parameter" variability="fixed" initial="exact" description="base frame origin in the world frame, component 1"><Real unit="m" start="0.0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="base_p_world[2]" valueReference="6" causality="parameter" variability="fixed" initial="exact" description="base frame origin in the world frame, component 2"><Real unit="m" start="0.0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="base_p_world[3]" valueReference="7" causality="parameter" variability="fixed" initial="exact" description="base frame origin in the world frame, component 3"><Real unit="m" start="0.0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="base_rpy_world[1]" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="base frame orientation in the world frame, URDF roll-pitch-yaw (fixed X, Y, Z axes), angle 1; gravity (0, 0, -9.81) m/s2 in the world follows into the base frame"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="base_rpy_world[2]" valueReference="9" causality="parameter" variability="fixed" initial="exact" description="base frame orientation in the world frame, URDF roll-pitch-yaw (fixed X, Y, Z axes), angle 2; gravity (0, 0, -9.81) m/s2 in the world follows into the base frame"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="base_rpy_world[3]" valueReference="10" causality="parameter" variability="fixed" initial="exact" description="base frame orientation in the world frame, URDF roll-pitch-yaw (fixed X, Y, Z axes), angle 3; gravity (0, 0, -9.81) m/s2 in the world follows into the base frame"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="payload_mass" valueReference="11" causality="parameter" variability="fixed" initial="exact" description="mass rigidly attached at the flange (thesis 5.1 nominal end effector: 0.7 kg; default 0: bare flange)"><Real unit="kg" start="0.0"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="payload_com[1]" valueReference="12" causality="parameter" variability="fixed" initial="exact" description="payload centre of mass in the flange frame, component 1"><Real unit="m" start="0.0"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="payload_com[2]" valueReference="13" causality="parameter" variability="fixed" initial="exact" description="payload centre of mass in the flange frame, component 2"><Real unit="m" start="0.0"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="payload_com[3]" valueReference="14" causality="parameter" variability="fixed" initial="exact" description="payload centre of mass in the flange frame, component 3"><Real unit="m" start="0.0"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="payload_inertia[1]" valueReference="15" causality="parameter" variability="fixed" initial="exact" description="payload rotational inertia about its centre of mass, flange axes, entry 1 of (Ixx, Iyy, Izz, Ixy, Ixz, Iyz)"><Real unit="kg.m2" start="0.0"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="payload_inertia[2]" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="payload rotational inertia about its centre of mass, flange axes, entry 2 of (Ixx, Iyy, Izz, Ixy, Ixz, Iyz)"><Real unit="kg.m2" start="0.0"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="payload_inertia[3]" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="payload rotational inertia about its centre of mass, flange axes, entry 3 of (Ixx, Iyy, Izz, Ixy, Ixz, Iyz)"><Real unit="kg.m2" start="0.0"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="payload_inertia[4]" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="payload rotational inertia about its centre of mass, flange axes, entry 4 of (Ixx, Iyy, Izz, Ixy, Ixz, Iyz)"><Real unit="kg.m2" start="0.0"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="payload_inertia[5]" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="payload rotational inertia about its centre of mass, flange axes, entry 5 of (Ixx, Iyy, Izz, Ixy, Ixz, Iyz)"><Real unit="kg.m2" start="0.0"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="payload_inertia[6]" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="payload rotational inertia about its centre of mass, flange axes, entry 6 of (Ixx, Iyy, Izz, Ixy, Ixz, Iyz)"><Real unit="kg.m2" start="0.0"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="mass_multiplier" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="scales every moving link's mass and rotational inertia, not the payload (thesis 5.2)"><Real unit="1" start="1.0"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="effort_limits" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="torque limits: thesis (Table B.1, default) or urdf (the description's upstream limits; for a user URDF both mean its own limits); none: no limits at all (for a URDF whose effort=&quot;0&quot; is a placeholder; the RobotPlant warns)"><String start="thesis"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="omega_n" valueReference="23" causality="parameter" variability="tunable" initial="exact" description="natural frequency of the PD error dynamics: K_p = omega_n^2, K_d = 2 omega_n (thesis 4.5)"><Real unit="rad/s" start="100.0"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="q_des[1]" valueReference="24" causality="input" variability="continuous" description="desired joint position, joint 1 (entries beyond the robot's joints are ignored)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="q_des[2]" valueReference="25" causality="input" variability="continuous" description="desired joint position, joint 2 (entries beyond the robot's joints are ignored)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="q_des[3]" valueReference="26" causality="input" variability="continuous" description="desired joint position, joint 3 (entries beyond the robot's joints are ignored)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="q_des[4]" valueReference="27" causality="input" variability="continuous" description="desired joint position, joint 4 (entries beyond the robot's joints are ignored)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="q_des[5]" valueReference="28" causality="input" variability="continuous" description="desired joint position, joint 5 (entries beyond the robot's joints are ignored)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="q_des[6]" valueReference="29" causality="input" variability="continuous" description="desired joint position, joint 6 (entries beyond the robot's joints are ignored)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="q_des[7]" valueReference="30" causality="input" variability="continuous" description="desired joint position, joint 7 (entries beyond the robot's joints are ignored)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="dq_des[1]" valueReference="31" causality="input" variability="continuous" description="desired joint velocity, joint 1 (entries beyond the robot's joints are ignored)"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="dq_des[2]" valueReference="32" causality="input" variability="continuous" description="desired joint velocity, joint 2 (entries beyond the robot's joints are ignored)"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="dq_des[3]" valueReference="33" causality="input" variability="continuous" description="desired joint velocity, joint 3 (entries beyond the robot's joints are ignored)"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="dq_des[4]" valueReference="34" causality="input" variability="continuous" description="desired joint velocity, joint 4 (entries beyond the robot's joints are ignored)"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="dq_des[5]" valueReference="35" causality="input" variability="continuous" description="desired joint velocity, joint 5 (entries beyond the robot's joints are ignored)"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="dq_des[6]" valueReference="36" causality="input" variability="continuous" description="desired joint velocity, joint 6 (entries beyond the robot's joints are ignored)"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="dq_des[7]" valueReference="37" causality="input" variability="continuous" description="desired joint velocity, joint 7 (entries beyond the robot's joints are ignored)"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="ddq_des[1]" valueReference="38" causality="input" variability="continuous" description="desired joint acceleration, joint 1 (entries beyond the robot's joints are ignored)"><Real unit="rad/s2" start="0.0"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="ddq_des[2]" valueReference="39" causality="input" variability="continuous" description="desired joint acceleration, joint 2 (entries beyond the robot's joints are ignored)"><Real unit="rad/s2" start="0.0"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="ddq_des[3]" valueReference="40" causality="input" variability="continuous" description="desired joint acceleration, joint 3 (entries beyond the robot's joints are ignored)"><Real unit="rad/s2" start="0.0"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="ddq_des[4]" valueReference="41" causality="input" variability="continuous" description="desired joint acceleration, joint 4 (entries beyond the robot's joints are ignored)"><Real unit="rad/s2" start="0.0"/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="ddq_des[5]" valueReference="42" causality="input" variability="continuous" description="desired joint acceleration, joint 5 (entries beyond the robot's joints are ignored)"><Real unit="rad/s2" start="0.0"/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="ddq_des[6]" valueReference="43" causality="input" variability="continuous" description="desired joint acceleration, joint 6 (entries beyond the robot's joints are ignored)"><Real unit="rad/s2" start="0.0"/></ScalarVariable>
    <!-- 44 --><ScalarVariable name="ddq_des[7]" valueReference="44" causality="input" variability="continuous" description="desired joint acceleration, joint 7 (entries beyond the robot's joints are ignored)"><Real unit="rad/s2" start="0.0"/></ScalarVariable>
    <!-- 45 --><ScalarVariable name="q[1]" valueReference="45" causality="input" variability="continuous" description="measured joint position, joint 1 (entries beyond the robot's joints are ignored)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 46 --><ScalarVariable name="q[2]" valueReference="46" causality="input" variability="continuous" description="measured joint position, joint 2 (entries beyond the robot's joints are ignored)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 47 --><ScalarVariable name="q[3]" valueReference="47" causality="input" variability="continuous" description="measured joint position, joint 3 (entries beyond the robot's joints are ignored)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 48 --><ScalarVariable name="q[4]" valueReference="48" causality="input" variability="continuous" description="measured joint position, joint 4 (entries beyond the robot's joints are ignored)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 49 --><ScalarVariable name="q[5]" valueReference="49" causality="input" variability="continuous" description="measured joint position, joint 5 (entries beyond the robot's joints are ignored)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 50 --><ScalarVariable name="q[6]" valueReference="50" causality="input" variability="continuous" description="measured joint position, joint 6 (entries beyond the robot's joints are ignored)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 51 --><ScalarVariable name="q[7]" valueReference="51" causality="input" variability="continuous" description="measured joint position, joint 7 (entries beyond the robot's joints are ignored)"><Real unit="rad" start="0.0"/></ScalarVariable>
    <!-- 52 --><ScalarVariable name="dq[1]" valueReference="52" causality="input" variability="continuous" description="measured joint velocity, joint 1 (entries beyond the robot's joints are ignored)"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 53 --><ScalarVariable name="dq[2]" valueReference="53" causality="input" variability="continuous" description="measured joint velocity, joint 2 (entries beyond the robot's joints are ignored)"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 54 --><ScalarVariable name="dq[3]" valueReference="54" causality="input" variability="continuous" description="measured joint velocity, joint 3 (entries beyond the robot's joints are ignored)"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 55 --><ScalarVariable name="dq[4]" valueReference="55" causality="input" variability="continuous" description="measured joint velocity, joint 4 (entries beyond the robot's joints are ignored)"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 56 --><ScalarVariable name="dq[5]" valueReference="56" causality="input" variability="continuous" description="measured joint velocity, joint 5 (entries beyond the robot's joints are ignored)"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 57 --><ScalarVariable name="dq[6]" valueReference="57" causality="input" variability="continuous" description="measured joint velocity, joint 6 (entries beyond the robot's joints are ignored)"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 58 --><ScalarVariable name="dq[7]" valueReference="58" causality="input" variability="continuous" description="measured joint velocity, joint 7 (entries beyond the robot's joints are ignored)"><Real unit="rad/s" start="0.0"/></ScalarVariable>
    <!-- 59 --><ScalarVariable name="tau[1]" valueReference="59" causality="output" variability="continuous" initial="calculated" description="commanded joint torque after saturation at the effort limits, joint 1 (0 beyond the robot's joints)"><Real unit="N.m"/></ScalarVariable>
    <!-- 60 --><ScalarVariable name="tau[2]" valueReference="60" causality="output" variability="continuous" initial="calculated" description="commanded joint torque after saturation at the effort limits, joint 2 (0 beyond the robot's joints)"><Real unit="N.m"/></ScalarVariable>
    <!-- 61 --><ScalarVariable name="tau[3]" valueReference="61" causality="output" variability="continuous" initial="calculated" description="commanded joint torque after saturation at the effort limits, joint 3 (0 beyond the robot's joints)"><Real unit="N.m"/></ScalarVariable>
    <!-- 62 --><ScalarVariable name="tau[4]" valueReference="62" causality="output" variability="continuous" initial="calculated" description="commanded joint torque after saturation at the effort limits, joint 4 (0 beyond the robot's joints)"><Real unit="N.m"/></ScalarVariable>
    <!-- 63 --><ScalarVariable name="tau[5]" valueReference="63" causality="output" variability="continuous" initial="calculated" description="commanded joint torque after saturation at the effort limits, joint 5 (0 beyond the robot's joints)"><Real unit="N.m"/></ScalarVariable>
    <!-- 64 --><ScalarVariable name="tau[6]" valueReference="64" causality="output" variability="continuous" initial="calculated" description="commanded joint torque after saturation at the effort limits, joint 6 (0 beyond the robot's joints)"><Real unit="N.m"/></ScalarVariable>
    <!-- 65 --><ScalarVariable name="tau[7]" valueReference="65" causality="output" variability="continuous" initial="calculated" description="commanded joint torque after saturation at the effort limits, joint 7 (0 beyond the robot's joints)"><Real unit="N.m"/></ScalarVariable>
    <!-- 66 --><ScalarVariable name="tau_unsaturated[1]" valueReference="66" causality="output" variability="continuous" initial="calculated" description="computed-torque law before saturation, joint 1"><Real unit="N.m"/></ScalarVariable>
    <!-- 67 --><ScalarVariable name="tau_unsaturated[2]" valueReference="67" causality="output" variability="continuous" initial="calculated" description="computed-torque law before saturation, joint 2"><Real unit="N.m"/></ScalarVariable>
    <!-- 68 --><ScalarVariable name="tau_unsaturated[3]" valueReference="68" causality="output" variability="continuous" initial="calculated" description="computed-torque law before saturation, joint 3"><Real unit="N.m"/></ScalarVariable>
    <!-- 69 --><ScalarVariable name="tau_unsaturated[4]" valueReference="69" causality="output" variability="continuous" initial="calculated" description="computed-torque law before saturation, joint 4"><Real unit="N.m"/></ScalarVariable>
    <!-- 70 --><ScalarVariable name="tau_unsaturated[5]" valueReference="70" causality="output" variability="continuous" initial="calculated" description="computed-torque law before saturation, joint 5"><Real unit="N.m"/></ScalarVariable>
    <!-- 71 --><ScalarVariable name="tau_unsaturated[6]" valueReference="71" causality="output" variability="continuous" initial="calculated" description="computed-torque law before saturation, joint 6"><Real unit="N.m"/></ScalarVariable>
    <!-- 72 --><ScalarVariable name="tau_unsaturated[7]" valueReference="72" causality="output" variability="continuous" initial="calculated" description="computed-torque law before saturation, joint 7"><Real unit="N.m"/></ScalarVariable>
    <!-- 73 --><ScalarVariable name="saturated[1]" valueReference="73" causality="output" variability="discrete" initial="calculated" description="tau_unsaturated[1] exceeds the effort limit: tau[1] is clamped"><Boolean/></ScalarVariable>
    <!-- 74 --><ScalarVariable name="saturated[2]" valueReference="74" causality="output" variability="discrete" initial="calculated" description="tau_unsaturated[2] exceeds the effort limit: tau[2] is clamped"><Boolean/></ScalarVariable>
    <!-- 75 --><ScalarVariable name="saturated[3]" valueReference="75" causality="output" variability="discrete" initial="calculated" description="tau_unsaturated[3] exceeds the effort limit: tau[3] is clamped"><Boolean/></ScalarVariable>
    <!-- 76 --><ScalarVariable name="saturated[4]" valueReference="76" causality="output" variability="discrete" initial="calculated" description="tau_unsaturated[4] exceeds the effort limit: tau[4] is clamped"><Boolean/></ScalarVariable>
    <!-- 77 --><ScalarVariable name="saturated[5]" valueReference="77" causality="output" variability="discrete" initial="calculated" description="tau_unsaturated[5] exceeds the effort limit: tau[5] is clamped"><Boolean/></ScalarVariable>
    <!-- 78 --><ScalarVariable name="saturated[6]" valueReference="78" causality="output" variability="discrete" initial="calculated" description="tau_unsaturated[6] exceeds the effort limit: tau[6] is clamped"><Boolean/></ScalarVariable>
    <!-- 79 --><ScalarVariable name="saturated[7]" valueReference="79" causality="output" variability="discrete" initial="calculated" description="tau_unsaturated[7] exceeds the effort limit: tau[7] is clamped"><Boolean/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="59" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="60" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="61" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="62" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="63" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="64" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="65" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="66" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="67" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="68" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="69" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="70" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="71" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="72" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="73" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="74" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="75" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="76" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="77" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="78" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="79" dependencies="24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="59" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="60" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="61" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="62" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="63" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="64" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="65" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="66" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="67" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="68" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="69" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="70" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="71" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="72" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="73" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="74" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="75" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="76" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="77" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="78" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
      <Unknown index="79" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
