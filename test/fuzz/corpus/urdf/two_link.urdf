<?xml version="1.0"?>
<!--
  two_link.urdf: the planar two-link system of the joint-kinetics primer,
  section 3.1 ("Derivation of the Joint Moment Equations (Generalized Form)").

  Use with gravity (0, -9.81, 0) m/s^2: the primer's plane is x-y with y up.
  The world is the root link `base`. Both joints rotate about +z, so motion
  stays in the x-y plane and a positive effort is counter-clockwise.

  At q = 0 each link lies along its own +x axis, so the primer's absolute
  segment angles (measured from +x) are
      th1 = q1,   th2 = q1 + q2.
  Segment i: length l_i, centre of mass at r_i from its proximal joint along
  the segment, mass m_i, central moment of inertia I_i about z.

  Round illustrative values (thigh/shank-like), not measured ones:
      l1 = 0.40 m   r1 = 0.17 m   m1 = 7.0 kg   I1 = 0.12 kg m^2
      l2 = 0.40 m   r2 = 0.18 m   m2 = 3.0 kg   I2 = 0.05 kg m^2
  l2 enters only the geometry (visual, tip frame); the dynamics need l1 only.

  Inertia about the other axes: a planar rod along x, Iyy = Izz = I_i and a
  tiny Ixx = 1e-4 kg m^2 about the long axis, so the tensor is physically valid
  (principal moments >= 0, each <= the sum of the other two). With all joint
  axes along z, Ixx and Iyy never enter the planar dynamics.
-->
<robot name="two_link">
  <material name="segment"><color rgba="0.8 0.6 0.4 1"/></material>

  <!-- the world; no inertial: a fixed root carries no dynamics -->
  <link name="base"/>

  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="500" velocity="30"/>
  </joint>

  <link name="link1">
    <!-- m1 = 7.0, com at r1 = 0.17 along +x, I1 = 0.12 about z -->
    <inertial>
      <origin xyz="0.17 0 0" rpy="0 0 0"/>
      <mass value="7.0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.12" iyz="0" izz="0.12"/>
    </inertial>
    <visual>
      <!-- cylinder axis is z: turn it onto x, centred at l1/2 -->
      <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.4"/></geometry>
      <material name="segment"/>
    </visual>
  </link>

  <!-- joint 2 at the distal end of link 1: l1 = 0.40 along +x -->
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="500" velocity="30"/>
  </joint>

  <link name="link2">
    <!-- m2 = 3.0, com at r2 = 0.18 along +x, I2 = 0.05 about z -->
    <inertial>
      <origin xyz="0.18 0 0" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/>
    </inertial>
    <visual>
      <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.4"/></geometry>
      <material name="segment"/>
    </visual>
  </link>

  <!-- distal end of link 2 (l2 = 0.40): a massless frame where an end load
       can be applied and expressed -->
  <joint name="link2_tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="link2_tip"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
  </joint>
  <link name="link2_tip"/>
</robot>
