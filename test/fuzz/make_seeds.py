#!/usr/bin/env python3
"""Writes the seed corpora of fuzz_messages and fuzz_events
(test/fuzz/corpus/{messages,events}/). Deterministic; needs Debian's python3
with the ROS message modules: /usr/bin/python3 test/fuzz/make_seeds.py

fuzz_messages input: a configuration byte, then records
  kind (1 byte), length (2 bytes, little-endian), serialized message
(see test/fuzz/fuzz_messages.cpp). fuzz_events takes FuzzedDataProvider
bytes: random seeds of a few sizes."""
import io
import math
import os
import random
import struct

from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState
import rospy

HERE = os.path.dirname(os.path.abspath(__file__))
JOINTS = ["shoulder_abduction", "shoulder_flexion", "shoulder_rotation", "elbow_flexion",
          "forearm_pronation", "wrist_flexion", "wrist_deviation"]


def ser(msg):
    b = io.BytesIO()
    msg.serialize(b)
    return b.getvalue()


def joint_state(t, velocity=False, names=JOINTS):
    m = JointState()
    m.header.stamp = rospy.Time.from_sec(t)
    m.name = list(names)
    m.position = [0.3 * math.sin(2 * t + k) for k in range(len(names))]
    if velocity:
        m.velocity = [0.6 * math.cos(2 * t + k) for k in range(len(names))]
    return m


def wrench(t, frame, w=(0.3, -0.2, 0.1, 5.0, -3.0, 12.0)):
    m = WrenchStamped()
    m.header.stamp = rospy.Time.from_sec(t)
    m.header.frame_id = frame
    (m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z,
     m.wrench.force.x, m.wrench.force.y, m.wrench.force.z) = w
    return m


def record(kind, msg):
    b = ser(msg) if not isinstance(msg, bytes) else msg
    return bytes([kind]) + struct.pack("<H", len(b)) + b


def write(surface, name, data):
    d = os.path.join(HERE, "corpus", surface)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def stream(cfg, n, t0=1000.0, rate=100.0, wrenches=True, velocity=False, poll=False):
    out = bytes([cfg])
    for i in range(n):
        t = t0 + i / rate
        if wrenches:
            out += record(1, wrench(t, "hand"))
            out += record(2, wrench(t, "plate"))
        out += record(0 | (0x40 if poll else 0), joint_state(t, velocity))
    return out


def main():
    write("messages", "regular_no_filter", stream(0, 12))
    write("messages", "regular_lowpass_estimated", stream(1, 20))
    write("messages", "velocity_induced_skip", stream(2 | 4 | 8, 10, velocity=True))
    write("messages", "wait_late_wrench", stream(16 | 8, 6, wrenches=False, poll=True) +
          record(1, wrench(1000.0, "hand")) + record(2, wrench(1000.0, "plate")))
    bad = bytes([0])
    bad += record(0, joint_state(1000.0, names=JOINTS[:3]))          # missing joints
    bad += record(0, joint_state(1000.0, names=JOINTS + ["extra"]))  # extra name
    bad += record(0, joint_state(1000.0, names=[JOINTS[0]] * 7))     # duplicates
    bad += record(1, wrench(1000.0, ""))                              # empty frame
    bad += record(2, wrench(1000.0, "upper_arm"))                     # a link frame
    bad += record(1, wrench(1000.0, "hand", (float("nan"),) * 6))
    bad += record(0 | 4, joint_state(999.0))                          # now = previous
    bad += record(0 | 12, joint_state(1001.0))                        # now = 0
    bad += record(0, ser(joint_state(1002.0))[:25])                   # truncated
    write("messages", "bad_inputs", bad)

    rnd = random.Random(20240501)
    for size in (16, 64, 256, 1024, 4096):
        write("events", "random_%d" % size, bytes(rnd.getrandbits(8) for _ in range(size)))
    # mostly "burst" events (the selector byte is consumed from the end)
    write("events", "bursts", bytes(rnd.getrandbits(8) for _ in range(64)) + bytes([9, 40, 1] * 30))


if __name__ == "__main__":
    main()
