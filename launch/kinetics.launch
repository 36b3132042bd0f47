<!-- Joint kinetics of a URDF model: robot_state_publisher for tf and
     joint_kinetics_node with the parameters of config/kinetics.yaml.
     Feed it joint_states (and the wrench topics listed in the yaml). -->
<launch>
  <arg name="model" default="$(find joint_kinetics)/urdf/arm7.urdf" doc="URDF file"/>
  <arg name="config" default="$(find joint_kinetics)/config/kinetics.yaml" doc="node parameters"/>
  <arg name="rviz" default="false" doc="start rviz with config/kinetics.rviz"/>

  <param name="robot_description" textfile="$(arg model)"/>
  <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher"/>
  <node name="joint_kinetics" pkg="joint_kinetics" type="joint_kinetics_node" output="screen" required="true">
    <rosparam command="load" file="$(arg config)"/>
  </node>
  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(find joint_kinetics)/config/kinetics.rviz"/>
</launch>
