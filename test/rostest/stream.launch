<!-- rostest case b, included by rostest_stream_velocity.test and
     rostest_stream_position.test: arm7 streamed at 1 kHz (test_stream.cpp).
     Defaults throughout (no low-pass, sample rate from the stamps), except
     the watchdog, which is not under test here: a long timeout keeps a
     loaded machine's scheduling pauses from restarting the differentiators
     mid-stream. -->
<launch>
  <arg name="with_velocity"/>
  <param name="robot_description" textfile="$(find joint_kinetics)/urdf/arm7.urdf"/>
  <node pkg="joint_kinetics" type="joint_kinetics_node" name="joint_kinetics" output="screen">
    <param name="watchdog_timeout" value="30.0"/>
  </node>
  <test test-name="stream_1khz" pkg="joint_kinetics" type="test_stream" time-limit="45">
    <param name="with_velocity" value="$(arg with_velocity)"/>
  </test>
</launch>
