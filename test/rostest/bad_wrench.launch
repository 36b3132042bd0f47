<!-- rostest case c, wrenches, included by rostest_bad_wrench_zero.test and
     rostest_bad_wrench_skip.test (test_bad_wrench.cpp): one wrench input on
     the hand; the node and the test take stale_wrench from one argument.
     wrench_wait 0.1 s: a joint state waits for the wrench sample published
     just before it on the other topic. The watchdog is not under test here
     (long timeout: the cases leave 1 s gaps between stamps, not between
     messages, but a loaded machine may pause). -->
<launch>
  <arg name="stale_wrench"/>
  <param name="robot_description" textfile="$(find joint_kinetics)/urdf/arm7.urdf"/>
  <node pkg="joint_kinetics" type="joint_kinetics_node" name="joint_kinetics" output="screen">
    <rosparam param="external_wrenches">[{topic: hand_wrench, link: hand}]</rosparam>
    <param name="stale_wrench" value="$(arg stale_wrench)"/>
    <param name="wrench_max_age" value="0.05"/>
    <param name="wrench_wait" value="0.1"/>
    <param name="watchdog_timeout" value="30.0"/>
  </node>
  <test test-name="bad_wrench_$(arg stale_wrench)" pkg="joint_kinetics" type="test_bad_wrench" time-limit="45">
    <param name="stale_wrench" value="$(arg stale_wrench)"/>
  </test>
</launch>
