#!/usr/bin/python3
"""Writes data/leg3_walk_fourier.csv, the walking-like trajectory that
jk_simulator's built-in controller tracks on urdf/leg3.urdf, and
data/leg3_hip_fourier.csv, the pelvis path it moves the hip along with
base_trajectory set (config/sim_leg3_moving_hip.yaml):

    /usr/bin/python3 scripts/make_sim_trajectory.py [OUT.csv [HIP_OUT.csv]]

Deterministic (a least-squares fit, no randomness).

What it is. One stride (1.1 s, stance 60 %) of leg3's three joint angles as a
truncated Fourier series, so the curve is periodic and infinitely smooth
(C-infinity, in particular C2: no acceleration jumps where the stride
repeats). The series are the least-squares fits of
scripts/make_example_trial.py (same key points, same harmonics: 5 for the hip,
6 for the knee and ankle), i.e. approximate normal-cadence ensemble averages of
D. A. Winter, "The Biomechanics and Motor Control of Human Gait" (2nd ed.,
1991), in leg3's signs (hip + = flexion, knee + = extension, ankle + =
dorsiflexion; rad). Time origin t = 0 is heel strike (0 % of the cycle).

One deliberate change: more ankle dorsiflexion in swing (peak 15 deg at
88 % instead of Winter's ~0 to 2 deg). With the hip fixed (the simulator's
default) the pelvis's vertical motion (~5 cm, highest in mid-stance) is
missing and the ground is flat in the hip frame: with Winter's swing ankle the toe would scuff
the ground that the foot presses into in stance. With this change and the
ground at y = -0.90 m (config/sim_leg3.yaml) the commanded heel and toe
(foot-frame x = -0.04 and 0.17 m on the sole) clear the ground by >= 11 mm
in swing and are commanded up to ~27 mm below it in stance (heel ~10 % to
42 %, toe ~10 % to 54 % of the cycle).

The pelvis path. In walking the pelvis rises and falls twice per stride
(~5 cm), highest in mid-stance and mid-swing, which is what keeps the stance
foot on a flat floor. Here its height is the least-squares 3-harmonic fit
that makes the commanded sole's lowest point (heel or ball) reach a
double-humped depth below the ground over 10-54 % of the cycle (10 mm plus
gaussians of 7 % width, 22 mm at 17 % and 20 mm at 50 %), pulled weakly
towards 0 elsewhere: the stance leg is pressed into the ground most at
loading and at push-off, as a body's weight presses it in walking. The
result: 4.7 cm peak to peak, highest at ~33 % and ~89 %, lowest at ~11 %
and ~61 %, and the swing foot clears the ground by >= 17 mm. In simulation
the vertical force then has walking's two humps (~770 N at 16 %, ~480 N at
32 %, ~700 N at 44 %; docs/simulator.md). No fore-aft motion: on the treadmill the
stance foot moves with the belt, and a fore-aft pelvis oscillation would
make it slip.

File format (CSV, '#' lines are comments): one row per joint,
    joint,period,c0,c1,s1,c2,s2,...
meaning q(t) = c0 + sum_k (c_k cos(2 pi k t / period) + s_k sin(2 pi k t / period))
in rad, t and period in s. Rows with fewer harmonics have trailing zeros.
"""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_example_trial import ANKLE, HIP, KNEE, STRIDE, sole_point  # noqa: E402

# Winter's ankle in stance, more dorsiflexion in swing (header)
SIM_ANKLE = [p for p in ANKLE if p[0] <= 62] + [(68, -6), (75, 6), (82, 13), (88, 15), (95, 5)]
# (joint, key points in deg with Winter's clinical sign, harmonics, sign to
# leg3's convention: knee flexion is negative there)
JOINTS = [("hip_joint", HIP, 5, 1.0), ("knee_joint", KNEE, 6, -1.0), ("ankle_joint", SIM_ANKLE, 6, 1.0)]
HARMONICS = max(h for _, _, h, _ in JOINTS)
GROUND = -0.90  # m below the hip: config/sim_leg3.yaml's ground_point
SOLE_X = (-0.04, 0.17)  # heel and ball, foot frame: its contact_points
HIP_HARMONICS = 3


