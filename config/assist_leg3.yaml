# jk_assist parameters for launch/assist_demo.launch (jk_simulator's leg3
# with an exoskeleton at the ankle), loaded after config/demo_leg3.yaml: the
# estimator's parameters are joint_kinetics_node's (config/kinetics.yaml
# documents them all); below, the device's and the assist's.

# The joint states come at exactly 1 kHz: the estimator and the assist's
# low-pass are designed for it (jk_assist requires it to be set).
sample_rate_hz: 1000.0

# The torque the device applies, by joint name, on device_efforts (the demo
# remaps it to jk_simulator's true_device_efforts, the exoskeleton's part as
# applied), aligned to the joint states like a wrench: the biological moment
# is the inverse-dynamics total minus it.
device_source: topic
# The joints the device drives and jk_assist commands: URDF joint names
# (refused at start if the model has no such joint).
device_joints: [ankle_joint]

# device_command = gain x biological moment at device_joints (dimensionless;
# 0 = transparent: the command stays 0). The human's share then falls to
# total / (1 + gain) if the total stays the same (docs/assist.md).
gain: 0.3
# Causal Butterworth low-pass of the command (Hz, order); 0 = none. 20 Hz,
# order 2 delays it by 11.2 ms and smooths the moment's heel-strike spikes.
assist_cutoff_hz: 20.0
assist_filter_order: 2
# The actuator's torque limit (N m) and the command's rate limit (N m/s).
max_effort: 30.0
max_rate: 1000.0
# Without a biological moment for this long (s: input stale, rejected or
# non-finite) the command goes to 0 (published every assist_watchdog / 10
# while stopped); the next good sample ramps it in again.
assist_watchdog: 0.02
