<!-- Joint kinetics of a recorded trial: `rosbag play clock` of a bag with
     joint_states and force-plate wrenches, joint_kinetics_node on sim time,
     and rviz with robot_state_publisher when a display is there.
       roslaunch joint_kinetics playback.launch                    (the bundled bag)
       roslaunch joint_kinetics playback.launch bag:=/path/trial.bag model:=/path/model.urdf config:=/path/node.yaml
     Default: data/leg3_sim.bag, recorded from jk_simulator on urdf/leg3.urdf
     (scripts/record_bag.sh), with config/demo_leg3.yaml for the node. The bag's
     /tf_static carries the force-plate frame; its /true_efforts (what the
     simulator applied) are played too with truth:=true (the default when
     recording), for comparison with joint_efforts. A trial with a moving
     hip (data/leg3_sim_moving_hip.bag) needs world_frame:=world: the node
     then takes the hip's motion from the bag's /tf, which is played too.
     The launch ends when the bag has been played (unless loop or
     required:=false). -->
<launch>
  <arg name="bag" default="$(find joint_kinetics)/data/leg3_sim.bag" doc="bag to play"/>
  <arg name="model" default="$(find joint_kinetics)/urdf/leg3.urdf" doc="URDF of the recorded subject"/>
  <arg name="config" default="$(find joint_kinetics)/config/demo_leg3.yaml" doc="node parameters"/>
  <arg name="rate" default="1.0" doc="playback speed factor"/>
  <arg name="loop" default="false" doc="play the bag again and again (the node restarts at each jump back)"/>
  <arg name="rviz" default="$(eval optenv('DISPLAY', '') != '')" doc="start rviz (default: when DISPLAY is set)"/>
  <arg name="record" default="" doc="if set: bag file recording the node's outputs and the truth"/>
  <arg name="truth" default="$(eval record != '')" doc="also play /true_efforts (needs a subscriber: see the player)"/>
  <arg name="required" default="true" doc="end the launch when the bag has been played (false: keep the node and the player running, so that all the player queued is delivered)"/>
  <arg name="world_frame" default="" doc="the node's ~world_frame (a moving base, its pose on the bag's /tf); empty: config's"/>
  <arg name="topics" default="$(eval '/joint_states /force_plate/wrench /tf_static' + (' /tf' if arg('world_frame') else ''))" doc="the bag's input topics to play"/>

  <param name="/use_sim_time" value="true"/>
  <param name="robot_description" textfile="$(arg model)"/>
  <!-- for rviz only: the node needs no tf of the model's links, and as a
       second subscriber of joint_states it would let the player start
       before the node's joint_states connection is up (below) -->
  <node if="$(arg rviz)" name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher"/>
  <node name="joint_kinetics" pkg="joint_kinetics" type="joint_kinetics_node" output="screen">
    <rosparam command="load" file="$(arg config)"/>
    <param if="$(eval world_frame != '')" name="world_frame" value="$(arg world_frame)"/>
  </node>
  <!-- The player must not start before the node has subscribed, or the
       bag's first samples are lost to it. rosbag play 1.15's -d sleeps once,
       after advertising every topic, counted from the player's own start (not
       the node's); wait-for-subscribers then holds playback until every
       played topic has a subscriber (without rviz the node is the only one
       of joint_states and force_plate/wrench; with it, -d 2 covers the
       node's joint_states connection when robot_state_publisher's came
       first, if the node is up within 2 s of the player).
       Hence /true_efforts only when something listens to it.
       Played faster than the node follows, the player queues for it (up
       to 10000 messages per topic, 0.2 s of a 10 kHz plate at 5x) and drops
       that queue when it ends: with required:=false it stays alive after
       the bag (keep-alive) until stopped, so everything queued arrives
       (not with loop: rosbag play 1.15's keep-alive would end the loop). -->
  <node name="player" pkg="rosbag" type="play" required="$(arg required)"
        args="$(eval '--clock -d 2 --wait-for-subscribers --queue 10000 -r %s %s %s %s --topics %s %s' % (rate, '--loop' if loop else '', '' if required or loop else '--keep-alive', bag, topics, '/true_efforts' if truth else ''))"/>
  <node if="$(eval record != '')" name="recorder" pkg="rosbag" type="record"
        args="-O $(arg record) /joint_efforts /joint_powers /true_efforts /diagnostics"/>
  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(find joint_kinetics)/config/demo.rviz"/>
</launch>