def basis(pct, harmonics):
    """Columns 1, cos(k x), sin(k x), k = 1..harmonics, of the periodic series
    [c0, c1, s1, ...] at pct (% of the cycle; period 100 %)."""
    x = np.asarray(pct) / 100.0 * 2 * math.pi
    return np.column_stack(
        [np.ones_like(x)] + [f(k * x) for k in range(1, harmonics + 1) for f in (np.cos, np.sin)])


def fit(points, harmonics):
    """Least-squares coefficients [c0, c1, s1, ...] through points; the same
    fit as make_example_trial's."""
    return np.linalg.lstsq(basis([p for p, _ in points], harmonics),
                           np.array([v for _, v in points]), rcond=None)[0]


def series(coef, pct):
    """The periodic series [c0, c1, s1, ...] at pct (% of the cycle)."""
    return basis(pct, (len(coef) - 1) // 2) @ coef


def hip_height(joint_coef):
    """The pelvis height's series (m; header) for the joint series (rad)."""
    pct = np.linspace(0, 100, 1101)
    q = [series(c, pct) for c in joint_coef]
    lowest = np.minimum(*(sole_point(q, x)[1] for x in SOLE_X))  # in the hip frame
    bump = lambda centre: np.exp(-0.5 * ((pct - centre) / 7.0) ** 2)
    depth = 0.010 + 0.022 * bump(17) + 0.020 * bump(50)
    stance = (pct >= 10) & (pct <= 54)
    # hip height h with GROUND - (h + lowest) = depth in stance
    want = np.where(stance, GROUND - lowest - depth, 0.0)
    weight = np.where(stance, 1.0, 0.05)
    return np.linalg.lstsq(basis(pct, HIP_HARMONICS) * weight[:, None], want * weight, rcond=None)[0]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "data", "leg3_walk_fourier.csv")
    hip_out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(here, "..", "data", "leg3_hip_fourier.csv")
    joint_coef = []
    with open(out, "w") as f:
        f.write("# leg3.urdf walking-like joint trajectory for jk_simulator (controller: trajectory).\n"
                "# Written by scripts/make_sim_trajectory.py: least-squares truncated Fourier series\n"
                "# through approximate normal-cadence joint angles of D. A. Winter, The Biomechanics\n"
                "# and Motor Control of Human Gait (2nd ed., 1991), as in scripts/make_example_trial.py,\n"
                "# with more ankle dorsiflexion in swing for toe clearance (see the script).\n"
                "# Stride %.3f s, stance 60 %%, t = 0 at heel strike. leg3 signs, rad:\n"
                "# q(t) = c0 + sum_k c_k cos(2 pi k t / period) + s_k sin(2 pi k t / period).\n"
                % STRIDE)
        cols = ["c0"] + ["%s%d" % (c, k) for k in range(1, HARMONICS + 1) for c in ("c", "s")]
        f.write("joint,period," + ",".join(cols) + "\n")
        for name, points, harmonics, sign in JOINTS:
            coef = np.zeros(1 + 2 * HARMONICS)
            coef[:1 + 2 * harmonics] = sign * np.radians(fit(points, harmonics))
            f.write("%s,%.3f,%s\n" % (name, STRIDE, ",".join("%.12g" % c for c in coef)))
            joint_coef.append(coef)
    with open(hip_out, "w") as f:
        f.write("# leg3.urdf pelvis path for jk_simulator (base_trajectory): the hip's height in the\n"
                "# world over the stride of leg3_walk_fourier.csv, written by scripts/make_sim_trajectory.py\n"
                "# (the script says how it is made). x and z stay 0. m:\n"
                "# p(t) = c0 + sum_k c_k cos(2 pi k t / period) + s_k sin(2 pi k t / period).\n")
        cols = ["c0"] + ["%s%d" % (c, k) for k in range(1, HIP_HARMONICS + 1) for c in ("c", "s")]
        f.write("axis,period," + ",".join(cols) + "\n")
        f.write("y,%.3f,%s\n" % (STRIDE, ",".join("%.12g" % c for c in hip_height(joint_coef))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
