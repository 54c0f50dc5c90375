<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="AccVehicleLag" guid="{84a5be43-b3d8-bb70-5dc0-f2e41adc69f5}" description="Follower vehicle with a first-order powertrain lag, a dead time, its true mass, road grade with rolling hills, gusts and a lead vehicle, integrated with RK4 sub-steps" version="0.3.0" generationTool="fmi2-export 0.3.0" generationDateAndTime="2026-01-01T00:00:00Z" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="AccVehicleLag" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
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
    <ScalarVariable name="u" valueReference="0" description="Commanded wheel force (the powertrain delivers it after input_delay through the lag tau_act, saturated at -c_d m g and c_a m g)" causality="input" variability="continuous">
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
    <ScalarVariable name="F" valueReference="5" description="Force the powertrain delivers now" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="dtheta" valueReference="6" description="True disturbance d (force g d on the follower: grade, hills, harmonic, bias, gusts)" causality="output" variability="continuous" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <ScalarVariable name="h" valueReference="7" description="The promise h = z - d_standstill - T_h v - v^2/(2 b_e) + v_l^2/(2 a_lead_max), b_e = c_d g - g d_max / m_min" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="h_min" valueReference="8" description="Minimum of h over the last communication step (RK4 sub-step points)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="z_min" valueReference="9" description="Smallest gap over the last communication step (RK4 sub-step points)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="m" valueReference="10" description="Vehicle mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1" max="1000000" start="1650"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="11" description="Gravitational acceleration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.1" max="100" start="9.81"/>
    </ScalarVariable>
    <ScalarVariable name="f0" valueReference="12" description="Rolling resistance constant of F_r = f0 + f1 v + f2 v^2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" min="0" max="100000" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="f1" valueReference="13" description="Linear drag coefficient of F_r" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="0" max="10000" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="f2" valueReference="14" description="Quadratic drag coefficient of F_r" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s2/m2" min="0" max="1000" start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="c_a" valueReference="15" description="Largest traction force as a fraction of m g: the powertrain saturates at c_a m g (true mass)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="10" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="c_d" valueReference="16" description="Largest braking force as a fraction of m g: the brakes saturate at -c_d m g (true mass)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.001" max="10" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="tau_act" valueReference="17" description="Time constant of the powertrain: F&apos; = (sat(u(t - D)) - F) / tau_act (0: F follows at once)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="10" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="input_delay" valueReference="18" description="Dead time D between a command and the powertrain acting on it (a whole number of T_s for the controller)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="2" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="p0" valueReference="19" description="Initial position of the follower" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="-1000000000" max="1000000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="v0" valueReference="20" description="Initial speed of the follower (the powertrain starts delivering the force that holds it)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0" max="150" start="20"/>
    </ScalarVariable>
    <ScalarVariable name="z0" valueReference="21" description="Initial gap to the lead vehicle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="100000" start="100"/>
    </ScalarVariable>
    <ScalarVariable name="v_l0" valueReference="22" description="Lead vehicle speed (constant, or before braking)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0" max="150" start="14"/>
    </ScalarVariable>
    <ScalarVariable name="lead_profile" valueReference="23" description="Lead speed profile: 0 = constant v_l0; 1 = brakes at brake_decel from brake_t0 down to v_l_min; 2 = stop-and-go from brake_t0 (brake to v_l_min, hold lead_hold, accelerate at lead_accel to v_l0, hold lead_hold, repeat); 3 = a braking pulse from brake_t0: the deceleration ramps to brake_decel over brake_ramp, holds lead_hold, ramps back over brake_ramp (speed floored at v_l_min)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="3" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="brake_t0" valueReference="24" description="Time the lead vehicle starts braking (lead_profile &gt;= 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="1000000" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="brake_decel" valueReference="25" description="Lead vehicle deceleration (lead_profile &gt;= 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.001" max="100" start="3"/>
    </ScalarVariable>
    <ScalarVariable name="v_l_min" valueReference="26" description="Lead speed at which braking stops (lead_profile &gt;= 1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0" max="150" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="lead_accel" valueReference="27" description="Lead vehicle acceleration back to v_l0 (lead_profile 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.001" max="100" start="1.5"/>
    </ScalarVariable>
    <ScalarVariable name="lead_hold" valueReference="28" description="Time the lead holds its low and its high speed (lead_profile 2), or its deceleration (3)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="1000000" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="brake_ramp" valueReference="29" description="Time over which the lead&apos;s deceleration ramps in and out (lead_profile 3)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.001" max="1000" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="grade" valueReference="30" description="Road grade (rise over run; &gt; 0 uphill): the force -m g grade" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="-0.5" max="0.5" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="hill_amp" valueReference="31" description="Amplitude of rolling hills: grade + hill_amp sin(2 pi p / hill_len)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="-0.5" max="0.5" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="hill_len" valueReference="32" description="Wavelength of the rolling hills" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="1" max="1000000" start="200"/>
    </ScalarVariable>
    <ScalarVariable name="dist_amp" valueReference="33" description="Amplitude of the harmonic disturbance dist_bias + dist_amp cos(2 pi dist_freq t + dist_phase) (force g d)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="-1000000" max="1000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="dist_freq" valueReference="34" description="Frequency of the harmonic disturbance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" min="0" max="1000" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="dist_phase" valueReference="35" description="Phase of the harmonic disturbance" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-1000" max="1000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="dist_bias" valueReference="36" description="Constant part of the disturbance (e.g. a drag or mass error)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="-1000000" max="1000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="gust_amp" valueReference="37" description="Gusts: gust_amp / sqrt(n) sum_i sin(2 pi f_i t + phi_i), n = gust_count, f_i and phi_i drawn from gust_seed (f_i uniform in (0, gust_freq_max]); |d&apos;| &lt;= 2 pi gust_freq_max gust_amp sqrt(n)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" max="1000000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="gust_count" valueReference="38" description="Number of sines in the gusts" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="16" start="4"/>
    </ScalarVariable>
    <ScalarVariable name="gust_freq_max" valueReference="39" description="Highest gust frequency" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Hz" min="0.001" max="100" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="gust_seed" valueReference="40" description="Seed of the gust frequencies and phases" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1000000000" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="max_substep" valueReference="41" description="Largest RK4 sub-step inside a communication step (h_min and z_min are taken over sub-step points)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.000001" max="0.1" start="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="T_h" valueReference="42" description="Lookahead (time headway) T_h in h" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="100" start="1.8"/>
    </ScalarVariable>
    <ScalarVariable name="d_standstill" valueReference="43" description="Gap kept at standstill (braking-distance barrier)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="1000" start="2"/>
    </ScalarVariable>
    <ScalarVariable name="a_lead_max" valueReference="44" description="Strongest braking (and acceleration) of the lead vehicle, |v_l&apos;| &lt;= a_lead_max, to a standstill: in the braking-distance barrier, and as the rate bound of v_l in mode 2" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0.001" max="100" start="9"/>
    </ScalarVariable>
    <ScalarVariable name="d_max" valueReference="45" description="Declared bound on the disturbance: the amplitude of the harmonic (disturbance models 0 and 1), the whole |d| (bounded rate, model 2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" max="1000000" start="300"/>
    </ScalarVariable>
    <ScalarVariable name="m_min" valueReference="46" description="Lightest mass the certificate covers (b_e uses it)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="1" max="1000000" start="1500"/>
    </ScalarVariable>
    <ScalarVariable name="cut_in_gap" valueReference="47" description="A car cutting in: at t = cut_in_t the lead is replaced by a car cut_in_gap ahead of the follower, driving on at cut_in_v (the plant&apos;s output lead_changed is 1 after that step); 0 = no cut-in" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="100000" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="cut_in_t" valueReference="48" description="Time of the cut-in (cut_in_gap &gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="1000000" start="5"/>
    </ScalarVariable>
    <ScalarVariable name="cut_in_v" valueReference="49" description="Speed of the car that cuts in, held from then on (cut_in_gap &gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0" max="150" start="14"/>
    </ScalarVariable>
    <ScalarVariable name="lead_changed" valueReference="50" description="1 when a new lead cut in during the last communication step (cut_in_gap), else 0" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="v_fade" valueReference="51" description="Speed below which the time headway of h fades: T_h psi(v) with psi(v) = v^2 / v_fade below v_fade and v above, so that a car comes to rest in finite time behind a stopped lead (0: T_h v at every speed, whose last approach never ends); with a lag only" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0" max="50" start="10"/>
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
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="51" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2" dependencies="11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="3" dependencies="11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="4" dependencies="11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="5" dependencies="11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="6" dependencies="11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="7" dependencies="11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="8" dependencies="11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="9" dependencies="11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="10" dependencies="11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="51" dependencies="11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 52" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
