<?xml version="1.0"?>
<!-- Test model (written for joint_kinetics, not a real robot): the cases real
     robot descriptions bring that a strict loader refused.
     - base: the root of a fixed base, with the dummy inertia some quadruped
       and humanoid descriptions give it (principal moments 0, 3e-6, 0: breaks
       the triangle inequality); it is welded to the world and never matters.
     - camera: a sensor link welded into the forearm, whose own rounded-off
       inertia breaks the triangle inequality; only the composite counts.
     - fingers: a parallel gripper whose right finger follows the left one
       (<mimic>), a knuckle following the left finger with multiplier and
       offset, and a tip that follows the knuckle (a chain of mimics).
     - a <mimic> on a fixed joint (ignored with a warning) and a visual whose
       material has no name (urdfdom drops the visual: a warning). -->
<robot name="gripper_mimic">
  <link name="base">
    <inertial>
      <mass value="1e-6"/>
      <inertia ixx="0" iyy="3e-6" izz="1e-12" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 0.15"/>
      <mass value="2.0"/>
      <inertia ixx="0.02" iyy="0.02" izz="0.004" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <geometry><box size="0.05 0.05 0.3"/></geometry>
      <material><color rgba="1 0 0 1"/></material>
    </visual>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0 0 0.12"/>
      <mass value="1.2"/>
      <inertia ixx="0.008" iyy="0.008" izz="0.002" ixy="0.0001" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="camera">
    <inertial>
      <origin xyz="0.03 0 0.05"/>
      <mass value="0.05"/>
      <inertia ixx="1e-5" iyy="1e-9" izz="1e-9" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="0.5"/>
      <inertia ixx="0.0005" iyy="0.0004" izz="0.0003" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="left_finger">
    <inertial>
      <origin xyz="0 0.01 0.03"/>
      <mass value="0.05"/>
      <inertia ixx="2e-5" iyy="2e-5" izz="5e-6" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="right_finger">
    <inertial>
      <origin xyz="0 -0.01 0.03"/>
      <mass value="0.05"/>
      <inertia ixx="2e-5" iyy="2e-5" izz="5e-6" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="knuckle">
    <inertial>
      <origin xyz="0.01 0 0.01"/>
      <mass value="0.02"/>
      <inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="tip">
    <inertial>
      <origin xyz="0.01 0 0.0"/>
      <mass value="0.01"/>
      <inertia ixx="5e-7" iyy="5e-7" izz="5e-7" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
  <link name="tool_frame"/>

  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper_arm"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="3"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0 0 0.3" rpy="0.1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="3"/>
  </joint>
  <joint name="camera_mount" type="fixed">
    <parent link="forearm"/><child link="camera"/>
    <origin xyz="0 0.04 0.1" rpy="0 0.3 0"/>
  </joint>
  <joint name="wrist" type="continuous">
    <parent link="forearm"/><child link="palm"/>
    <origin xyz="0 0 0.25"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="left_finger_joint" type="prismatic">
    <parent link="palm"/><child link="left_finger"/>
    <origin xyz="0 0.02 0.06"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <joint name="right_finger_joint" type="prismatic">
    <parent link="palm"/><child link="right_finger"/>
    <origin xyz="0 -0.02 0.06"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
    <mimic joint="left_finger_joint"/>
  </joint>
  <joint name="knuckle_joint" type="revolute">
    <parent link="left_finger"/><child link="knuckle"/>
    <origin xyz="0 0 0.06"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="5" velocity="2"/>
    <mimic joint="left_finger_joint" multiplier="12.5" offset="0.1"/>
  </joint>
  <joint name="tip_joint" type="revolute">
    <parent link="knuckle"/><child link="tip"/>
    <origin xyz="0 0 0.02"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="5" velocity="2"/>
    <mimic joint="knuckle_joint" multiplier="0.8" offset="-0.05"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="palm"/><child link="tool_frame"/>
    <origin xyz="0 0 0.1"/>
    <mimic joint="wrist"/>
  </joint>
</robot>
