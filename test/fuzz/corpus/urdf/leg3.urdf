<?xml version="1.0"?>
<!--
  leg3.urdf: three-link thigh-shank-foot leg in the sagittal plane, the
  primer's link-segment model with human segment parameters.

  Frames: x forward, y up, z lateral (z = x cross y, out of the page when the
  subject faces right). Every joint rotates about +z, so a positive angle or
  effort is counter-clockwise seen from +z (Winter's sign convention):
      hip_joint    + = flexion (knee moves forward)
      knee_joint   + = extension; knee flexion is NEGATIVE
      ankle_joint  + = dorsiflexion (toes up)
  Use with gravity (0, -9.81, 0) m/s^2.

  The root link `hip` is the pelvis held fixed (the world); its origin is the
  hip joint centre. At q = 0 the leg hangs straight: thigh and shank point
  along -y, the foot points along +x (neutral ankle, standing posture).

  Segment parameters: D. A. Winter, Biomechanics and Motor Control of Human
  Movement, 4th ed., Wiley, 2009, Table 4.1 (mass fraction of body mass M,
  centre of mass from the proximal end and radius of gyration about the
  centre of mass, both as fractions of segment length) and Figure 4.1 (segment
  lengths as fractions of body height H), for a subject of
      M = 70 kg,  H = 1.75 m.
                 mass/M   com/l   rho/l   l/H
      thigh      0.100    0.433   0.323   0.245
      leg        0.0465   0.433   0.302   0.246
      foot       0.0145   0.50    0.475   0.152 (foot length)
      ankle height 0.039 H = 0.06825 m
  Moment of inertia about the com: I = m (rho/l * l)^2, about z (sagittal).

  Foot: Winter's foot segment runs from the lateral malleolus (ankle) to the
  head of the second metatarsal; Figure 4.1 gives no such length, so the foot
  length 0.152 H stands in for it and the segment is taken along +x from the
  ankle. This overstates the foot's length and so its moment of inertia; the
  foot's share of hip and knee moments is small either way.

  Other axes: each segment is a planar rod, I about both axes normal to its
  long axis, a tiny 1e-4 kg m^2 about the long axis, so each tensor is
  physically valid (principal moments >= 0, triangle inequality). With all
  joint axes along z only Izz enters the planar dynamics.
-->
<robot name="leg3">
  <material name="segment"><color rgba="0.8 0.6 0.4 1"/></material>

  <!-- the fixed pelvis (world); no inertial: a fixed root carries no dynamics -->
  <link name="hip"/>

  <joint name="hip_joint" type="revolute">
    <parent link="hip"/>
    <child link="thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="2.1" effort="300" velocity="20"/>
  </joint>

  <!-- thigh: m = 0.100 * 70 = 7.0 kg
       l = 0.245 * 1.75 = 0.42875 m
       com = 0.433 * 0.42875 = 0.18564875 m below the hip (-y)
       rho = 0.323 * 0.42875 = 0.13848625 m
       I = 7.0 * 0.13848625^2 = 0.13424909 kg m^2 -->
  <link name="thigh">
    <inertial>
      <origin xyz="0 -0.18564875 0" rpy="0 0 0"/>
      <mass value="7.0"/>
      <inertia ixx="0.13424909" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.13424909"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.214375 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.42875"/></geometry>
      <material name="segment"/>
    </visual>
  </link>

  <!-- knee at the distal end of the thigh: l = 0.42875 m along -y -->
  <joint name="knee_joint" type="revolute">
    <parent link="thigh"/>
    <child link="shank"/>
    <origin xyz="0 -0.42875 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.4" upper="0.1" effort="300" velocity="20"/>
  </joint>

  <!-- shank (Winter's "leg"): m = 0.0465 * 70 = 3.255 kg
       l = 0.246 * 1.75 = 0.4305 m
       com = 0.433 * 0.4305 = 0.1864065 m below the knee (-y)
       rho = 0.302 * 0.4305 = 0.130011 m
       I = 3.255 * 0.130011^2 = 0.055018810 kg m^2 -->
  <link name="shank">
    <inertial>
      <origin xyz="0 -0.1864065 0" rpy="0 0 0"/>
      <mass value="3.255"/>
      <inertia ixx="0.055018810" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.055018810"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.21525 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.045" length="0.4305"/></geometry>
      <material name="segment"/>
    </visual>
  </link>

  <!-- ankle at the distal end of the shank: l = 0.4305 m along -y -->
  <joint name="ankle_joint" type="revolute">
    <parent link="shank"/>
    <child link="foot"/>
    <origin xyz="0 -0.4305 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.9" upper="0.6" effort="300" velocity="20"/>
  </joint>

  <!-- foot: frame origin at the ankle joint centre
       m = 0.0145 * 70 = 1.015 kg
       l = 0.152 * 1.75 = 0.266 m (foot length, see the header)
       com = 0.50 * 0.266 = 0.133 m ahead of the ankle (+x)
       rho = 0.475 * 0.266 = 0.12635 m
       I = 1.015 * 0.12635^2 = 0.016203787 kg m^2 -->
  <link name="foot">
    <inertial>
      <origin xyz="0.133 0 0" rpy="0 0 0"/>
      <mass value="1.015"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.016203787" iyz="0" izz="0.016203787"/>
    </inertial>
    <visual>
      <origin xyz="0.133 -0.034125 0" rpy="0 0 0"/>
      <geometry><box size="0.266 0.06825 0.09"/></geometry>
      <material name="segment"/>
    </visual>
  </link>

  <!-- sole reference: the point on the sole directly below the ankle joint
       centre, ankle height 0.039 * 1.75 = 0.06825 m below it. A ground
       reaction wrench can be expressed here (force plus free moment about
       this point) instead of at the ankle. Massless frame. -->
  <joint name="foot_sole_joint" type="fixed">
    <parent link="foot"/>
    <child link="foot_sole"/>
    <origin xyz="0 -0.06825 0" rpy="0 0 0"/>
  </joint>
  <link name="foot_sole"/>
</robot>
