<?xml version="1.0"?>
<robot name="planar">
  <link name="ground"/>
  <joint name="slide" type="planar"><parent link="ground"/><child link="puck"/><axis xyz="0 0 1"/></joint>
  <link name="puck"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="weld" type="fixed"><parent link="puck"/><child link="lid"/><origin xyz="0 0 0.05"/></joint>
  <link name="lid"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="spin" type="revolute"><parent link="lid"/><child link="arm"/><axis xyz="0.3 0.4 0.5"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="arm"><inertial><origin xyz="0.1 0 0" rpy="0.5 0.5 0.5"/><mass value="2"/><inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0.002" izz="0.04"/></inertial></link>
</robot>
