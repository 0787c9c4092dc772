<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Fmi2TestBlock"
  guid="{6f1f6c1e-2b7a-4f43-9d55-0c4b1f2e9a10}"
  description="Test block of the FMI 2.0 export layer: y = gain*u + offset, x = integral of u[1]"
  generationTool="hand-written"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="Fmi2TestBlock"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="1"/>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m.s"><BaseUnit m="1" s="1"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Life-cycle messages (instantiate, initialize, reset)"/>
    <Category name="logStatusWarning" description="Messages with status fmi2Warning"/>
    <Category name="logStatusError" description="Messages with status fmi2Error"/>
    <Category name="logStatusFatal" description="Messages with status fmi2Fatal"/>
    <Category name="logAll" description="All messages"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="gain" valueReference="1" causality="parameter" variability="fixed" description="Gain from u to y">
      <Real start="2" unit="1"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="offset" valueReference="2" causality="parameter" variability="tunable" description="Offset added to y">
      <Real start="0" unit="m"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="resource_file" valueReference="3" causality="parameter" variability="fixed" description="File looked up in the resources directory">
      <String start="probe.txt"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="require_resource" valueReference="4" causality="parameter" variability="fixed" description="Fail initialization when resource_file is missing">
      <Boolean start="false"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="fail_at_step" valueReference="5" causality="parameter" variability="fixed" description="Step number at which doStep fails (-1: never)">
      <Integer start="-1"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="panic_at_step" valueReference="6" causality="parameter" variability="fixed" description="Step number at which doStep panics (-1: never)">
      <Integer start="-1"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="u[1]" valueReference="7" causality="input" variability="continuous" description="Input 1">
      <Real start="0" unit="m"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="u[2]" valueReference="8" causality="input" variability="continuous" description="Input 2">
      <Real start="0" unit="m"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="y[1]" valueReference="9" causality="output" variability="continuous" initial="calculated" description="gain*u[1] + offset">
      <Real unit="m"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="y[2]" valueReference="10" causality="output" variability="continuous" initial="calculated" description="gain*u[2] + offset">
      <Real unit="m"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="x" valueReference="11" causality="output" variability="continuous" initial="calculated" description="Integral of u[1] over time">
      <Real unit="m.s"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="steps" valueReference="12" causality="output" variability="discrete" initial="calculated" description="Number of completed doStep calls">
      <Integer/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="resource_found" valueReference="13" causality="output" variability="discrete" initial="calculated" description="resource_file exists in the resources directory">
      <Boolean/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="9" dependencies="7" dependenciesKind="dependent"/>
      <Unknown index="10" dependencies="8" dependenciesKind="dependent"/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="9" dependencies="1 2 7" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="10" dependencies="1 2 8" dependenciesKind="dependent dependent dependent"/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
