<?xml version="1.0"?>
<robot name="bad_numbers">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="1e308 -0 +0.5" rpy="nan 0 inf"/><axis xyz="0 0 1e-320"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="a"><inertial><origin xyz="0 0 0"/><mass value="1e308"/><inertia ixx="1e308" ixy="0" ixz="0" iyy="-1" iyz="0" izz="0x10"/></inertial></link>
</robot>
