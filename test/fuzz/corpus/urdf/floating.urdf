<?xml version="1.0"?>
<robot name="floating">
  <link name="world"/>
  <joint name="free" type="floating"><parent link="world"/><child link="torso"/></joint>
  <link name="torso"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="neck" type="continuous"><parent link="torso"/><child link="head"/><origin xyz="0 0 0.5"/><axis xyz="0 0 1"/></joint>
  <link name="head"><inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
</robot>
