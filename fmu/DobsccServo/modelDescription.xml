<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DobsccServo" guid="{a10fc49d-b212-172a-bbf9-6e3e0374e847}" description="Disturbance-observer-based safety-critical position-limited servo controller (CBF-CLF QP, nonlinear disturbance observer, sampled-data certificate)" version="0.3.0" generationTool="fmi2-export 0.3.0" generationDateAndTime="2026-01-01T00:00:00Z" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="DobsccServo" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="rad2/s2">
      <BaseUnit s="-2" rad="2"/>
    </Unit>
    <Unit name="rad2/s3">
      <BaseUnit s="-3" rad="2"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="rad/(N.m)2">
      <BaseUnit kg="-2" m="-4" s="4" rad="1"/>
    </Unit>
    <Unit name="s6/rad4">
      <BaseUnit s="6" rad="-4"/>
    </Unit>
    <Unit name="1/(N.m)2">
      <BaseUnit kg="-2" m="-4" s="4"/>
    </Unit>
    <Unit name="1/s2">
      <BaseUnit s="-2"/>
    </Unit>
    <Unit name="N.m/s">
      <BaseUnit kg="1" m="2" s="-3"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Initialization, resets, parameter changes and other events"/>
    <Category name="logStatusWarning" description="Warnings: a run that is not or no longer certified, a sample with no certified input (fallback applied)"/>
    <Category name="logStatusError" description="Errors: illegal call sequences, invalid values, refused steps"/>
    <Category name="logAll" description="Everything, including per-step diagnostics"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="theta" valueReference="0" description="Measured joint angle" causality="input" variability="continuous">
      <Real unit="rad" min="-10000" max="10000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="theta_dot" valueReference="1" description="Measured joint speed" causality="input" variability="continuous">
      <Real unit="rad/s" min="-100000" max="100000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="2" description="Input to apply over the next step: u = u_bar + k_d d_hat (10) of this sample, or of latency_steps samples ago; held when no input arrived since the last step" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="u_bar" valueReference="3" description="Nominal input from the QP (17)/(29)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="d_hat" valueReference="4" description="Disturbance estimate d_hat = C xi_hat of the observer (8)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="h" valueReference="5" description="Barrier h (2) at the sample" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="h_e" valueReference="6" description="h_e = h - beta e_bar^2 / 2 (12) with the certified error bound e_bar = e_bound (Theorem 1&apos;s quantity; mode 2 does not need it)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="V" valueReference="7" description="CLF V at the sample" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad2/s2"/>
    </ScalarVariable>
    <ScalarVariable name="delta" valueReference="8" description="CLF slack delta of the QP" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad2/s3"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="9" description="Mode 2: the effective margin phi of (21) at the chosen input, Lf h + Lg1 h u_bar + beta_c h - psi; 0 otherwise" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="e_bound" valueReference="10" description="Certified bound on |d - d_hat| at the sample" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="qp_status" valueReference="11" description="0 = QP solved, 1 = no certified input: fallback applied (mode 2: the input with the largest certificate)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="precondition_ok" valueReference="12" description="Mode 2: 1 when this sample certifies h &gt;= 0 until the next one (certified_set = 2): h(x_k) &gt;= 0, a certified input, nothing measured outside the class over the last hold (a new lead is not outside it) and the observer&apos;s envelope valid (after a violation it is re-seeded from the class once the innovations were consistent for 0.5 s); mode 1, 1 while Theorem 1&apos;s precondition h_e(x0, 0) &gt; 0 holds and nothing left the class; mode 0, always 0 (SCC makes no claim under a disturbance)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="mode" valueReference="13" description="Controller: 0 = SCC (nominal CBF-CLF QP), 1 = DOBSCC with the continuous constraint (13) as published, 2 = sampled-data DOBSCC (21) certified over the whole hold" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="latency_steps" valueReference="14" description="Steps between a sample and the application of its input: 0 = u applied in the step it was computed for (masters that set inputs, then read u), 1 = applied one step late (Jacobi masters such as libcosim read u after the step); the certificate covers the inputs already decided and the observer uses the input actually applied" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="4" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="T_s" valueReference="15" description="Sampling period T: the longest hold covered by the certificate; a communication step longer than T_s is refused" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="10" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="J" valueReference="16" description="Joint inertia" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0.000001" max="1000" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="b" valueReference="17" description="Viscous friction" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" min="0" max="1000" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="u_max" valueReference="18" description="Torque limit |u| &lt;= u_max" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" min="0" max="10000" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="theta_max" valueReference="19" description="Position limit: safe set theta &lt;= theta_max" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-1000" max="1000" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="theta_ref" valueReference="20" description="Position reference of the CLF (may lie beyond theta_max: the barrier stops the joint)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" min="-1000" max="1000" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="k" valueReference="21" description="CLF gain: V = (theta_dot + k (theta - theta_ref))^2" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" min="0" max="10000" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="t_h" valueReference="22" description="Reaction time in h = theta_max - theta - t_h w - w^2 / (2 a_e), w = max(theta_dot, 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="10" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="beta_c" valueReference="23" description="CBF rate beta_c; Theorem 1 needs 2 beta_e &gt; beta_c &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0" max="1000000" start="20"/>
    </ScalarVariable>
    <ScalarVariable name="sigma" valueReference="24" description="CLF rate sigma (mode 2: sigma_d = 1 - exp(-sigma T_s))" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" min="0" max="1000000" start="10"/>
    </ScalarVariable>
    <ScalarVariable name="beta_e" valueReference="25" description="Observer error decay rate beta_e of Lemma 1 used by mode 1 (2 beta_e &gt; beta_c)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0" max="1000000" start="20"/>
    </ScalarVariable>
    <ScalarVariable name="beta" valueReference="26" description="Weight beta of h_e = h - beta e^2/2 (12), used by mode 1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/(N.m)2" min="0" max="1000000000000" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="mu" valueReference="27" description="Penalty mu of the CLF slack delta in the QP (17)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s6/rad4" min="0" max="1000000000000" start="0.0001"/>
    </ScalarVariable>
    <ScalarVariable name="H" valueReference="28" description="Weight H of (u_bar - u_ref)^2 in the QP (17)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/(N.m)2" min="0" max="1000000000000" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="omega" valueReference="29" description="Angular frequency of the harmonic disturbance model A = [0 1; -omega^2 0], C = [1 0] (31)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0" max="100000" start="12.566370614359172"/>
    </ScalarVariable>
    <ScalarVariable name="l_1" valueReference="30" description="Observer gain: r(x) = [l_1 J theta_dot; l_2 J theta_dot]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="-1000000000" max="1000000000" start="40"/>
    </ScalarVariable>
    <ScalarVariable name="l_2" valueReference="31" description="Observer gain: second coefficient of r(x)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s2" min="-1000000000" max="1000000000" start="400"/>
    </ScalarVariable>
    <ScalarVariable name="xi_hat0_1" valueReference="32" description="Observer initial estimate of the harmonic part of the disturbance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" min="-1000000" max="1000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="xi_hat0_2" valueReference="33" description="Observer initial estimate of the disturbance rate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/s" min="-1000000000" max="1000000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="xi_err0_max" valueReference="34" description="Declared bound on the initial error of the harmonic estimate, sqrt(e^2 + (e&apos;/omega)^2) (a bias estimate starts at 0, its error within the bias bound)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" min="0" max="1000000" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="d_max" valueReference="35" description="Declared bound on the disturbance: the amplitude of the harmonic (disturbance models 0 and 1), the whole |d| (bounded rate, model 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m" min="0" max="1000000" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="dd_max" valueReference="36" description="Declared disturbance rate bound |d&apos;| &lt;= dd_max (at least omega d_max for the harmonic class)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/s" min="0" max="1000000000" start="6.283185307179586"/>
    </ScalarVariable>
    <ScalarVariable name="psi" valueReference="37" description="Mode 2: psi(u_bar), the certified lower bound on h&apos; + beta_c h over the hold (&gt;= 0 when qp_status = 0); 0 otherwise" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="h_cert" valueReference="38" description="Mode 2: a lower bound on the barrier the certificate keeps (h rounded down, or a tighter set of the model&apos;s that accounts for an actuator&apos;s force in flight, whose h_cert &gt;= 0 implies h &gt;= 0), from the sample over the commands in flight to the start of its command&apos;s window; &gt;= 0 at every certified sample. h in modes 0 and 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="certified_set" valueReference="39" description="Mode 2: which set this sample certifies until the next: 2 = the barrier h (precondition_ok = 1); 1 = the collision barrier h_c (h &lt; 0 after a cut-in or a bad start, being restored at h_restore_rate: no collision until the next sample); 0 = none (h_c &lt; 0 too, or the class left: the proper response or the fallback is applied). 0 in modes 0 and 1" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="h_c" valueReference="40" description="The collision barrier h_c at the sample (h without its headway term; h &lt;= h_c): the set certified while h &lt; 0" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="since_change" valueReference="41" description="Time since the exogenous source last changed (for the ACC: the last new lead, announced by lead_changed or detected from a jump), or since the first sample" causality="output" variability="continuous" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="4" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="5" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="6" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="7" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="8" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="9" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="10" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="13" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="38" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="39" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="40" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="41" dependencies="1 2" dependenciesKind="dependent dependent"/>
      <Unknown index="42" dependencies="1 2" dependenciesKind="dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="4" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="5" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="6" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="7" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="8" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="9" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="10" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="11" dependencies="14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="12" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="13" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="38" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="39" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="40" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="41" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="42" dependencies="1 2 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
