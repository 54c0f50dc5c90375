<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="AccVehicle" guid="{0a8a8ffb-a095-38c2-4c7c-82d9a84c8073}" description="Follower vehicle of adaptive cruise control with a lead vehicle and a road/aerodynamic disturbance, integrated with RK4 sub-steps" version="0.3.0" generationTool="fmi2-export 0.3.0" generationDateAndTime="2026-01-01T00:00:00Z" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="AccVehicle" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N.s2/m2">
      <BaseUnit kg="1" m="-1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Initialization, resets, parameter changes and other events"/>
    <Category name="logStatusWarning" description="Warnings: results outside what the model guarantees"/>
    <Category name="logStatusError" description="Errors: illegal call sequences, invalid values, refused steps"/>
    <Category name="logAll" description="Everything, including per-step diagnostics"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="20" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" description="Wheel force applied to the follower" causality="input" variability="continuous">
      <Real unit="N" min="-100000000" max="100000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="p" valueReference="1" description="Follower position" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v" valueReference="2" description="Follower speed" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="3" description="Gap to the lead vehicle" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v_l" valueReference="4" description="Lead vehicle speed" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="dtheta" valueReference="5" description="True disturbance dtheta (force g dtheta on the follower)" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <ScalarVariable name="h" valueReference="6" description="Safety function h (formula chosen by barrier)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="h_min" valueReference="7" description="Minimum of h over the last communication step (RK4 sub-step points)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="m" valueReference="8" description="Vehicle mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1" max="1000000" start="1650"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="9" description="Gravitational acceleration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.1" max="100" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="f0" valueReference="10" description="Rolling resistance constant of F_r = f0 + f1 v + f2 v^2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0" max="100000" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="f1" valueReference="11" description="Linear drag coefficient of F_r" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="0" max="10000" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="f2" valueReference="12" description="Quadratic drag coefficient of F_r" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s2/m2" min="0" max="1000" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="T_h" valueReference="13" description="Lookahead (time headway) T_h in h" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="100" start="1.8"/>
    </ScalarVariable>
    <ScalarVariable name="c_d" valueReference="14" description="Maximum braking as a fraction of m g: u &gt;= -c_d m g (also in h)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="10" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="p0" valueReference="15" description="Initial position of the follower" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="-1000000000" max="1000000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="v0" valueReference="16" description="Initial speed of the follower" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0" max="150" start="20"/>
    </ScalarVariable>
    <ScalarVariable name="z0" valueReference="17" description="Initial gap to the lead vehicle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="100000" start="100"/>
    </ScalarVariable>
    <ScalarVariable name="v_l0" valueReference="18" description="Lead vehicle speed (constant, or before braking)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0" max="150" start="14"/>
    </ScalarVariable>
    <ScalarVariable name="lead_profile" valueReference="19" description="Lead speed profile: 0 = constant v_l0; 1 = brakes at brake_decel from t = brake_t0 down to v_l_min and stays (an emergency stop with v_l_min = 0); 2 = stop-and-go from brake_t0: brake at brake_decel to v_l_min, hold lead_hold, accelerate at lead_accel to v_l0, hold lead_hold, repeat" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="brake_t0" valueReference="20" description="Time the lead vehicle starts braking (lead_profile &gt;= 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="1000000" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="brake_decel" valueReference="21" description="Lead vehicle deceleration (lead_profile &gt;= 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.001" max="100" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="v_l_min" valueReference="22" description="Lead speed at which braking stops (lead_profile &gt;= 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0" max="150" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="dist_amp" valueReference="23" description="Amplitude of the disturbance dtheta = dist_bias + dist_amp cos(2 pi dist_freq t + dist_phase)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="-1000000" max="1000000" start="200"/>
    </ScalarVariable>
    <ScalarVariable name="dist_freq" valueReference="24" description="Frequency of the harmonic disturbance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" min="0" max="1000" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="dist_bias" valueReference="25" description="Constant part of the disturbance (e.g. a drag or mass error)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="-1000000" max="1000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="max_substep" valueReference="26" description="Largest RK4 sub-step inside a communication step (h_min is taken over sub-step points)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.000001" max="0.1" start="0.0005"/>
    </ScalarVariable>
    <ScalarVariable name="barrier" valueReference="27" description="Safe set: 0 = the paper&apos;s h = z - T_h v - (v - v_l)^2/(2 c_d g) (30); 1 = braking distance h = z - d_standstill - T_h v - v^2/(2 b_e) + v_l^2/(2 a_lead_max), b_e = c_d g - g (d_max + d_bias_max)/m" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="d_standstill" valueReference="28" description="Gap kept at standstill (braking-distance barrier)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="1000" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="a_lead_max" valueReference="29" description="Strongest braking (and acceleration) of the lead vehicle, |v_l&apos;| &lt;= a_lead_max, to a standstill: in the braking-distance barrier, and as the rate bound of v_l in mode 2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.001" max="100" start="9"/>
    </ScalarVariable>
    <ScalarVariable name="d_max" valueReference="30" description="Declared bound on the disturbance: the amplitude of the harmonic (disturbance models 0 and 1), the whole |d| (bounded rate, model 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" max="1000000" start="200"/>
    </ScalarVariable>
    <ScalarVariable name="d_bias_max" valueReference="31" description="Declared bound on the constant part of the disturbance (road grade, mass or drag error); also in b_e" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" max="1000000" start="100"/>
    </ScalarVariable>
    <ScalarVariable name="lead_accel" valueReference="32" description="Lead vehicle acceleration back to v_l0 (lead_profile 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.001" max="100" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="lead_hold" valueReference="33" description="Time the lead holds its low and its high speed (lead_profile 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="1000000" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="dist_phase" valueReference="34" description="Phase of the harmonic disturbance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-1000" max="1000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="cut_in_gap" valueReference="35" description="A car cutting in: at t = cut_in_t the lead is replaced by a car cut_in_gap ahead of the follower, driving on at cut_in_v (the plant&apos;s output lead_changed is 1 after that step); 0 = no cut-in" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="100000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="cut_in_t" valueReference="36" description="Time of the cut-in (cut_in_gap &gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="1000000" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="cut_in_v" valueReference="37" description="Speed of the car that cuts in, held from then on (cut_in_gap &gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0" max="150" start="14"/>
    </ScalarVariable>
    <ScalarVariable name="lead_changed" valueReference="38" description="1 when a new lead cut in during the last communication step (cut_in_gap), else 0" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="39" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2" dependencies="9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="3" dependencies="9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="4" dependencies="9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="5" dependencies="9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="6" dependencies="9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="7" dependencies="9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="8" dependencies="9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="39" dependencies="9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
