<?xml version="1.0"?>
<!--
  arm7.urdf: a 7-DOF right arm / upper-limb exoskeleton, fixed base.

  Frames: x forward, y left, z up (REP-103) in the root link `base` (the
  exoskeleton's back mount at shoulder height). At q = 0 the upper arm
  hangs straight down (-z), the forearm 0.2 rad lateral of it (the carrying
  angle), thumb forward, palm facing the body (+y).
  Use with gravity (0, 0, -9.81) m/s^2.

  Joints (right arm):
    1 shoulder_abduction  axis -x; mount pitched 0.35 rad (inclined first
                          axis, as exoskeletons use to move the singularity)
    2 shoulder_flexion    axis -y; origin rpy undoes the mount pitch
    3 shoulder_rotation   axis +z (humeral long axis), + = internal rotation
    4 elbow_flexion       axis -y; origin rpy -0.2 rad about x = carrying angle
    5 forearm_pronation   oblique axis (0.03, -0.08, 1) normalised, roughly
                          the radius' pronation axis, + = pronation
    6 wrist_flexion       axis +x, + = palm-ward flexion
    7 wrist_deviation     axis -y, + = radial deviation
  plus the fixed `cuff_joint` to the `tool` link (a hand cuff/tool frame whose
  z points distally out of the hand: origin rpy pi about x).

  Inertial values are illustrative, not measured: each link is a solid
  primitive of the stated size and mass (box a x b x c: Ixx = m(b^2+c^2)/12,
  Iyy = m(a^2+c^2)/12, Izz = m(a^2+b^2)/12; cylinder along z, radius r, length
  L: Ixx = Iyy = m(3r^2+L^2)/12, Izz = m r^2/2), sized like a wearable
  exoskeleton with the wearer's arm (7.5 kg in all). To exercise the
  adapter's rotation of inertias some links give the tensor in a rotated
  inertial frame (<origin rpy>), some give a full tensor with products of
  inertia (the primitive's principal tensor rotated, T = R diag R^T), one both.
  rpy is URDF's: R = Rz(yaw) Ry(pitch) Rx(roll).
-->
<robot name="arm7">
  <material name="exo"><color rgba="0.3 0.3 0.35 1"/></material>
  <material name="arm"><color rgba="0.8 0.6 0.4 1"/></material>

  <!-- fixed mount (world); no inertial: a fixed root carries no dynamics -->
  <link name="base"/>

  <joint name="shoulder_abduction" type="revolute">
    <parent link="base"/>
    <child link="shoulder_link1"/>
    <origin xyz="0 -0.2 0" rpy="0 0.35 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.5" upper="2.6" effort="80" velocity="4"/>
  </joint>

  <!-- box 0.10 x 0.06 x 0.16, m 1.2: principal (0.00292, 0.00356, 0.00136),
       principal axes at rpy (0.2, 0.35, 0.1) in the link frame; tensor below
       is R diag R^T, in link axes (inertial rpy 0) -->
  <link name="shoulder_link1">
    <inertial>
      <origin xyz="-0.06 0 0.05" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.002724844949" ixy="0.000071801108" ixz="-0.000512321479"
               iyy="0.003495108768" iyz="0.00035300662" izz="0.001620046282"/>
    </inertial>
    <visual>
      <origin xyz="-0.06 0 0.05" rpy="0.2 0.35 0.1"/>
      <geometry><box size="0.10 0.06 0.16"/></geometry>
      <material name="exo"/>
    </visual>
  </link>

  <joint name="shoulder_flexion" type="revolute">
    <parent link="shoulder_link1"/>
    <child link="shoulder_link2"/>
    <origin xyz="0 0 0" rpy="0 -0.35 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.8" upper="3.0" effort="80" velocity="4"/>
  </joint>

  <!-- box 0.06 x 0.14 x 0.08, m 1.0: principal (0.002166666667,
       0.000833333333, 0.001933333333), diagonal in an inertial frame at
       rpy (0.3, 0, 0.2) -->
  <link name="shoulder_link2">
    <inertial>
      <origin xyz="0 -0.07 0.02" rpy="0.3 0 0.2"/>
      <mass value="1.0"/>
      <inertia ixx="0.002166666667" ixy="0" ixz="0" iyy="0.000833333333" iyz="0" izz="0.001933333333"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.07 0.02" rpy="0.3 0 0.2"/>
      <geometry><box size="0.06 0.14 0.08"/></geometry>
      <material name="exo"/>
    </visual>
  </link>

  <joint name="shoulder_rotation" type="revolute">
    <parent link="shoulder_link2"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.2" upper="1.2" effort="40" velocity="4"/>
  </joint>

  <!-- cylinder r 0.045, L 0.28, m 2.6 (arm and cuff): Ixx = Iyy =
       2.6 (3 0.045^2 + 0.28^2)/12 = 0.018302916667, Izz = 2.6 0.045^2/2 =
       0.0026325; com slightly off the long axis -->
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.005 -0.01 -0.16" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.018302916667" ixy="0" ixz="0" iyy="0.018302916667" iyz="0" izz="0.0026325"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.14085" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.2817"/></geometry>
      <material name="arm"/>
    </visual>
  </link>

  <!-- elbow: upper-arm length 0.2817 m (de Leva 1996 mean male, SJC-EJC);
       the forearm frame is rolled -0.2 rad about x: the carrying angle -->
  <joint name="elbow_flexion" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 -0.2817" rpy="-0.2 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.05" upper="2.5" effort="40" velocity="4"/>
  </joint>

  <!-- cylinder r 0.04, L 0.12, m 1.1: principal (0.00176, 0.00176, 0.00088);
       inertial frame at rpy (0.1, 0, 0), and in it the principal axes at
       rpy (0, 0.2, 0.3), so the tensor below (R diag R^T) has products -->
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 -0.06" rpy="0.1 0 0"/>
      <mass value="1.1"/>
      <inertia ixx="0.001728300161" ixy="-0.000009805909" ixz="-0.000163691243"
               iyy="0.001756966677" iyz="-0.000050635635" izz="0.000914733163"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.12"/></geometry>
      <material name="arm"/>
    </visual>
  </link>

  <!-- pronation stage mid-forearm; axis (0.03, -0.08, 1) / 1.003643 -->
  <joint name="forearm_pronation" type="revolute">
    <parent link="forearm"/>
    <child link="forearm_distal"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
    <axis xyz="0.029891096 -0.079709589 0.996369863"/>
    <limit lower="-1.4" upper="1.4" effort="10" velocity="6"/>
  </joint>

  <!-- cylinder r 0.035, L 0.149, m 0.6: Ixx = Iyy = 0.0012938, Izz = 0.0003675 -->
  <link name="forearm_distal">
    <inertial>
      <origin xyz="0 0 -0.075" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0012938" ixy="0" ixz="0" iyy="0.0012938" iyz="0" izz="0.0003675"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.0745" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.149"/></geometry>
      <material name="arm"/>
    </visual>
  </link>

  <!-- wrist: elbow to wrist 0.12 + 0.149 = 0.269 m (de Leva forearm 0.2689) -->
  <joint name="wrist_flexion" type="revolute">
    <parent link="forearm_distal"/>
    <child link="wrist_link"/>
    <origin xyz="0 0 -0.149" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.2" upper="1.2" effort="10" velocity="6"/>
  </joint>

  <!-- box 0.05 x 0.05 x 0.03, m 0.25: principal (0.000070833333,
       0.000070833333, 0.000104166667), principal axes at rpy (0.4, 0, 0.6)
       in the link frame; tensor below in link axes -->
  <link name="wrist_link">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.000072444938" ixy="-0.000002355677" ixz="0.000006750829"
               iyy="0.000074276616" iyz="-0.000009867659" izz="0.000099111778"/>
    </inertial>
  </link>

  <joint name="wrist_deviation" type="revolute">
    <parent link="wrist_link"/>
    <child link="hand"/>
    <origin xyz="0 0 -0.01" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.4" upper="0.6" effort="10" velocity="6"/>
  </joint>

  <!-- box 0.085 x 0.03 x 0.10, m 0.55: principal (0.000499583333,
       0.000789479167, 0.000372395833), diagonal in an inertial frame at
       rpy (0.15, -0.1, 0.4) -->
  <link name="hand">
    <inertial>
      <origin xyz="0 0 -0.068" rpy="0.15 -0.1 0.4"/>
      <mass value="0.55"/>
      <inertia ixx="0.000499583333" ixy="0" ixz="0" iyy="0.000789479167" iyz="0" izz="0.000372395833"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.085 0.03 0.10"/></geometry>
      <material name="arm"/>
    </visual>
  </link>

  <!-- cuff/tool frame 0.10 m distal of the wrist_deviation axis, z pointing
       distally (rpy pi about x); carries the cuff's mass -->
  <joint name="cuff_joint" type="fixed">
    <parent link="hand"/>
    <child link="tool"/>
    <origin xyz="0 0 -0.10" rpy="3.141592653589793 0 0"/>
  </joint>

  <!-- box 0.06 x 0.06 x 0.04, m 0.2: Ixx = Iyy = 0.000086666667, Izz = 0.00012 -->
  <link name="tool">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.000086666667" ixy="0" ixz="0" iyy="0.000086666667" iyz="0" izz="0.00012"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.06 0.06 0.04"/></geometry>
      <material name="exo"/>
    </visual>
  </link>
</robot>
