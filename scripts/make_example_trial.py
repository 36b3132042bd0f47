#!/usr/bin/python3
"""Writes the bundled example trial for urdf/leg3.urdf (jk_analyze's demo):

    data/leg3_trial_states.csv    100 Hz: time, q:hip_joint, q:knee_joint, q:ankle_joint
    data/leg3_trial_wrenches.csv  1000 Hz: time, fx: fy: fz: px: py: pz: on link foot

Usage: /usr/bin/python3 scripts/make_example_trial.py [OUT_DIR]   (default: data/)
       rosrun joint_kinetics make_example_trial.py OUT_DIR     (installed: OUT_DIR needed)
Deterministic: the same files every run (fixed seed, stdlib random).

What it is. A SYNTHETIC stance phase of level walking, shaped like typical
gait data, not a measurement: smooth curves through approximate values of the
normal-cadence ensemble averages in D. A. Winter, "The Biomechanics and Motor
Control of Human Gait" (2nd ed., 1991) and "Biomechanics and Motor Control of
Human Movement" (4th ed., 2009): thigh, knee and ankle angles, the
double-hump vertical ground reaction force (GRF, peaks ~1.1 body weight) and
a centre of pressure (CoP) rolling from heel to forefoot. The fore-aft force
is not drawn but follows from the inverted-pendulum picture of walking: the
GRF points from the CoP at the body's centre of mass (COM below), so it
brakes while the foot is ahead of the body and propels once it is behind.
Subject: leg3.urdf's 70 kg; stride 1.1 s, stance 60 % of it (0.66 s). The
trial runs from 0.1 s before heel strike (t = 0.1 s) to 0.1 s after toe-off
(t = 0.76 s), so the force starts and ends at zero as a force plate records.

"Hip-fixed" stance. leg3.urdf holds the pelvis still (its root link is the
world) and all joints rotate about +z in the x-y plane (x forward, y up). So
the pelvis neither translates nor rotates: the ground, and with it the CoP,
moves relative to the hip instead of the hip moving over the foot, and the
model's hip angle is the thigh's angle from the vertical (hip flexion plus
the pelvis's anterior tilt), which is what HIP below gives. The inverse
dynamics runs from the foot up, so each joint moment depends only on the GRF
and the segments below it; the fixed hip leaves out the pelvis accelerations
(a few m/s^2) times those segments' masses, small next to the GRF terms. The
ankle and knee moments and powers come out with the textbook pattern; the
hip moment, which hinges on how closely the GRF passes the hip, is only
indicative. The CoP is a point on the sole (foot frame y = -0.06825 m,
leg3.urdf's foot_sole) moving from x = -0.04 m (heel) to 0.17 m (forefoot)
relative to the ankle, placed in the world with the model's own planar
kinematics at the noise-free angles.

Sign convention of the model (leg3.urdf): hip + = flexion, knee + =
extension (flexion negative), ankle + = dorsiflexion, all in radians.
Gravity for the analysis: --gravity 0,-9.81,0.

Noise, as recorded data carries: Gaussian, standard deviation 0.2 deg on each
angle (marker-based joint angles), 2 N on each force component and 1 mm on
the centre of pressure while the foot is loaded. It is why the analysis
filters (6 Hz by default).
"""
import math
import os
import random
import sys

import numpy as np

BODY_MASS = 70.0  # kg, leg3.urdf's subject
BW = BODY_MASS * 9.81  # N
STRIDE = 1.1  # s
STANCE = 0.6 * STRIDE  # s
HEEL_STRIKE = 0.1  # s into the trial
DURATION = HEEL_STRIKE + STANCE + 0.1  # s
STATE_HZ, WRENCH_HZ = 100, 1000
SEED = 20240611

# leg3.urdf geometry (m): thigh and shank along -y of their frames, sole below
# the ankle in the foot frame
THIGH, SHANK, SOLE_Y = 0.42875, 0.4305, -0.06825
COP_START, COP_END = -0.04, 0.17  # foot-frame x of the centre of pressure

# Approximate normal-cadence angles (deg) over the gait cycle (%, 0 = heel
# strike, 60 = toe-off), Winter's clinical signs: flexion +, dorsiflexion +.
# HIP is the thigh from the vertical (see the header).
HIP = [(0, 24), (10, 20), (20, 12), (30, 2), (40, -8), (50, -17), (56, -20), (62, -15),
       (70, 2), (80, 20), (88, 27), (95, 26)]
KNEE = [(0, 3), (6, 11), (13, 17), (20, 15), (30, 9), (40, 5), (47, 8), (53, 16), (60, 35),
        (66, 52), (73, 62), (80, 55), (88, 28), (95, 8)]
ANKLE = [(0, 0), (6, -5), (12, -2), (20, 3.5), (25, 5), (30, 6.5), (40, 9), (46, 10), (52, 5),
         (57, -5), (62, -16), (68, -12), (75, -4), (85, 0), (95, 1)]
# The GRF points at the body's centre of mass, ~0.1 m above the hip joint
# centres (near S2); hip-fixed, so a fixed point of the world (= pelvis) frame.
COM = (0.0, 0.10)  # m
# Ground reaction force (body weights) over stance (%, 0 = heel strike).
VERTICAL = [(0, 0), (5, 0.45), (12, 0.95), (20, 1.12), (26, 1.1), (35, 0.88), (50, 0.74),
            (65, 0.88), (75, 1.06), (80, 1.07), (87, 0.85), (94, 0.35), (100, 0)]
