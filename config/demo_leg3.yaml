# joint_kinetics_node parameters for launch/demo.launch (jk_simulator on
# urdf/leg3.urdf); every other parameter keeps its default (config/kinetics.yaml
# documents them all).

# leg3 has y up
gravity: [0.0, -9.81, 0.0]

# The simulator's force plate: the ground's wrench on the foot, in the static
# tf frame force_plate (hip -> force_plate on /tf_static).
external_wrenches: [{topic: force_plate/wrench, link: foot}]

# No low-pass. The simulated joint states and forces are noise-free and come
# with exact velocities, so a low-pass would only delay the estimate (37.5 ms
# at 6 Hz, order 2) and smear the heel-strike transient, and the demo compares
# the estimate with the applied efforts (true_efforts) stamp by stamp. With
# measured data use 6 to 15 Hz (Winter's range for gait), the same for the
# kinematics and the force plate, as the node does.
cutoff_hz: 0.0

# The wrench is published at the same stamps as the joint states but on its
# own connection, so it may arrive just after them: wait up to 20 ms for the
# sample at or after each joint-state stamp instead of using the one before.
wrench_wait: 0.02
