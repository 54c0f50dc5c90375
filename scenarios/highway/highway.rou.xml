<routes>
  <!-- a two-lane highway: cars at up to 33 m/s overtake the dobscc vehicles (22 m/s) on the
       left and move back to the right lane in front of them (new leaders at small gaps, the
       gaps SUMO's lane-change model accepts for a follower that brakes at `decel`) -->
  <vType id="car" accel="2.6" decel="4.5" emergencyDecel="9" sigma="0.5" length="5" minGap="2.5" maxSpeed="33" lcKeepRight="10" lcSpeedGain="2"/>
  <vType id="dobscc" accel="3" decel="5" emergencyDecel="7" length="5" minGap="2" maxSpeed="22" sigma="0" color="0,0,1"/>
  <route id="r" edges="road"/>
  <flow id="fast" type="car" route="r" begin="0" end="60" period="4" departLane="1" departSpeed="max"/>
  <flow id="slow" type="car" route="r" begin="0" end="60" period="12" departLane="0" departSpeed="20"/>
  <vehicle id="d1" type="dobscc" route="r" depart="2" departLane="0" departSpeed="20"/>
  <vehicle id="d2" type="dobscc" route="r" depart="9" departLane="0" departSpeed="20"/>
  <vehicle id="d3" type="dobscc" route="r" depart="16" departLane="0" departSpeed="20"/>
  <vehicle id="d4" type="dobscc" route="r" depart="23" departLane="0" departSpeed="20"/>
</routes>
