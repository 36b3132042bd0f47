#!/usr/bin/python3
"""Generate urdf/humanoid30.urdf, the 30-DOF humanoid benchmark tree.

Usage: gen_humanoid.py [OUT]   (default: urdf/humanoid30.urdf beside scripts/)

Deterministic (no randomness, fixed float formatting): running it again
reproduces the committed file byte for byte. Edit this script, not the URDF.

Every massive link is a solid box whose inertia follows from its size and
mass, so every tensor is physically valid by construction.
"""
import math
import os
import sys

HALF_PI = math.pi / 2


def num(v):
    """A float as text, 9 significant digits, '0' for zero."""
    s = "%.9g" % v
    return "0" if s in ("0", "-0") else s


def vec(v):
    return " ".join(num(x) for x in v)


def box_inertia(m, size):
    """Principal moments of a solid box of mass m (kg), edges a, b, c (m)."""
    a, b, c = size
    return (m * (b * b + c * c) / 12, m * (a * a + c * c) / 12, m * (a * a + b * b) / 12)


class Urdf:
    def __init__(self):
        self.lines = []

    def link(self, name, mass=None, com=(0, 0, 0), size=None):
        """A link; with mass, a solid box of `size` centred on `com`."""
        if mass is None:
            self.lines.append('  <link name="%s"/>' % name)
            return
        ixx, iyy, izz = box_inertia(mass, size)
        self.lines += [
            '  <link name="%s">' % name,
            '    <!-- box %s m, %s kg -->' % (" x ".join(num(s) for s in size), num(mass)),
            "    <inertial>",
            '      <origin xyz="%s" rpy="0 0 0"/>' % vec(com),
            '      <mass value="%s"/>' % num(mass),
            '      <inertia ixx="%s" ixy="0" ixz="0" iyy="%s" iyz="0" izz="%s"/>'
            % (num(ixx), num(iyy), num(izz)),
            "    </inertial>",
            "    <visual>",
            '      <origin xyz="%s" rpy="0 0 0"/>' % vec(com),
            '      <geometry><box size="%s"/></geometry>' % vec(size),
            '      <material name="body"/>',
            "    </visual>",
            "  </link>",
        ]

    def joint(self, name, parent, child, xyz, axis=None, limit=None, rpy=(0, 0, 0)):
        """A revolute joint (axis and limit given) or a fixed one."""
        kind = "fixed" if axis is None else "revolute"
        self.lines += [
            '  <joint name="%s" type="%s">' % (name, kind),
            '    <parent link="%s"/>' % parent,
            '    <child link="%s"/>' % child,
            '    <origin xyz="%s" rpy="%s"/>' % (vec(xyz), vec(rpy)),
        ]
        if axis is not None:
            lower, upper, effort = limit
            self.lines += [
                '    <axis xyz="%s"/>' % vec(axis),
                '    <limit lower="%s" upper="%s" effort="%s" velocity="10"/>'
                % (num(lower), num(upper), num(effort)),
            ]
        self.lines.append("  </joint>")

    def comment(self, text):
        self.lines.append("  <!-- %s -->" % text)


X, Y, Z = (1, 0, 0), (0, 1, 0), (0, 0, 1)


def torso_and_head(u):
    u.comment("torso: yaw then pitch above the pelvis")
    u.joint("torso_yaw", "pelvis", "torso_yaw_link", (0, 0, 0.10), Z, (-1.0, 1.0, 150))
    u.link("torso_yaw_link", 0.5, (0, 0, 0), (0.08, 0.08, 0.04))
    u.joint("torso_pitch", "torso_yaw_link", "torso", (0, 0, 0), Y, (-0.5, 1.2, 300))
    u.link("torso", 18.0, (0, 0, 0.20), (0.22, 0.32, 0.40))
    u.comment("sensor frame: IMU on the torso (massless)")
    u.joint("imu_joint", "torso", "imu_link", (-0.05, 0, 0.10))
    u.link("imu_link")
    u.comment("neck and head")
    u.joint("neck_yaw", "torso", "neck_yaw_link", (0, 0, 0.42), Z, (-1.2, 1.2, 20))
    u.link("neck_yaw_link", 0.3, (0, 0, 0.02), (0.05, 0.05, 0.04))
    u.joint("neck_pitch", "neck_yaw_link", "head", (0, 0, 0.04), Y, (-0.6, 0.8, 20))
    u.link("head", 4.5, (0.01, 0, 0.10), (0.18, 0.16, 0.22))
    u.comment("sensor frame: camera optical frame (z forward, x right, y down)")
    u.joint("head_camera_joint", "head", "head_camera", (0.09, 0, 0.10), rpy=(-HALF_PI, 0, -HALF_PI))
    u.link("head_camera")


