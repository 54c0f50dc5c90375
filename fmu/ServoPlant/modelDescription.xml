<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ServoPlant" guid="{ad2172d7-4646-db15-ba6c-aa393f6890c2}" description="Servo joint J theta&apos;&apos; = u - b theta&apos; + d(t) with a harmonic disturbance torque, integrated with RK4 sub-steps" version="0.3.0" generationTool="fmi2-export 0.3.0" generationDateAndTime="2026-01-01T00:00:00Z" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="ServoPlant" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Initialization, resets, parameter changes and other events"/>
    <Category name="logStatusWarning" description="Warnings: results outside what the model guarantees"/>
    <Category name="logStatusError" description="Errors: illegal call sequences, invalid values, refused steps"/>
    <Category name="logAll" description="Everything, including per-step diagnostics"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" description="Torque applied to the joint" causality="input" variability="continuous">
      <Real unit="N.m" min="-1000000" max="1000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="1" description="Joint angle" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot" valueReference="2" description="Joint speed" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="theta_peak" valueReference="3" description="Largest angle over the last communication step (RK4 sub-step points)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="d" valueReference="4" description="True disturbance torque" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="J" valueReference="5" description="Joint inertia" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0.000001" max="1000" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="b" valueReference="6" description="Viscous friction" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" min="0" max="1000" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="theta0" valueReference="7" description="Initial angle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-1000" max="1000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot0" valueReference="8" description="Initial speed" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="-10000" max="10000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="dist_amp" valueReference="9" description="Amplitude of the disturbance d = dist_bias + dist_amp cos(2 pi dist_freq t + dist_phase)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" min="-1000000000" max="1000000000" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="dist_freq" valueReference="10" description="Frequency of the disturbance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" min="0" max="10000" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="dist_phase" valueReference="11" description="Phase of the disturbance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-1000" max="1000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="dist_bias" valueReference="12" description="Constant part of the disturbance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" min="-1000000000" max="1000000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="max_substep" valueReference="13" description="Largest RK4 sub-step inside a communication step (peaks are taken over the sub-step points)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="1" start="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="h_min" valueReference="14" description="Lowest barrier h over the last step at the RK4 sub-step points, with the limits of the plant&apos;s equations (the safety claim between samples)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="15" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2" dependencies="6 7 8 9 10 11 12 13 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="3" dependencies="6 7 8 9 10 11 12 13 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="4" dependencies="6 7 8 9 10 11 12 13 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="5" dependencies="6 7 8 9 10 11 12 13 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="15" dependencies="6 7 8 9 10 11 12 13 14" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
