<routes>
  <!-- the lead follows platoon.profile.csv (scripted by sumo-loop); the eight followers are
       dobscc vehicles, 95 m apart at 25 m/s -->
  <vType id="leader" accel="3" decel="9" emergencyDecel="9" length="5" minGap="2" maxSpeed="40" sigma="0" color="0.5,0.5,0.5"/>
  <vType id="dobscc" accel="3" decel="7" emergencyDecel="7" length="5" minGap="2" maxSpeed="25" sigma="0" tau="1.0" color="0,0,1"/>
  <route id="r" edges="road"/>
  <vehicle id="lead" type="leader" route="r" depart="0" departPos="900" departSpeed="25"/>
  <vehicle id="f1" type="dobscc" route="r" depart="0" departPos="800" departSpeed="25"/>
  <vehicle id="f2" type="dobscc" route="r" depart="0" departPos="700" departSpeed="25"/>
  <vehicle id="f3" type="dobscc" route="r" depart="0" departPos="600" departSpeed="25"/>
  <vehicle id="f4" type="dobscc" route="r" depart="0" departPos="500" departSpeed="25"/>
  <vehicle id="f5" type="dobscc" route="r" depart="0" departPos="400" departSpeed="25"/>
  <vehicle id="f6" type="dobscc" route="r" depart="0" departPos="300" departSpeed="25"/>
  <vehicle id="f7" type="dobscc" route="r" depart="0" departPos="200" departSpeed="25"/>
  <vehicle id="f8" type="dobscc" route="r" depart="0" departPos="100" departSpeed="25"/>
</routes>