def arm(u, side, sy):
    """A 7-DOF arm on side 'l' (sy = +1) or 'r' (sy = -1); same axes both sides."""
    p = side + "_"
    u.comment("%s arm: shoulder pitch, roll, yaw; elbow; wrist yaw, pitch, roll" % side)
    u.joint(p + "shoulder_pitch", "torso", p + "shoulder_pitch_link", (0, sy * 0.20, 0.34), Y, (-2.5, 2.5, 80))
    u.link(p + "shoulder_pitch_link", 0.5, (0, sy * 0.03, 0), (0.06, 0.06, 0.06))
    u.joint(p + "shoulder_roll", p + "shoulder_pitch_link", p + "shoulder_roll_link", (0, 0, 0), X, (-1.6, 1.6, 80))
    u.link(p + "shoulder_roll_link", 0.5, (0, 0, -0.03), (0.06, 0.06, 0.06))
    u.joint(p + "shoulder_yaw", p + "shoulder_roll_link", p + "upper_arm", (0, 0, 0), Z, (-1.6, 1.6, 40))
    u.link(p + "upper_arm", 2.0, (0, 0, -0.14), (0.08, 0.08, 0.28))
    u.joint(p + "elbow", p + "upper_arm", p + "forearm", (0, 0, -0.28), Y, (-2.5, 0, 40))
    u.link(p + "forearm", 1.2, (0, 0, -0.12), (0.07, 0.07, 0.25))
    u.joint(p + "wrist_yaw", p + "forearm", p + "wrist_yaw_link", (0, 0, -0.25), Z, (-1.6, 1.6, 10))
    u.link(p + "wrist_yaw_link", 0.2, (0, 0, 0), (0.04, 0.04, 0.04))
    u.joint(p + "wrist_pitch", p + "wrist_yaw_link", p + "wrist_pitch_link", (0, 0, 0), Y, (-1.2, 1.2, 10))
    u.link(p + "wrist_pitch_link", 0.2, (0, 0, 0), (0.04, 0.04, 0.04))
    u.joint(p + "wrist_roll", p + "wrist_pitch_link", p + "hand", (0, 0, 0), X, (-0.8, 0.8, 10))
    u.link(p + "hand", 0.5, (0, 0, -0.07), (0.08, 0.03, 0.10))
    u.comment("sensor frame: %s wrist force-torque sensor (massless)" % side)
    u.joint(p + "hand_ft_joint", p + "hand", p + "hand_ft", (0, 0, -0.02))
    u.link(p + "hand_ft")


def leg(u, side, sy):
    """A 6-DOF leg on side 'l' (sy = +1) or 'r' (sy = -1); same axes both sides."""
    p = side + "_"
    u.comment("%s leg: hip yaw, roll, pitch; knee; ankle pitch, roll" % side)
    u.joint(p + "hip_yaw", "pelvis", p + "hip_yaw_link", (0, sy * 0.09, -0.05), Z, (-0.8, 0.8, 150))
    u.link(p + "hip_yaw_link", 0.8, (0, 0, -0.03), (0.08, 0.08, 0.06))
    u.joint(p + "hip_roll", p + "hip_yaw_link", p + "hip_roll_link", (0, 0, -0.06), X, (-0.6, 0.6, 300))
    u.link(p + "hip_roll_link", 0.8, (0, 0, 0), (0.08, 0.08, 0.08))
    u.joint(p + "hip_pitch", p + "hip_roll_link", p + "thigh", (0, 0, 0), Y, (-2.0, 0.6, 300))
    u.link(p + "thigh", 7.0, (0, 0, -0.18), (0.12, 0.12, 0.42))
    u.joint(p + "knee", p + "thigh", p + "shank", (0, 0, -0.42), Y, (0, 2.4, 300))
    u.link(p + "shank", 3.2, (0, 0, -0.19), (0.10, 0.10, 0.42))
    u.joint(p + "ankle_pitch", p + "shank", p + "ankle_pitch_link", (0, 0, -0.42), Y, (-0.6, 0.9, 200))
    u.link(p + "ankle_pitch_link", 0.3, (0, 0, 0), (0.05, 0.05, 0.05))
    u.joint(p + "ankle_roll", p + "ankle_pitch_link", p + "foot", (0, 0, 0), X, (-0.5, 0.5, 100))
    u.link(p + "foot", 1.2, (0.05, 0, -0.05), (0.24, 0.10, 0.05))
    u.comment("sensor frame: %s sole, ground contact reference (massless)" % side)
    u.joint(p + "sole_joint", p + "foot", p + "sole", (0, 0, -0.075))
    u.link(p + "sole")


HEADER = """<?xml version="1.0"?>
<!--
  humanoid30.urdf: a 30-DOF humanoid tree for benchmarks. GENERATED by
  scripts/gen_humanoid.py; edit the script and rerun it, not this file.

  Frames: x forward, y left, z up (REP-103) in every link at q = 0 (standing,
  arms down). Use with gravity (0, 0, -9.81) m/s^2.
  DOF: torso 2 + neck 2 + arms 2 x 7 + legs 2 x 6 = 30 revolute joints, plus
  6 fixed joints to massless sensor frames (IMU, camera, wrist force-torque
  sensors, soles). Both sides use the same joint axes (robot convention), so
  a roll or yaw angle means opposite anatomical motions left and right.

  Masses and sizes are plausible round values for a 68 kg humanoid, not
  measurements; each massive link is a solid box (principal moments
  m(b^2+c^2)/12 etc.), valid by construction.

  The root `pelvis` carries an inertial: benchmarks may make it a floating
  base, where the pelvis mass matters. kdl_parser ignores a root inertia and
  warns; with a fixed base it enters no joint effort.
-->
<robot name="humanoid30">
  <material name="body"><color rgba="0.7 0.7 0.75 1"/></material>
"""


def build():
    u = Urdf()
    u.link("pelvis", 8.0, (0, 0, 0), (0.20, 0.28, 0.14))
    torso_and_head(u)
    arm(u, "l", +1)
    arm(u, "r", -1)
    leg(u, "l", +1)
    leg(u, "r", -1)
    return HEADER + "\n".join(u.lines) + "\n</robot>\n"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "urdf", "humanoid30.urdf")
    with open(out, "w") as f:
        f.write(build())


if __name__ == "__main__":
    main()
