<!-- Live demo: jk_simulator walks urdf/leg3.urdf on a treadmill force plate
     (config/sim_leg3.yaml), joint_kinetics_node estimates the joint moments
     and powers from its joint_states and force_plate/wrench
     (config/demo_leg3.yaml), robot_state_publisher gives tf, and rviz shows
     it all when a display is there.
       roslaunch joint_kinetics demo.launch                 (runs until Ctrl-C)
       roslaunch joint_kinetics demo.launch duration:=10 rviz:=false
     With duration > 0 the simulator exits after that many simulated seconds
     and, being required, ends the launch. Compare joint_efforts with
     true_efforts (the efforts the simulator applied) at equal stamps.
     moving_hip:=true moves the hip as a walking pelvis
     (config/sim_leg3_moving_hip.yaml): the simulator publishes world -> hip
     on /tf, the kinetics node takes the base's motion from it
     (~world_frame world), and /tf is recorded too. -->
<launch>
  <arg name="duration" default="0" doc="simulated seconds, then everything exits; 0 = forever"/>
  <arg name="rviz" default="$(eval optenv('DISPLAY', '') != '')" doc="start rviz (default: when DISPLAY is set)"/>
  <arg name="record" default="" doc="if set: a bag file recording record_topics (scripts/demo.sh, scripts/record_bag.sh)"/>
  <arg name="moving_hip" default="false" doc="the hip rises and falls as a walking pelvis (config/sim_leg3_moving_hip.yaml)"/>
  <arg name="record_topics" default="$(eval 'joint_states force_plate/wrench /tf_static true_efforts joint_efforts joint_powers' + (' /tf' if arg('moving_hip') else ''))" doc="topics to record"/>
  <arg name="record_args" default="" doc="more rosbag record options, e.g. --bz2"/>

  <param name="robot_description" textfile="$(find joint_kinetics)/urdf/leg3.urdf"/>
  <node name="jk_simulator" pkg="joint_kinetics" type="jk_simulator" output="screen" required="true">
    <rosparam command="load" file="$(find joint_kinetics)/config/sim_leg3.yaml" subst_value="true"/>
    <rosparam if="$(arg moving_hip)" command="load" file="$(find joint_kinetics)/config/sim_leg3_moving_hip.yaml" subst_value="true"/>
    <param name="duration" value="$(arg duration)"/>
    <!-- let the kinetics node and its tf listener connect before t = 0 -->
    <param name="start_delay" value="1.0"/>
  </node>
  <node name="joint_kinetics" pkg="joint_kinetics" type="joint_kinetics_node" output="screen">
    <rosparam command="load" file="$(find joint_kinetics)/config/demo_leg3.yaml"/>
    <param if="$(arg moving_hip)" name="world_frame" value="world"/>
  </node>
  <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher"/>
  <node if="$(eval record != '')" name="recorder" pkg="rosbag" type="record"
        args="-O $(arg record) $(arg record_args) $(arg record_topics)"/>
  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(find joint_kinetics)/config/demo.rviz"/>
</launch>
