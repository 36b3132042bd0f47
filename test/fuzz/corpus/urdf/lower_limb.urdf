<?xml version="1.0"?>
<!--
  lower_limb.urdf: human lower limbs in 3-D, pelvis and both legs, 12 DOF.

  Frames (ROS REP-103): x forward, y left, z up, in every link at q = 0 (the
  anatomical standing posture: legs straight down, feet pointing forward).
  Use with gravity (0, 0, -9.81) m/s^2.

  The root link `pelvis` is fixed by default (the world); the URDF adapter can
  make it a floating base. Its origin is the midpoint of the two hip joint
  centres. Unlike the planar models it carries an inertial: with a floating
  base the pelvis mass matters. Orocos kdl_parser ignores it and warns ("root
  link has an inertia"); for a fixed base the root inertia enters no joint
  effort, so fixed-base comparisons with KDL are unaffected.

  Joints per leg (names as in OpenSim's gait models, _r / _l):
      hip_flexion     + = flexion       (axis -y, both sides)
      hip_adduction   + = adduction     (axis +x right, -x left)
      hip_rotation    + = internal rot. (axis +z right, -z left)
      knee_angle      + = flexion       (axis +y)
      ankle_angle     + = dorsiflexion  (axis -y)
      subtalar_angle  + = inversion     (oblique axis, below)
  The hip is three revolute joints in series through two massless
  intermediate links (no <inertial>), the way OpenSim's gait2392 describes it
  with one CustomJoint: flexion, then adduction about the flexed x axis, then
  rotation about the thigh's long axis. The talus is massless too.

  Geometry
  - hip joint centres at y = +/-0.0835 m from the pelvis origin: the lateral
    offset of hip_r/hip_l in OpenSim gait2392 (Delp et al., IEEE Trans Biomed
    Eng 37:757-767, 1990; OpenSim model gait2392_simbody.osim, whose generic
    subject is 1.8 m / 75 kg), used unscaled.
  - knee and ankle at the de Leva segment lengths below (ankle joint centre
    taken at the lateral malleolus, de Leva's distal shank landmark).
  - subtalar joint: gait2392 subtalar_r location in the talus,
    (-0.04877, -0.04195, 0.00792) in OpenSim axes (x forward, y up, z right),
    and axis (0.78717961, 0.60474746, -0.12094949) (Inman's axis). In our axes
    v = (v_x, -v_z, v_y):  location (-0.04877, -0.00792, -0.04195),
    axis (0.78717961, 0.12094949, 0.60474746); the left side is the mirror
    image (location y and axis x, z negated). The foot frame origin sits at
    the subtalar joint, the calcaneus origin of gait2392, near the heel.
  - ankle height 0.039 H (Winter, Biomechanics and Motor Control of Human
    Movement, 4th ed. 2009, Fig. 4.1) = 0.039 * 1.741 = 0.067899 m.

  Segment inertial parameters: P. de Leva, "Adjustments to Zatsiorsky-
  Seluyanov's segment inertia parameters", J Biomech 29(9):1223-1230, 1996,
  Table 4, males; the table's mean subject M = 73.0 kg, H = 1.741 m and its
  mean segment lengths are used as they are (no scaling).
                              length   mass/M  com/l    radii of gyration / l
                              (mm)     (%)     (%)      sagittal transv. long.
      pelvis (LPT, OMPH-MIDH) 145.7    11.17   61.15    61.5     55.1    58.7
      thigh  (HJC-KJC)        422.2    14.16   40.95    32.9     32.9    14.9
      shank  (KJC-LMAL)       434.0     4.33   44.59    25.5     24.9    10.3
      foot   (HEEL-TTIP)      258.1     1.37   44.15    25.7     24.5    12.4
  com/l from the proximal landmark (OMPH, HJC, KJC, HEEL). Principal moments
  I = m (r/100 * l)^2. Axes: "sagittal" = about the antero-posterior axis (x),
  "transverse" = about the medio-lateral axis (y), "longitudinal" = about the
  segment's long axis (z for pelvis, thigh and shank). For the foot the long
  axis is x (heel to toe), transverse is about y and sagittal is about z.
  The centre of mass lies on the segment's long axis, as de Leva reports it.
-->
<robot name="lower_limb">
  <material name="segment"><color rgba="0.8 0.6 0.4 1"/></material>

  <!-- pelvis: m = 0.1117 * 73.0 = 8.1541 kg; l = 0.1457 m
       com = 0.6115 * 0.1457 = 0.0890955 m below OMPH
           = 0.1457 - 0.0890955 = 0.0566045 m above the hip-centre midpoint
       Ixx = 8.1541 * (0.615 * 0.1457)^2 = 0.065470456
       Iyy = 8.1541 * (0.551 * 0.1457)^2 = 0.052553099
       Izz = 8.1541 * (0.587 * 0.1457)^2 = 0.059644629 -->
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 0.0566045" rpy="0 0 0"/>
      <mass value="8.1541"/>
      <inertia ixx="0.065470456" ixy="0" ixz="0" iyy="0.052553099" iyz="0" izz="0.059644629"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0566045" rpy="0 0 0"/>
      <geometry><box size="0.16 0.25 0.1457"/></geometry>
      <material name="segment"/>
    </visual>
  </link>

  <!-- ============================ right leg ============================ -->

  <joint name="hip_flexion_r" type="revolute">
    <parent link="pelvis"/>
    <child link="hip_flexion_r_link"/>
    <origin xyz="0 -0.0835 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.5236" upper="2.0944" effort="300" velocity="20"/>
  </joint>
  <link name="hip_flexion_r_link"/>

  <joint name="hip_adduction_r" type="revolute">
    <parent link="hip_flexion_r_link"/>
    <child link="hip_adduction_r_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5236" upper="0.5236" effort="300" velocity="20"/>
  </joint>
  <link name="hip_adduction_r_link"/>

  <joint name="hip_rotation_r" type="revolute">
    <parent link="hip_adduction_r_link"/>
    <child link="thigh_r"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.6981" upper="0.6981" effort="300" velocity="20"/>
  </joint>

  <!-- thigh: m = 0.1416 * 73.0 = 10.3368 kg; l = 0.4222 m
       com = 0.4095 * 0.4222 = 0.1728909 m below the hip joint centre
       Ixx = Iyy = 10.3368 * (0.329 * 0.4222)^2 = 0.19944097
       Izz = 10.3368 * (0.149 * 0.4222)^2 = 0.040906762 -->
  <link name="thigh_r">
    <inertial>
      <origin xyz="0 0 -0.1728909" rpy="0 0 0"/>
      <mass value="10.3368"/>
      <inertia ixx="0.19944097" ixy="0" ixz="0" iyy="0.19944097" iyz="0" izz="0.040906762"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2111" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.4222"/></geometry>
      <material name="segment"/>
    </visual>
  </link>

  <joint name="knee_angle_r" type="revolute">
    <parent link="thigh_r"/>
    <child link="shank_r"/>
    <origin xyz="0 0 -0.4222" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1745" upper="2.0944" effort="300" velocity="20"/>
  </joint>

  <!-- shank: m = 0.0433 * 73.0 = 3.1609 kg; l = 0.4340 m
       com = 0.4459 * 0.434 = 0.1935206 m below the knee joint centre
       Ixx = 3.1609 * (0.255 * 0.434)^2 = 0.038714226
       Iyy = 3.1609 * (0.249 * 0.434)^2 = 0.036913813
       Izz = 3.1609 * (0.103 * 0.434)^2 = 0.0063163279 -->
  <link name="shank_r">
    <inertial>
      <origin xyz="0 0 -0.1935206" rpy="0 0 0"/>
      <mass value="3.1609"/>
      <inertia ixx="0.038714226" ixy="0" ixz="0" iyy="0.036913813" iyz="0" izz="0.0063163279"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.217" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.434"/></geometry>
      <material name="segment"/>
    </visual>
  </link>

  <joint name="ankle_angle_r" type="revolute">
    <parent link="shank_r"/>
    <child link="talus_r"/>
    <origin xyz="0 0 -0.434" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6981" upper="0.5236" effort="300" velocity="20"/>
  </joint>
  <link name="talus_r"/>

  <joint name="subtalar_angle_r" type="revolute">
    <parent link="talus_r"/>
    <child link="foot_r"/>
    <origin xyz="-0.04877 -0.00792 -0.04195" rpy="0 0 0"/>
    <axis xyz="0.78717961 0.12094949 0.60474746"/>
    <limit lower="-0.3491" upper="0.3491" effort="300" velocity="20"/>
  </joint>

  <!-- foot: frame at the subtalar joint (heel); m = 0.0137 * 73.0 = 1.0001 kg
       l = 0.2581 m; com = 0.4415 * 0.2581 = 0.11395115 m ahead of the heel
       Ixx = 1.0001 * (0.124 * 0.2581)^2 = 0.0010243840  (long axis)
       Iyy = 1.0001 * (0.245 * 0.2581)^2 = 0.0039990019  (transverse)
       Izz = 1.0001 * (0.257 * 0.2581)^2 = 0.0044003344  (sagittal) -->
  <link name="foot_r">
    <inertial>
      <origin xyz="0.11395115 0 0" rpy="0 0 0"/>
      <mass value="1.0001"/>
      <inertia ixx="0.0010243840" ixy="0" ixz="0" iyy="0.0039990019" iyz="0" izz="0.0044003344"/>
    </inertial>
    <visual>
      <origin xyz="0.12905 0.00792 -0.012975" rpy="0 0 0"/>
      <geometry><box size="0.2581 0.09 0.025949"/></geometry>
      <material name="segment"/>
    </visual>
  </link>

  <!-- sole point below the ankle joint centre: the ankle is at
       (0.04877, 0.00792, 0.04195) in the foot frame and 0.067899 m above the
       sole, so z = 0.04195 - 0.067899 = -0.025949. Massless frame for the
       ground reaction wrench. -->
  <joint name="foot_sole_r_joint" type="fixed">
    <parent link="foot_r"/>
    <child link="foot_sole_r"/>
    <origin xyz="0.04877 0.00792 -0.025949" rpy="0 0 0"/>
  </joint>
  <link name="foot_sole_r"/>

  <!-- ============= left leg: mirror image of the right (y -> -y) ============= -->

  <joint name="hip_flexion_l" type="revolute">
    <parent link="pelvis"/>
    <child link="hip_flexion_l_link"/>
    <origin xyz="0 0.0835 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.5236" upper="2.0944" effort="300" velocity="20"/>
  </joint>
  <link name="hip_flexion_l_link"/>

  <joint name="hip_adduction_l" type="revolute">
    <parent link="hip_flexion_l_link"/>
    <child link="hip_adduction_l_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.5236" upper="0.5236" effort="300" velocity="20"/>
  </joint>
  <link name="hip_adduction_l_link"/>

  <joint name="hip_rotation_l" type="revolute">
    <parent link="hip_adduction_l_link"/>
    <child link="thigh_l"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-0.6981" upper="0.6981" effort="300" velocity="20"/>
  </joint>

  <!-- thigh: as the right one -->
  <link name="thigh_l">
    <inertial>
      <origin xyz="0 0 -0.1728909" rpy="0 0 0"/>
      <mass value="10.3368"/>
      <inertia ixx="0.19944097" ixy="0" ixz="0" iyy="0.19944097" iyz="0" izz="0.040906762"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.2111" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.4222"/></geometry>
      <material name="segment"/>
    </visual>
  </link>

  <joint name="knee_angle_l" type="revolute">
    <parent link="thigh_l"/>
    <child link="shank_l"/>
    <origin xyz="0 0 -0.4222" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1745" upper="2.0944" effort="300" velocity="20"/>
  </joint>

  <!-- shank: as the right one -->
  <link name="shank_l">
    <inertial>
      <origin xyz="0 0 -0.1935206" rpy="0 0 0"/>
      <mass value="3.1609"/>
      <inertia ixx="0.038714226" ixy="0" ixz="0" iyy="0.036913813" iyz="0" izz="0.0063163279"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.217" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.434"/></geometry>
      <material name="segment"/>
    </visual>
  </link>

  <joint name="ankle_angle_l" type="revolute">
    <parent link="shank_l"/>
    <child link="talus_l"/>
    <origin xyz="0 0 -0.434" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.6981" upper="0.5236" effort="300" velocity="20"/>
  </joint>
  <link name="talus_l"/>

  <joint name="subtalar_angle_l" type="revolute">
    <parent link="talus_l"/>
    <child link="foot_l"/>
    <origin xyz="-0.04877 0.00792 -0.04195" rpy="0 0 0"/>
    <axis xyz="-0.78717961 0.12094949 -0.60474746"/>
    <limit lower="-0.3491" upper="0.3491" effort="300" velocity="20"/>
  </joint>

  <!-- foot: as the right one -->
  <link name="foot_l">
    <inertial>
      <origin xyz="0.11395115 0 0" rpy="0 0 0"/>
      <mass value="1.0001"/>
      <inertia ixx="0.0010243840" ixy="0" ixz="0" iyy="0.0039990019" iyz="0" izz="0.0044003344"/>
    </inertial>
    <visual>
      <origin xyz="0.12905 -0.00792 -0.012975" rpy="0 0 0"/>
      <geometry><box size="0.2581 0.09 0.025949"/></geometry>
      <material name="segment"/>
    </visual>
  </link>

  <joint name="foot_sole_l_joint" type="fixed">
    <parent link="foot_l"/>
    <child link="foot_sole_l"/>
    <origin xyz="0.04877 -0.00792 -0.025949" rpy="0 0 0"/>
  </joint>
  <link name="foot_sole_l"/>
</robot>
