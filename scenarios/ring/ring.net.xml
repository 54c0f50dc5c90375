<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-17T22:02:31.235293+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="ring/ring.nod.xml"/>
        <edge-files value="ring/ring.edg.xml"/>
    </input>

    <output>
        <output-file value="ring/ring.net.xml"/>
    </output>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="36.61,36.61" convBoundary="0.00,0.00,73.21,73.21" origBoundary="-36.61,-36.61,36.61,36.61" projParameter="!"/>

    <edge id=":n0_0" function="internal">
        <lane id=":n0_0_0" index="0" speed="30.00" length="0.15" shape="74.81,36.53 74.81,36.58 74.81,36.61 74.81,36.64 74.81,36.69"/>
    </edge>
    <edge id=":n1_0" function="internal">
        <lane id=":n1_0_0" index="0" speed="30.00" length="0.16" shape="63.68,63.56 63.64,63.60 63.62,63.62 63.60,63.64 63.56,63.68"/>
    </edge>
    <edge id=":n2_0" function="internal">
        <lane id=":n2_0_0" index="0" speed="30.00" length="0.15" shape="36.69,74.81 36.64,74.81 36.61,74.81 36.58,74.81 36.53,74.81"/>
    </edge>
    <edge id=":n3_0" function="internal">
        <lane id=":n3_0_0" index="0" speed="30.00" length="0.16" shape="9.65,63.68 9.61,63.64 9.59,63.62 9.57,63.60 9.53,63.56"/>
    </edge>
    <edge id=":n4_0" function="internal">
        <lane id=":n4_0_0" index="0" speed="30.00" length="0.16" shape="-1.60,36.69 -1.60,36.64 -1.60,36.61 -1.60,36.58 -1.60,36.53"/>
    </edge>
    <edge id=":n5_0" function="internal">
        <lane id=":n5_0_0" index="0" speed="30.00" length="0.16" shape="9.53,9.65 9.57,9.61 9.59,9.59 9.61,9.57 9.65,9.53"/>
    </edge>
    <edge id=":n6_0" function="internal">
        <lane id=":n6_0_0" index="0" speed="30.00" length="0.16" shape="36.53,-1.60 36.58,-1.60 36.61,-1.60 36.64,-1.60 36.69,-1.60"/>
    </edge>
    <edge id=":n7_0" function="internal">
        <lane id=":n7_0_0" index="0" speed="30.00" length="0.16" shape="63.56,9.53 63.60,9.57 63.62,9.59 63.64,9.61 63.68,9.65"/>
    </edge>

    <edge id="e0" from="n0" to="n1" priority="-1" shape="73.21,36.61 73.04,40.19 72.51,43.75 71.63,47.23 70.42,50.61 68.89,53.86 67.04,56.94 64.90,59.83 62.49,62.49">
        <lane id="e0_0" index="0" speed="30.00" length="29.84" shape="74.81,36.69 74.63,40.35 74.08,44.06 73.16,47.70 71.90,51.22 70.30,54.61 68.37,57.83 66.14,60.85 63.68,63.56"/>
    </edge>
    <edge id="e1" from="n1" to="n2" priority="-1" shape="62.49,62.49 59.83,64.90 56.94,67.04 53.86,68.89 50.61,70.42 47.23,71.63 43.75,72.51 40.19,73.04 36.61,73.21">
        <lane id="e1_0" index="0" speed="30.00" length="29.84" shape="63.56,63.68 60.85,66.14 57.83,68.37 54.61,70.30 51.22,71.90 47.70,73.16 44.06,74.08 40.35,74.63 36.69,74.81"/>
    </edge>
    <edge id="e2" from="n2" to="n3" priority="-1" shape="36.61,73.21 33.02,73.04 29.46,72.51 25.98,71.63 22.60,70.42 19.35,68.89 16.27,67.04 13.38,64.90 10.72,62.49">
        <lane id="e2_0" index="0" speed="30.00" length="29.85" shape="36.53,74.81 32.86,74.63 29.15,74.08 25.51,73.16 21.99,71.90 18.60,70.30 15.38,68.37 12.36,66.14 9.65,63.68"/>
    </edge>
    <edge id="e3" from="n3" to="n4" priority="-1" shape="10.72,62.49 8.31,59.83 6.17,56.94 4.32,53.86 2.79,50.61 1.58,47.23 0.70,43.75 0.18,40.19 0.00,36.61">
        <lane id="e3_0" index="0" speed="30.00" length="29.83" shape="9.53,63.56 7.07,60.85 4.84,57.83 2.91,54.61 1.31,51.22 0.05,47.70 -0.87,44.06 -1.41,40.35 -1.60,36.69"/>
    </edge>
    <edge id="e4" from="n4" to="n5" priority="-1" shape="0.00,36.61 0.18,33.02 0.70,29.46 1.58,25.98 2.79,22.60 4.32,19.35 6.17,16.27 8.31,13.38 10.72,10.72">
        <lane id="e4_0" index="0" speed="30.00" length="29.84" shape="-1.60,36.53 -1.41,32.86 -0.87,29.15 0.05,25.51 1.31,21.99 2.91,18.60 4.84,15.38 7.07,12.36 9.53,9.65"/>
    </edge>
    <edge id="e5" from="n5" to="n6" priority="-1" shape="10.72,10.72 13.38,8.31 16.27,6.17 19.35,4.32 22.60,2.79 25.98,1.58 29.46,0.70 33.02,0.18 36.61,0.00">
        <lane id="e5_0" index="0" speed="30.00" length="29.84" shape="9.65,9.53 12.36,7.07 15.38,4.84 18.60,2.91 21.99,1.31 25.51,0.05 29.15,-0.87 32.86,-1.41 36.53,-1.60"/>
    </edge>
    <edge id="e6" from="n6" to="n7" priority="-1" shape="36.61,0.00 40.19,0.18 43.75,0.70 47.23,1.58 50.61,2.79 53.86,4.32 56.94,6.17 59.83,8.31 62.49,10.72">
        <lane id="e6_0" index="0" speed="30.00" length="29.83" shape="36.69,-1.60 40.35,-1.41 44.06,-0.87 47.70,0.05 51.22,1.31 54.61,2.91 57.83,4.84 60.85,7.07 63.56,9.53"/>
    </edge>
    <edge id="e7" from="n7" to="n0" priority="-1" shape="62.49,10.72 64.90,13.38 67.04,16.27 68.89,19.35 70.42,22.60 71.63,25.98 72.51,29.46 73.04,33.02 73.21,36.61">
        <lane id="e7_0" index="0" speed="30.00" length="29.85" shape="63.68,9.65 66.14,12.36 68.37,15.38 70.30,18.60 71.90,21.99 73.16,25.51 74.08,29.15 74.63,32.86 74.81,36.53"/>
    </edge>

    <junction id="n0" type="priority" x="73.21" y="36.61" incLanes="e7_0" intLanes=":n0_0_0" shape="76.41,36.46 73.21,36.61 76.41,36.76 76.41,36.61">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="n1" type="priority" x="62.49" y="62.49" incLanes="e0_0" intLanes=":n1_0_0" shape="64.86,64.64 62.49,62.49 64.64,64.86 64.75,64.75">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="n2" type="priority" x="36.61" y="73.21" incLanes="e1_0" intLanes=":n2_0_0" shape="36.76,76.41 36.61,73.21 36.46,76.41 36.61,76.41">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="n3" type="priority" x="10.72" y="62.49" incLanes="e2_0" intLanes=":n3_0_0" shape="8.57,64.86 10.72,62.49 8.35,64.64 8.46,64.75">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="n4" type="priority" x="0.00" y="36.61" incLanes="e3_0" intLanes=":n4_0_0" shape="-3.20,36.77 0.00,36.61 -3.20,36.45 -3.20,36.61">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="n5" type="priority" x="10.72" y="10.72" incLanes="e4_0" intLanes=":n5_0_0" shape="10.72,10.72 8.57,8.35 8.46,8.46 8.39,8.52">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="n6" type="priority" x="36.61" y="0.00" incLanes="e5_0" intLanes=":n6_0_0" shape="36.61,0.00 36.77,-3.20 36.61,-3.20 36.52,-3.20">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="n7" type="priority" x="62.49" y="10.72" incLanes="e6_0" intLanes=":n7_0_0" shape="62.49,10.72 64.86,8.57 64.75,8.46 64.69,8.39">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>

    <connection from="e0" to="e1" fromLane="0" toLane="0" via=":n1_0_0" dir="s" state="M"/>
    <connection from="e1" to="e2" fromLane="0" toLane="0" via=":n2_0_0" dir="s" state="M"/>
    <connection from="e2" to="e3" fromLane="0" toLane="0" via=":n3_0_0" dir="s" state="M"/>
    <connection from="e3" to="e4" fromLane="0" toLane="0" via=":n4_0_0" dir="s" state="M"/>
    <connection from="e4" to="e5" fromLane="0" toLane="0" via=":n5_0_0" dir="s" state="M"/>
    <connection from="e5" to="e6" fromLane="0" toLane="0" via=":n6_0_0" dir="s" state="M"/>
    <connection from="e6" to="e7" fromLane="0" toLane="0" via=":n7_0_0" dir="s" state="M"/>
    <connection from="e7" to="e0" fromLane="0" toLane="0" via=":n0_0_0" dir="s" state="M"/>

    <connection from=":n0_0" to="e0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n1_0" to="e1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n2_0" to="e2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n3_0" to="e3" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n4_0" to="e4" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n5_0" to="e5" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n6_0" to="e6" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n7_0" to="e7" fromLane="0" toLane="0" dir="s" state="M"/>

</net>
