<routes>
  <!-- Sugiyama et al. (2008): 22 cars on a ring, all at rest at first; 18 drive with
       SUMO's Krauss model with driver imperfection (stop-and-go waves), 4 are dobscc -->
  <vType id="car" accel="2.6" decel="4.5" emergencyDecel="9" sigma="0.5" length="5" minGap="2" maxSpeed="30"/>
  <vType id="dobscc" accel="3" decel="7" emergencyDecel="7" length="5" minGap="2" maxSpeed="30" sigma="0" color="0,0,1"/>
  <route id="from0" edges="e0 e1 e2 e3 e4 e5 e6 e7" repeat="60"/>
  <route id="from1" edges="e1 e2 e3 e4 e5 e6 e7 e0" repeat="60"/>
  <route id="from2" edges="e2 e3 e4 e5 e6 e7 e0 e1" repeat="60"/>
  <route id="from3" edges="e3 e4 e5 e6 e7 e0 e1 e2" repeat="60"/>
  <route id="from4" edges="e4 e5 e6 e7 e0 e1 e2 e3" repeat="60"/>
  <route id="from5" edges="e5 e6 e7 e0 e1 e2 e3 e4" repeat="60"/>
  <route id="from6" edges="e6 e7 e0 e1 e2 e3 e4 e5" repeat="60"/>
  <route id="from7" edges="e7 e0 e1 e2 e3 e4 e5 e6" repeat="60"/>
  <vehicle id="c0" type="car" route="from0" depart="0" departPos="5.50" departSpeed="0"/>
  <vehicle id="c1" type="car" route="from0" depart="0" departPos="16.35" departSpeed="0"/>
  <vehicle id="d2" type="dobscc" route="from0" depart="0" departPos="27.20" departSpeed="0"/>
  <vehicle id="c3" type="car" route="from1" depart="0" departPos="8.21" departSpeed="0"/>
  <vehicle id="c4" type="car" route="from1" depart="0" departPos="19.06" departSpeed="0"/>
  <vehicle id="c5" type="car" route="from2" depart="0" departPos="0.07" departSpeed="0"/>
  <vehicle id="c6" type="car" route="from2" depart="0" departPos="10.93" departSpeed="0"/>
  <vehicle id="c7" type="car" route="from2" depart="0" departPos="21.78" departSpeed="0"/>
  <vehicle id="d8" type="dobscc" route="from3" depart="0" departPos="2.79" departSpeed="0"/>
  <vehicle id="c9" type="car" route="from3" depart="0" departPos="13.64" departSpeed="0"/>
  <vehicle id="c10" type="car" route="from3" depart="0" departPos="24.49" departSpeed="0"/>
  <vehicle id="c11" type="car" route="from4" depart="0" departPos="5.50" departSpeed="0"/>
  <vehicle id="c12" type="car" route="from4" depart="0" departPos="16.35" departSpeed="0"/>
  <vehicle id="d13" type="dobscc" route="from4" depart="0" departPos="27.20" departSpeed="0"/>
  <vehicle id="c14" type="car" route="from5" depart="0" departPos="8.21" departSpeed="0"/>
  <vehicle id="c15" type="car" route="from5" depart="0" departPos="19.06" departSpeed="0"/>
  <vehicle id="c16" type="car" route="from6" depart="0" departPos="0.07" departSpeed="0"/>
  <vehicle id="c17" type="car" route="from6" depart="0" departPos="10.93" departSpeed="0"/>
  <vehicle id="c18" type="car" route="from6" depart="0" departPos="21.78" departSpeed="0"/>
  <vehicle id="d19" type="dobscc" route="from7" depart="0" departPos="2.79" departSpeed="0"/>
  <vehicle id="c20" type="car" route="from7" depart="0" departPos="13.64" departSpeed="0"/>
  <vehicle id="c21" type="car" route="from7" depart="0" departPos="24.49" departSpeed="0"/>
</routes>
