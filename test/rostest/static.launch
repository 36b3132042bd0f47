<!-- rostest cases a (rostest_static.test) and its late-transform variant
     (rostest_late_plate_tf.test): static arm7 pose, one wrench in a URDF link
     frame and one in a static tf2 frame (published by the test itself, so the
     test knows the transform exactly); efforts vs the C core and KDL
     (test_static.cpp; `cases` is its gtest filter). The watchdog (2 s) is not
     under test here: a long timeout keeps a loaded machine's scheduling
     pauses from restarting the node's filters; it also paces /diagnostics.
     wrench_wait: how long joint states may wait for their wrenches. -->
<launch>
  <arg name="cases"/>
  <arg name="wrench_wait" default="0.0"/>
  <arg name="watchdog_timeout" default="2.0"/>
  <param name="robot_description" textfile="$(find joint_kinetics)/urdf/arm7.urdf"/>
  <node pkg="joint_kinetics" type="joint_kinetics_node" name="joint_kinetics" output="screen">
    <rosparam param="external_wrenches">
      [{topic: tool_wrench, link: tool}, {topic: plate_wrench, link: upper_arm}]
    </rosparam>
    <param name="stale_wrench" value="skip"/>
    <param name="wrench_max_age" value="1000.0"/>
    <param name="wrench_wait" value="$(arg wrench_wait)"/>
    <param name="watchdog_timeout" value="$(arg watchdog_timeout)"/>
  </node>
  <test test-name="static_two_wrenches" pkg="joint_kinetics" type="test_static" time-limit="45"
        args="--gtest_filter=$(arg cases)"/>
</launch>
