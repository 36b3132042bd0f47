#!/usr/bin/python3
"""Helpers of the large robot_description check (test/faults/big_description.sh).

    big_description.py urdf OUT.urdf JOINTS MEGABYTES
        A tree of JOINTS revolute joints (each link's parent drawn from the
        links before it, fixed seed), solid boxes with a valid inertia, axes
        along x, y or z; every link padded with the same box visual until the
        file has MEGABYTES MB. Deterministic.
    big_description.py probe JOINTS TIMEOUT
        Publishes one joint_states message naming j0 .. j<JOINTS-1> (all at
        0.1 rad) every 0.1 s until a joint_efforts message with JOINTS finite
        efforts arrives (at most TIMEOUT s); prints "answered N joints" or
        exits 1.
"""
import math
import random
import sys


def urdf(out, joints, megabytes):
    rng = random.Random(20261218)
    visual = '<visual><origin xyz="0 0 0.05"/><geometry><box size="0.1 0.1 0.1"/></geometry></visual>'
    pad = visual * max(0, int(megabytes * 1e6 / (joints + 1) / len(visual)))
    parts = ['<?xml version="1.0"?>\n<robot name="big">\n']
    for i in range(joints + 1):
        m, a, b, c = 1.0 + rng.random(), 0.05, 0.1, 0.2
        ixx, iyy, izz = m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12
        parts.append('<link name="l%d"><inertial><mass value="%.6f"/><inertia ixx="%.9f" iyy="%.9f" izz="%.9f" '
                     'ixy="0" ixz="0" iyz="0"/></inertial>%s</link>\n' % (i, m, ixx, iyy, izz, pad))
    for i in range(1, joints + 1):
        parent = rng.randrange(i)
        axis = ["1 0 0", "0 1 0", "0 0 1"][rng.randrange(3)]
        parts.append('<joint name="j%d" type="revolute"><parent link="l%d"/><child link="l%d"/>'
                     '<origin xyz="0 0 0.1" rpy="0 0 %.3f"/><axis xyz="%s"/>'
                     '<limit lower="-3" upper="3" effort="100" velocity="10"/></joint>\n'
                     % (i - 1, parent, i, rng.uniform(-math.pi, math.pi), axis))
    parts.append("</robot>\n")
    with open(out, "w") as f:
        f.write("".join(parts))


def probe(joints, timeout):
    import rospy
    from sensor_msgs.msg import JointState

    rospy.init_node("big_description_probe")
    got = []
    rospy.Subscriber("joint_efforts", JointState, lambda m: got.append(m))
    pub = rospy.Publisher("joint_states", JointState, queue_size=10)
    msg = JointState(name=["j%d" % i for i in range(joints)], position=[0.1] * joints)
    deadline = rospy.get_time() + timeout
    while not got and rospy.get_time() < deadline and not rospy.is_shutdown():
        msg.header.stamp = rospy.Time.now()
        pub.publish(msg)
        rospy.sleep(0.1)
    if not got:
        sys.exit("no joint_efforts within %g s" % timeout)
    efforts = got[0].effort
    if len(efforts) != joints or not all(math.isfinite(e) for e in efforts):
        sys.exit("joint_efforts with %d efforts, not %d finite ones" % (len(efforts), joints))
    print("answered %d joints" % joints)


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "urdf":
        urdf(sys.argv[2], int(sys.argv[3]), float(sys.argv[4]))
    elif len(sys.argv) == 4 and sys.argv[1] == "probe":
        probe(int(sys.argv[2]), float(sys.argv[3]))
    else:
        sys.exit(__doc__)
