<!-- The assist loop closed through ROS: jk_simulator walks urdf/leg3.urdf on
     its treadmill force plate wearing an exoskeleton at the ankle
     (config/sim_leg3.yaml); jk_assist estimates the biological ankle moment
     from joint_states, force_plate/wrench and the device's applied torque
     (true_device_efforts) and commands the device with gain x that moment
     on device_command (config/demo_leg3.yaml, config/assist_leg3.yaml);
     the simulator adds it to the human's efforts from its next step on.
       roslaunch joint_kinetics assist_demo.launch gain:=0.3 duration:=10
     true_human_efforts and true_device_efforts say which part is whose;
     scripts/assist_figures.py compares two recordings (docs/assist.md). -->
<launch>
  <arg name="gain" default="0.3" doc="device command = gain x biological ankle moment"/>
  <arg name="human_adapts" default="true" doc="the simulated human lowers its efforts by the device's torque (false: it meets it as a disturbance)"/>
  <arg name="duration" default="0" doc="simulated seconds, then everything exits; 0 = forever"/>
  <arg name="record" default="" doc="if set: a bag file recording record_topics"/>
  <arg name="record_topics" default="joint_states true_efforts true_human_efforts true_device_efforts device_command biological_efforts" doc="topics to record"/>

  <param name="robot_description" textfile="$(find joint_kinetics)/urdf/leg3.urdf"/>
  <node name="jk_simulator" pkg="joint_kinetics" type="jk_simulator" output="screen" required="true">
    <rosparam command="load" file="$(find joint_kinetics)/config/sim_leg3.yaml" subst_value="true"/>
    <param name="duration" value="$(arg duration)"/>
    <!-- let jk_assist and its tf listener connect before t = 0 -->
    <param name="start_delay" value="1.0"/>
    <rosparam param="device_joints">[ankle_joint]</rosparam>
    <param name="human_adapts" value="$(arg human_adapts)"/>
  </node>
  <node name="jk_assist" pkg="joint_kinetics" type="jk_assist" output="screen" required="true">
    <rosparam command="load" file="$(find joint_kinetics)/config/demo_leg3.yaml"/>
    <rosparam command="load" file="$(find joint_kinetics)/config/assist_leg3.yaml"/>
    <param name="gain" value="$(arg gain)"/>
    <remap from="device_efforts" to="true_device_efforts"/>
  </node>
  <node if="$(eval record != '')" name="recorder" pkg="rosbag" type="record"
        args="-O $(arg record) $(arg record_topics)"/>
</launch>