LATERAL = [(0, 0), (10, 0.05), (30, 0.04), (50, 0.03), (70, 0.04), (90, 0.03), (100, 0)]


def fourier_fit(points, harmonics):
    """Least-squares periodic Fourier series (period 100 %) through points:
    a smooth closed curve close to the key values, no spline wiggles."""
    x = np.array([p for p, _ in points]) / 100.0 * 2 * math.pi
    y = np.array([v for _, v in points])
    basis = lambda x: np.column_stack(
        [np.ones_like(x)] + [f(k * x) for k in range(1, harmonics + 1) for f in (np.cos, np.sin)])
    coef = np.linalg.lstsq(basis(x), y, rcond=None)[0]
    return lambda pct: basis(np.asarray(pct) / 100.0 * 2 * math.pi) @ coef


def sine_fit(points, terms):
    """Least-squares sine series over stance (0..100 %): zero at both ends."""
    s = np.array([p for p, _ in points]) / 100.0
    y = np.array([v for _, v in points])
    basis = lambda s: np.column_stack([np.sin(k * math.pi * s) for k in range(1, terms + 1)])
    coef = np.linalg.lstsq(basis(s), y, rcond=None)[0]
    return lambda pct: basis(np.asarray(pct) / 100.0) @ coef


def model_angles(t):
    """Noise-free leg3.urdf joint angles (rad) at trial times t (s)."""
    pct = (np.asarray(t) - HEEL_STRIKE) / STRIDE * 100.0
    hip = fourier_fit(HIP, 5)(pct)
    knee = fourier_fit(KNEE, 6)(pct)
    ankle = fourier_fit(ANKLE, 6)(pct)
    return np.radians(hip), -np.radians(knee), np.radians(ankle)  # knee + = extension


def sole_point(q, x_foot):
    """World position of foot-frame point (x_foot, SOLE_Y): planar chain from
    the hip at the origin, every joint about +z."""
    hip, knee, ankle = q
    a1, a2, a3 = hip, hip + knee, hip + knee + ankle
    # segment i points along -y of its frame: (sin a, -cos a) in the world
    x = THIGH * np.sin(a1) + SHANK * np.sin(a2) + x_foot * np.cos(a3) - SOLE_Y * np.sin(a3)
    y = -THIGH * np.cos(a1) - SHANK * np.cos(a2) + x_foot * np.sin(a3) + SOLE_Y * np.cos(a3)
    return x, y


def write(path, names, columns):
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        for row in zip(*columns):
            f.write(",".join("%.6f" % v if k else "%.3f" % v for k, v in enumerate(row)) + "\n")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    if len(sys.argv) > 1:
        out = sys.argv[1]
    elif os.path.exists(os.path.join(here, "..", "package.xml")):  # the source tree's scripts/
        out = os.path.join(here, "..", "data")
    else:  # installed in lib/joint_kinetics/: no data/ of ours beside it
        sys.exit("make_example_trial.py: give OUT_DIR (the default, data/, is the source tree's)")
    os.makedirs(out, exist_ok=True)
    rng = random.Random(SEED)
    noise = lambda sd, n: np.array([rng.gauss(0.0, sd) for _ in range(n)])

    # states: angles plus measurement noise
    ts = np.arange(round(DURATION * STATE_HZ) + 1) / STATE_HZ
    q = model_angles(ts)
    angle_sd = math.radians(0.2)
    write(os.path.join(out, "leg3_trial_states.csv"),
          ["time", "q:hip_joint", "q:knee_joint", "q:ankle_joint"],
          [ts] + [qj + noise(angle_sd, len(ts)) for qj in q])

    # wrenches: GRF on the foot at the centre of pressure, zero in the air
    tw = np.arange(round(DURATION * WRENCH_HZ) + 1) / WRENCH_HZ
    pct = (tw - HEEL_STRIKE) / STANCE * 100.0
    loaded = (pct > 0) & (pct < 100)
    s = np.clip(pct / 100.0, 0.0, 1.0)
    px, py = sole_point(model_angles(tw), COP_START + (COP_END - COP_START) * s)
    fy = np.where(loaded, BW * sine_fit(VERTICAL, 6)(pct), 0.0)
    fx = fy * (COM[0] - px) / (COM[1] - py)
    fz = np.where(loaded, BW * sine_fit(LATERAL, 4)(pct), 0.0)
    force = [f + np.where(loaded, noise(2.0, len(tw)), 0.0) for f in (fx, fy, fz)]
    px = px + np.where(loaded, noise(0.001, len(tw)), 0.0)
    py = py + np.where(loaded, noise(0.001, len(tw)), 0.0)
    write(os.path.join(out, "leg3_trial_wrenches.csv"),
          ["time", "fx:foot", "fy:foot", "fz:foot", "px:foot", "py:foot", "pz:foot"],
          [tw] + force + [px, py, np.zeros_like(tw)])
    return 0


if __name__ == "__main__":
    sys.exit(main())
