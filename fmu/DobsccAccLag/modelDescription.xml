<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DobsccAccLag" guid="{803154ce-8db5-3206-7e3f-9ba6eb938b13}" description="Disturbance-observer-based safety-critical adaptive cruise controller for a vehicle with a powertrain lag, a dead time, an uncertain mass and a disturbance of bounded rate (certified from the first sample)" version="0.3.0" generationTool="fmi2-export 0.3.0" generationDateAndTime="2026-01-01T00:00:00Z" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="DobsccAccLag" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="m2/s2">
      <BaseUnit m="2" s="-2"/>
    </Unit>
    <Unit name="m2/s3">
      <BaseUnit m="2" s="-3"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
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
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="m/kg2">
      <BaseUnit kg="-2" m="1"/>
    </Unit>
    <Unit name="s6/m4">
      <BaseUnit m="-4" s="6"/>
    </Unit>
    <Unit name="1/N2">
      <BaseUnit kg="-2" m="-2" s="4"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="kg.s/m">
      <BaseUnit kg="1" m="-1" s="1"/>
    </Unit>
    <Unit name="kg/m">
      <BaseUnit kg="1" m="-1"/>
    </Unit>
    <Unit name="kg/s">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N.s/m2">
      <BaseUnit kg="1" m="-1" s="-1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Initialization, resets, parameter changes and other events"/>
    <Category name="logStatusWarning" description="Warnings: a run that is not or no longer certified, a sample with no certified input (fallback applied)"/>
    <Category name="logStatusError" description="Errors: illegal call sequences, invalid values, refused steps"/>
    <Category name="logAll" description="Everything, including per-step diagnostics"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="v" valueReference="0" description="Measured follower speed" causality="input" variability="continuous">
      <Real unit="m/s" min="-50" max="150" start="20"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="1" description="Measured gap to the lead vehicle" causality="input" variability="continuous">
      <Real unit="m" min="-10000" max="1000000" start="100"/>
    </ScalarVariable>
    <ScalarVariable name="v_l" valueReference="2" description="Measured lead vehicle speed" causality="input" variability="continuous">
      <Real unit="m/s" min="-50" max="150" start="14"/>
    </ScalarVariable>
    <ScalarVariable name="F" valueReference="3" description="Force the powertrain delivers now (wheel torque over wheel radius); within the saturation [-c_d m_max g, c_a m_max g]" causality="input" variability="continuous">
      <Real unit="N" min="-10000000" max="10000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="u" valueReference="4" description="Input to apply over the next step: u = u_bar + k_d d_hat (10) of this sample, or of latency_steps samples ago; held when no input arrived since the last step" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="u_bar" valueReference="5" description="Nominal input from the QP (17)/(29)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="d_hat" valueReference="6" description="Disturbance estimate d_hat = C xi_hat of the observer (8)" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <ScalarVariable name="h" valueReference="7" description="Barrier h (2) at the sample" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="h_e" valueReference="8" description="h_e = h - beta e_bar^2 / 2 (12) with the certified error bound e_bar = e_bound (Theorem 1&apos;s quantity; mode 2 does not need it)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="V" valueReference="9" description="CLF V at the sample" causality="output" variability="continuous" initial="calculated">
      <Real unit="m2/s2"/>
    </ScalarVariable>
    <ScalarVariable name="delta" valueReference="10" description="CLF slack delta of the QP" causality="output" variability="continuous" initial="calculated">
      <Real unit="m2/s3"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="11" description="Mode 2: the effective margin phi of (21) at the chosen input, Lf h + Lg1 h u_bar + beta_c h - psi; 0 otherwise" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="e_bound" valueReference="12" description="Certified bound on |d - d_hat| at the sample" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <ScalarVariable name="qp_status" valueReference="13" description="0 = QP solved, 1 = no certified input: fallback applied (mode 2: the input with the largest certificate)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="precondition_ok" valueReference="14" description="Mode 2: 1 when this sample certifies h &gt;= 0 until the next one (certified_set = 2): h(x_k) &gt;= 0, a certified input, nothing measured outside the class over the last hold (a new lead is not outside it) and the observer&apos;s envelope valid (after a violation it is re-seeded from the class once the innovations were consistent for 0.5 s); mode 1, 1 while Theorem 1&apos;s precondition h_e(x0, 0) &gt; 0 holds and nothing left the class; mode 0, always 0 (SCC makes no claim under a disturbance)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="mode" valueReference="15" description="Controller: 0 = SCC (nominal CBF-CLF QP), 1 = DOBSCC with the continuous constraint (13) as published, 2 = sampled-data DOBSCC (21) certified over the whole hold" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="latency_steps" valueReference="16" description="Steps between a sample and the application of its input: 0 = u applied in the step it was computed for (masters that set inputs, then read u), 1 = applied one step late (Jacobi masters such as libcosim read u after the step); the certificate covers the inputs already decided and the observer uses the input actually applied" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="4" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="T_s" valueReference="17" description="Sampling period T: the longest hold covered by the certificate; a communication step longer than T_s is refused" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="10" start="0.01"/>
    </ScalarVariable>
    <ScalarVariable name="m" valueReference="18" description="Vehicle mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1" max="1000000" start="1650"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="19" description="Gravitational acceleration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.1" max="100" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="f0" valueReference="20" description="Rolling resistance constant of F_r = f0 + f1 v + f2 v^2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0" max="100000" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="f1" valueReference="21" description="Linear drag coefficient of F_r" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="0" max="10000" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="f2" valueReference="22" description="Quadratic drag coefficient of F_r" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s2/m2" min="0" max="1000" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="c_a" valueReference="23" description="Largest traction force as a fraction of m g: the powertrain saturates at c_a m g (true mass)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="10" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="c_d" valueReference="24" description="Largest braking force as a fraction of m g: the brakes saturate at -c_d m g (true mass)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="10" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="T_h" valueReference="25" description="Lookahead (time headway) T_h in h" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="100" start="1.8"/>
    </ScalarVariable>
    <ScalarVariable name="v_d" valueReference="26" description="Desired speed of the CLF V = (v - v_d)^2" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s" min="0" max="200" start="24"/>
    </ScalarVariable>
    <ScalarVariable name="k_v" valueReference="27" description="Speed gain of the reference force u_ref = F_r(v) - m k_v (v - v_d)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" min="0" max="100" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="beta_c" valueReference="28" description="CBF rate beta_c; Theorem 1 needs 2 beta_e &gt; beta_c &gt; 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0" max="1000000" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="sigma" valueReference="29" description="CLF rate sigma (mode 2: sigma_d = 1 - exp(-sigma T_s))" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/s" min="0" max="1000000" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="beta_e" valueReference="30" description="Observer error decay rate beta_e of Lemma 1 used by mode 1 (2 beta_e &gt; beta_c)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" min="0" max="1000000" start="10"/>
    </ScalarVariable>
    <ScalarVariable name="beta" valueReference="31" description="Weight beta of h_e = h - beta e^2/2 (12), used by mode 1" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/kg2" min="0" max="1000000000000" start="0.0033333333333333335"/>
    </ScalarVariable>
    <ScalarVariable name="mu" valueReference="32" description="Penalty mu of the CLF slack delta in the QP (17)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="s6/m4" min="0" max="1000000000000" start="0.02"/>
    </ScalarVariable>
    <ScalarVariable name="H" valueReference="33" description="Weight H of (u_bar - u_ref)^2 in the QP (17)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="1/N2" min="0" max="1000000000000" start="0.0000007346189164370983"/>
    </ScalarVariable>
    <ScalarVariable name="omega" valueReference="34" description="Angular frequency of the harmonic disturbance model A = [0 1; -omega^2 0], C = [1 0] (31)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" min="0" max="100000" start="6.283185307179586"/>
    </ScalarVariable>
    <ScalarVariable name="l_1" valueReference="35" description="Observer gain: first coefficient of r(x) = [l_1 v; l_2 v]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.s/m" min="0" max="1000000000" start="3363.9"/>
    </ScalarVariable>
    <ScalarVariable name="l_2" valueReference="36" description="Observer gain: second coefficient of r(x) = [l_1 v; l_2 v]" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m" min="0" max="1000000000" start="16819.5"/>
    </ScalarVariable>
    <ScalarVariable name="xi_hat0_1" valueReference="37" description="Observer initial estimate of the harmonic part of the disturbance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="-1000000" max="1000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="xi_hat0_2" valueReference="38" description="Observer initial estimate of the disturbance rate" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/s" min="-1000000000" max="1000000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="xi_err0_max" valueReference="39" description="Declared bound on the initial error of the harmonic estimate, sqrt(e^2 + (e&apos;/omega)^2) (a bias estimate starts at 0, its error within the bias bound)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" max="1000000" start="300"/>
    </ScalarVariable>
    <ScalarVariable name="d_max" valueReference="40" description="Declared bound on the disturbance: the amplitude of the harmonic (disturbance models 0 and 1), the whole |d| (bounded rate, model 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" max="1000000" start="300"/>
    </ScalarVariable>
    <ScalarVariable name="dd_max" valueReference="41" description="Declared disturbance rate bound |d&apos;| &lt;= dd_max (at least omega d_max for the harmonic class)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/s" min="0" max="1000000000" start="100"/>
    </ScalarVariable>
    <ScalarVariable name="disturbance_model" valueReference="42" description="Disturbance model: 0 = harmonic of frequency omega (31); 1 = constant bias plus that harmonic, |bias| &lt;= d_bias_max; 2 = bounded rate: any waveform with |d| &lt;= d_max, |d&apos;| &lt;= dd_max" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="d_bias_max" valueReference="43" description="Declared bound on the constant part of the disturbance (disturbance_model 1); also in b_e" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" max="1000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="d_standstill" valueReference="44" description="Gap kept at standstill (braking-distance barrier)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="1000" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="a_lead_max" valueReference="45" description="Strongest braking (and acceleration) of the lead vehicle, |v_l&apos;| &lt;= a_lead_max, to a standstill: in the braking-distance barrier, and as the rate bound of v_l in mode 2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.001" max="100" start="9"/>
    </ScalarVariable>
    <ScalarVariable name="tau_min" valueReference="46" description="Shortest powertrain lag the certificate covers (tau_min = tau_max = 0: no lag, the ACC&apos;s model)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="10" start="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="tau_max" valueReference="47" description="Longest powertrain lag the certificate covers" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="10" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="f2_lag" valueReference="48" description="Quadratic drag inside the powertrain&apos;s lag: F&apos; = (sat(u(t - D)) - F) / tau - f2_lag v^2 (the ARCH-COMP ACC benchmark&apos;s vehicle, per unit mass, has m mu = 1e-4)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m2" min="0" max="10000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="input_delay" valueReference="49" description="Dead time D between a command and the powertrain acting on it (a whole number of T_s for the controller)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="m_min" valueReference="50" description="Lightest mass the certificate covers (b_e uses it)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1" max="1000000" start="1500"/>
    </ScalarVariable>
    <ScalarVariable name="m_max" valueReference="51" description="Heaviest mass the certificate covers" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1" max="1000000" start="2100"/>
    </ScalarVariable>
    <ScalarVariable name="psi" valueReference="52" description="Mode 2: psi(u_bar), the certified lower bound on h&apos; + beta_c h over the hold (&gt;= 0 when qp_status = 0); 0 otherwise" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="h_cert" valueReference="53" description="Mode 2: a lower bound on the barrier the certificate keeps (h rounded down, or a tighter set of the model&apos;s that accounts for an actuator&apos;s force in flight, whose h_cert &gt;= 0 implies h &gt;= 0), from the sample over the commands in flight to the start of its command&apos;s window; &gt;= 0 at every certified sample. h in modes 0 and 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="certified_set" valueReference="54" description="Mode 2: which set this sample certifies until the next: 2 = the barrier h (precondition_ok = 1); 1 = the collision barrier h_c (h &lt; 0 after a cut-in or a bad start, being restored at h_restore_rate: no collision until the next sample); 0 = none (h_c &lt; 0 too, or the class left: the proper response or the fallback is applied). 0 in modes 0 and 1" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="h_c" valueReference="55" description="The collision barrier h_c at the sample (h without its headway term; h &lt;= h_c): the set certified while h &lt; 0" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="since_change" valueReference="56" description="Time since the exogenous source last changed (for the ACC: the last new lead, announced by lead_changed or detected from a jump), or since the first sample" causality="output" variability="continuous" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="h_restore_rate" valueReference="57" description="Outside the safe set (h &lt; 0: a cut-in, a bad start): the rate h is restored at, h&apos; &gt;= h_restore_rate with the lead at its present speed, while that takes at most a_comfort" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0" max="100" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="a_comfort" valueReference="58" description="Outside the safe set (h &lt; 0, or right after a new lead): the largest deceleration spent on restoring h, or on taking up the certificate of h or h_c, beyond what stopping the closing on the lead needs (a certificate already held may need more)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0" max="100" start="2.5"/>
    </ScalarVariable>
    <ScalarVariable name="lead_changed" valueReference="59" description="1 at a sample where the lead vehicle is a new one (a cut-in, a cut-out, a lane change, the lead leaving the road, the first lead appearing), else 0: the lead&apos;s checks restart there instead of counting the jump against its class (a jump in the gap or the lead&apos;s speed beyond what one lead can do is detected without it)" causality="input" variability="continuous">
      <Real unit="1" min="0" max="1" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="v_fade" valueReference="60" description="Speed below which the time headway of h fades: T_h psi(v) with psi(v) = v^2 / v_fade below v_fade and v above, so that a car comes to rest in finite time behind a stopped lead (0: T_h v at every speed, whose last approach never ends); with a lag only" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0" max="50" start="10"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="6" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="7" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="8" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="9" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="10" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="11" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="12" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="15" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="53" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="54" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="55" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="56" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
      <Unknown index="57" dependencies="1 2 3 4 60" dependenciesKind="dependent dependent dependent dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="6" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="7" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="8" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="9" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="10" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="11" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="12" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="13" dependencies="16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="14" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="15" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="53" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="54" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="55" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="56" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="57" dependencies="1 2 3 4 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 58 59 60 61" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
