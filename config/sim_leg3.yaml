# jk_simulator parameters (private, ~name) for urdf/leg3.urdf: a hip-fixed
# leg walking on a treadmill force plate (config/sim_leg3_moving_hip.yaml,
# loaded on top, moves the hip). launch/demo.launch loads this file.
# The model is robot_description (fixed base; 1-dof joints only).

# Steps per second of wall-clock time; stamps are exactly t0 + k / rate_hz
# (t0 = ROS time at the first step).
rate_hz: 1000.0

# RK4 sub-steps per step; the contact force is re-evaluated at each (see
# src/sim/simulation.h: 10 keeps the stiff contact and friction stable and
# accurate at 1 kHz for leg3's foot).
substeps: 10

# Gravity in the world (= root link `hip`) frame, m/s^2, as the kinetics
# node's ~gravity. leg3 has y up.
gravity: [0.0, -9.81, 0.0]

# Where the efforts come from: "trajectory" (built-in PD + inverse-dynamics
# tracking of the file below) or "topic" (sensor_msgs/JointState efforts on
# effort_command, by joint name, every joint once, held until replaced; a
# command older than command_timeout s of wall clock, or none, or a rejected
# one -- unknown/missing joint, NaN/Inf -- means ZERO effort, warned at most
# once a second).
controller: trajectory
command_timeout: 0.05
# topic mode only: starting joint positions {joint: rad} (default 0, at rest)
# initial_positions: {hip_joint: 0.0, knee_joint: 0.0, ankle_joint: 0.0}

# Exoskeleton: device torques at these joints (URDF names; [] = none),
# commanded on device_command (sensor_msgs/JointState, effort by name, any of
# these joints, the others 0) and ADDED to the controller's (the human's)
# efforts. Published then: true_efforts = the total applied, plus
# true_device_efforts and true_human_efforts (the two parts). A command is
# clamped to +-device_max_effort (N*m or N); a rejected one keeps the
# previous; none within device_command_timeout s of wall clock = zero device
# effort.
device_joints: []
device_max_effort: 50.0
device_command_timeout: 0.05
# With an exoskeleton: false, the human (the controller above) meets the
# device's torque as a disturbance; true, the human adapts: it lowers its own
# efforts by the device's torque of the last step, keeping the total its
# controller asks for (docs/assist.md says what each means for an assist).
human_adapts: false

# The walking-like stride (data/leg3_walk_fourier.csv, written by
# scripts/make_sim_trajectory.py; 1.1 s, t = 0 at heel strike). The
# simulation starts on it at t = 0 (its position and velocity).
trajectory: $(find joint_kinetics)/data/leg3_walk_fourier.csv

# Tracking gains per joint: tau = RNEA(desired) + kp e + kd e_dot (the
# feed-forward has no ground force, so in stance the PD terms press the foot
# into the ground). N*m/rad and N*m*s/rad.
kp: {hip_joint: 300.0, knee_joint: 300.0, ankle_joint: 100.0}
kd: {hip_joint: 30.0, knee_joint: 15.0, ankle_joint: 5.0}

# Contact: points fixed in contact_link ("" = no contact) against a ground
# plane. Heel and ball of the foot on leg3's sole (foot frame: the sole is
# 0.06825 m below the ankle; x = -0.04 and 0.17 m as the centre-of-pressure
# range of scripts/make_example_trial.py).
contact_link: foot
contact_points: [[-0.04, -0.06825, 0.0], [0.17, -0.06825, 0.0]]
# Ground plane in the world frame: a point on it (also the force-plate
# origin) and its normal (out of the ground, any length). 0.90 m below the
# hip: the commanded sole dips up to ~27 mm below it in stance and clears it
# by >= 11 mm in swing.
ground_point: [0.0, -0.90, 0.0]
ground_normal: [0.0, 1.0, 0.0]
# Tangential velocity of the ground surface (treadmill belt), m/s: the hip
# is fixed, so the ground moves back under the foot at about the speed of
# the commanded stance foot (~1 m/s).
ground_velocity: [-1.0, 0.0, 0.0]
# Per point: normal force max(0, stiffness d + damping d_dot) for penetration
# d > 0 (N/m, N*s/m), friction mu = friction, regularised Coulomb below
# slip_velocity (m/s).
stiffness: 30000.0
damping: 300.0
friction: 0.8
slip_velocity: 0.1

# A moving base: a file of the root link's path in world_frame (rows x, y, z
# of Fourier series, m, in data/leg3_walk_fourier.csv's format with the
# header word "axis"; a missing row is 0). "" = the hip is fixed and is the
# world. With a path the hip translates (it does not turn), gravity, the
# ground and the plate are in world_frame, and world_frame -> hip goes out on
# /tf at every step's stamp (config/sim_leg3_moving_hip.yaml sets it).
base_trajectory: ""
world_frame: world
# The force plate's tf frame: a static transform hip (or, with a
# base_trajectory, world_frame) -> force_plate on /tf_static (origin
# ground_point, z = ground_normal, x = the world's x projected on the
# ground), in which force_plate/wrench is published (force on the foot by
# the ground, moment about the plate origin).
force_plate_frame: force_plate

# Simulated seconds before jk_simulator exits (status 0); 0 = run forever.
duration: 0.0

# Wall seconds to wait after start-up before the first step (lets
# subscribers and the tf listeners of other nodes connect).
start_delay: 0.0
