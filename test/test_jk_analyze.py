#!/usr/bin/python3
"""End-to-end tests of jk_analyze against DESIGN.md's "jk_analyze CSV contract".

Usage: /usr/bin/python3 test/test_jk_analyze.py PATH/TO/jk_analyze SOURCE_DIR [--junit OUT.xml]

Oracles are closed forms computed here, never jk_analyze itself: a single
pendulum's equation of motion, the moment of a static force about each joint
from planar forward kinematics, numpy's linear interpolation, and the
Butterworth magnitude response. For mimic joints: the same model with the
follower welded (multiplier 0), and the virtual-work sum over the plain tree
(the <mimic> elements removed, every joint's values given). Prints
"N passed, N failed" last and exits non-zero on any failure.
"""
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

EXE = None
SRC = None

G = 9.81
# the pendulum: one link on a joint at the origin, com at R along +x
M, R, I_C = 2.0, 0.5, 0.1  # kg, m, kg m^2 about the com (axis of rotation)
PENDULUM = """<robot name="pendulum">
  <link name="base"/>
  <link name="arm">
    <inertial><origin xyz="{r} 0 0"/><mass value="{m}"/>
      <inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="swing" type="continuous"><parent link="base"/><child link="arm"/>
    <axis xyz="{axis}"/></joint>
</robot>
"""
# two_link.urdf geometry (see the file): joint2 at L1 along link1, tip at L2
L1, L2 = 0.4, 0.4

# one line: "jk_analyze: FILE:LINE:COLUMN: message"; "FILE:LINE: message" for
# a whole line (a missing column: the header), "FILE: message" for the file
LOCATED = re.compile(
    r"^jk_analyze: (?P<file>[^:]+)(?::(?P<line>\d+)(?::(?P<col>\d+))?)?: (?P<msg>.*)$")
WARNING = "jk_analyze: warning: "


def write_csv(path, columns):
    """columns: list of (name, values); values printed with repr (exact)."""
    n = len(columns[0][1])
    with open(path, "w") as f:
        f.write(",".join(name for name, _ in columns) + "\n")
        for r in range(n):
            f.write(",".join(repr(float(v[r])) for _, v in columns) + "\n")


def parse_csv(text):
    lines = text.strip().split("\n")
    names = lines[0].split(",")
    data = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    return names, {name: data[:, k] for k, name in enumerate(names)}


class AnalyzeTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="jk_analyze_test_")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def path(self, name):
        return os.path.join(self.dir, name)

    def run_tool(self, *args, env=None):
        p = subprocess.run([EXE] + [str(a) for a in args], capture_output=True, text=True,
                           timeout=60, env=env)
        return p.returncode, p.stdout, p.stderr

    def analyze(self, *args):
        """Runs jk_analyze with --out, expects success, returns (names, columns)."""
        out = self.path("out.csv")
        rc, stdout, stderr = self.run_tool(*args, "--out", out)
        self.assertEqual(rc, 0, stderr)
        self.assertEqual(stdout, "")
        with open(out) as f:
            return parse_csv(f.read())

    def pendulum(self, axis="0 0 1"):
        path = self.path("pendulum_%s.urdf" % axis.replace(" ", ""))
        with open(path, "w") as f:
            f.write(PENDULUM.format(r=R, m=M, i=I_C, axis=axis))
        return path

    def urdf(self, name):
        return os.path.join(SRC, "urdf", name)

    def expect_error(self, args, rc, file=None, line=None, col=None, words=(), warnings=False):
        """Runs a failing case: exit status, ONE stderr line with the location,
        and neither the --out file nor any temporary beside it left behind.
        warnings: the model's own warning lines may come first."""
        out = self.path("bad_out.csv")
        before = sorted(os.listdir(self.dir))
        code, stdout, stderr = self.run_tool(*args, "--out", out)
        self.assertEqual(code, rc, stderr)
        self.assertEqual(stdout, "")
        lines = stderr.split("\n")
        if warnings:
            while len(lines) > 2 and lines[0].startswith(WARNING):
                lines.pop(0)
        self.assertEqual(len(lines), 2, "not one line: %r" % stderr)
        self.assertEqual(lines[1], "")
        msg = lines[0]
        self.assertTrue(msg.startswith("jk_analyze: "), msg)
        if file is not None:
            m = LOCATED.match(msg)
            self.assertIsNotNone(m, msg)
            self.assertEqual(m.group("file"), file, msg)
            self.assertEqual(m.group("line"), None if line is None else str(line), msg)
            self.assertEqual(m.group("col"), None if col is None else str(col), msg)
        for w in words:
            self.assertIn(w, msg)
        self.assertEqual(sorted(os.listdir(self.dir)), before, "files left behind")
        return msg


def zero_lag_gain(f, fc, fs, order=2):
    """Magnitude of jk_analyze's zero-lag low-pass at f: a Butterworth of
    `order` run forward and backward, designed (include/jk/filter.h) so that
    the combined |H|^2 is 1/sqrt(2) at fc."""
    ratio = math.tan(math.pi * f / fs) / math.tan(math.pi * fc / fs)
    one_pass = ratio * (math.sqrt(2) - 1) ** (1.0 / (2 * order))
    return 1.0 / (1.0 + one_pass ** (2 * order))


def pendulum_motion(t, a=0.5, w=2 * math.pi):
    return a * np.sin(w * t), a * w * np.cos(w * t), -a * w * w * np.sin(w * t)


class ContractTest(AnalyzeTest):
    def test_columns_order_and_derivatives_used_as_given(self):
        t = np.arange(50) / 100.0
        q1, qd1, qdd1 = pendulum_motion(t)
        q2 = 0.3 * np.cos(3 * t)
        states = self.path("states.csv")
        # any column order; qd/qdd given for joint2 only
        write_csv(states, [("qdd:joint2", -2.7 * np.cos(3 * t)), ("q:joint2", q2),
                           ("time", t), ("qd:joint2", -0.9 * np.sin(3 * t)), ("q:joint1", q1)])
        names, c = self.analyze("--urdf", self.urdf("two_link.urdf"), "--states", states,
                                "--no-filter")
        joints = ["joint1", "joint2"]
        self.assertEqual(names, ["time"] + ["%s:%s" % (p, j) for p in
                                            ("tau", "power", "q", "qd", "qdd") for j in joints])
        self.assertTrue(np.array_equal(c["time"], t))
        self.assertTrue(np.array_equal(c["q:joint1"], q1))  # unfiltered, exact round trip
        self.assertTrue(np.array_equal(c["qd:joint2"], -0.9 * np.sin(3 * t)))
        self.assertTrue(np.array_equal(c["qdd:joint2"], -2.7 * np.cos(3 * t)))
        for j in joints:
            np.testing.assert_allclose(c["power:" + j], c["tau:" + j] * c["qd:" + j],
                                       rtol=1e-15, atol=1e-12)

    def test_stdout_when_no_out(self):
        t = np.arange(10) / 100.0
        states = self.path("states.csv")
        write_csv(states, [("time", t), ("q:swing", 0.1 * t), ("qd:swing", 0 * t + 0.1),
                           ("qdd:swing", 0 * t)])
        # gravity across the axis: no warning that it changes no effort
        args = ["--urdf", self.pendulum(), "--states", states, "--gravity", "0,-9.81,0"]
        rc, stdout, stderr = self.run_tool(*args)
        self.assertEqual((rc, stderr), (0, ""))
        self.analyze(*args)
        with open(self.path("out.csv")) as f:
            self.assertEqual(stdout, f.read())

    def test_long_output_in_order_and_printf_17g(self):
        # 20001 rows of 11 columns: three of the blocks csv::write formats
        # on all cores (2 MB, 5940 rows here) and a partial fourth; every row
        # in its place (time and the given q echoed exactly), every cell
        # what printf's %.17g prints (Python's % is C's printf)
        n = 20001
        t = np.arange(n) / 1000.0
        q1, qd1, qdd1 = pendulum_motion(t)
        states = self.path("states.csv")
        write_csv(states, [("time", t), ("q:joint1", q1), ("q:joint2", 0.3 * np.cos(3 * t))])
        out = self.path("out.csv")
        rc, stdout, stderr = self.run_tool("--urdf", self.urdf("two_link.urdf"), "--states", states,
                                           "--no-filter", "--out", out)
        self.assertEqual(rc, 0, stderr)
        with open(out) as f:
            lines = f.read().split("\n")
        self.assertEqual((len(lines), lines[-1]), (n + 2, ""))
        rows = [line.split(",") for line in lines[1:-1]]
        for r in range(n):
            self.assertEqual(float(rows[r][0]), t[r], "row %d out of place" % r)
            self.assertEqual(float(rows[r][5]), q1[r], "row %d out of place" % r)
            for cell in rows[r]:
                self.assertEqual(cell, "%.17g" % float(cell), "row %d" % r)

    def test_help_documents_default_cutoff(self):
        rc, stdout, _ = self.run_tool("--help")
        self.assertEqual(rc, 0)
        self.assertIn("Default 6 Hz", stdout)
        self.assertIn("floating or planar root joint", stdout)
        for option in ("--mimic-tolerance", "--repair-inertia"):
            self.assertIn(option, stdout)


class PendulumTest(AnalyzeTest):
    """tau = (I + m r^2) qdd + m g r cos q for gravity -g along y, axis z."""

    def expected(self, q, qdd):
        return (I_C + M * R * R) * qdd + M * G * R * np.cos(q)

    def test_given_derivatives(self):
        t = np.arange(201) / 100.0
        q, qd, qdd = pendulum_motion(t)
        states = self.path("states.csv")
        write_csv(states, [("time", t), ("q:swing", q), ("qd:swing", qd), ("qdd:swing", qdd)])
        _, c = self.analyze("--urdf", self.pendulum(), "--states", states, "--no-filter",
                            "--gravity", "0,-9.81,0")
        # rounding only: terms of size ~10 N m
        np.testing.assert_allclose(c["tau:swing"], self.expected(q, qdd), rtol=0, atol=1e-12)
        np.testing.assert_allclose(c["power:swing"], c["tau:swing"] * qd, rtol=1e-15)

    def test_differentiated_without_filter(self):
        h, a, w = 0.01, 0.5, 2 * math.pi
        t = np.arange(201) * h
        q, qd, qdd = pendulum_motion(t, a, w)
        states = self.path("states.csv")
        write_csv(states, [("time", t), ("q:swing", q)])
        _, c = self.analyze("--urdf", self.pendulum(), "--states", states, "--no-filter",
                            "--gravity", "0,-9.81,0")
        # truncation error of the differences (Taylor remainders, |q^(k)| <= a w^k):
        # qd: h^2/6 q''' inside, h^2/3 q''' at the one-sided ends;
        # qdd: h^2/12 q'''' inside, 11/12 h^2 q'''' at the ends (4-point formula)
        tol_qd = h * h / 3 * a * w ** 3
        tol_qdd = 11.0 / 12 * h * h * a * w ** 4
        self.assertTrue(np.array_equal(c["q:swing"], q))
        np.testing.assert_allclose(c["qd:swing"], qd, rtol=0, atol=tol_qd)
        np.testing.assert_allclose(c["qdd:swing"], qdd, rtol=0, atol=tol_qdd)
        inner = slice(1, -1)
        np.testing.assert_allclose(c["qdd:swing"][inner], qdd[inner], rtol=0,
                                   atol=h * h / 12 * a * w ** 4)
        np.testing.assert_allclose(c["tau:swing"], self.expected(q, qdd), rtol=0,
                                   atol=(I_C + M * R * R) * tol_qdd)

    def test_default_gravity_is_minus_z(self):
        # axis y, com along x: R_y(q) x = (cos q, 0, -sin q); gravity -z pulls
        # with moment +m g r cos q about y, so holding it takes -m g r cos q
        t = np.arange(20) / 100.0
        q, qd, qdd = pendulum_motion(t)
        states = self.path("states.csv")
        write_csv(states, [("time", t), ("q:swing", q), ("qd:swing", qd), ("qdd:swing", qdd)])
        _, c = self.analyze("--urdf", self.pendulum("0 1 0"), "--states", states, "--no-filter")
        np.testing.assert_allclose(c["tau:swing"],
                                   (I_C + M * R * R) * qdd - M * G * R * np.cos(q),
                                   rtol=0, atol=1e-12)
        # and --gravity replaces it
        _, c = self.analyze("--urdf", self.pendulum("0 1 0"), "--states", states,
                            "--no-filter", "--gravity", "0,0,0")
        np.testing.assert_allclose(c["tau:swing"], (I_C + M * R * R) * qdd, rtol=0, atol=1e-12)

    def test_default_filter_is_6hz(self):
        t = np.arange(201) / 100.0
        q, _, qdd = pendulum_motion(t)
        states = self.path("states.csv")
        write_csv(states, [("time", t), ("q:swing", q)])
        args = ["--urdf", self.pendulum(), "--states", states, "--gravity", "0,-9.81,0"]
        default = self.analyze(*args)[1]
        six = self.analyze(*args, "--cutoff", "6")[1]
        three = self.analyze(*args, "--cutoff", "3")[1]
        for k in default:
            self.assertTrue(np.array_equal(default[k], six[k]), k)
        self.assertFalse(np.array_equal(default["q:swing"], three["q:swing"]))
        # away from the edges (0.5 s, many filter time constants) the 1 Hz
        # motion comes out scaled by the filter's gain g; 1e-4 rad covers the
        # decayed edge transient. qdd also carries the h^2/12 a w^4 difference
        # error; tau the inertia times that plus m g r times the q error.
        a, w, h = 0.5, 2 * math.pi, 0.01
        g = zero_lag_gain(1.0, 6.0, 100.0)
        inner = slice(50, -50)
        tol_q = (1 - g) * a + 1e-4
        tol_qdd = (1 - g) * a * w * w + h * h / 12 * a * w ** 4 + 1e-4 * w * w
        np.testing.assert_allclose(default["q:swing"][inner], q[inner], rtol=0, atol=tol_q)
        np.testing.assert_allclose(default["tau:swing"][inner], self.expected(q, qdd)[inner],
                                   rtol=0, atol=(I_C + M * R * R) * tol_qdd + M * G * R * tol_q)


class FilterTest(AnalyzeTest):
    """Matched filtering: positions and wrenches through the same low-pass."""

    def test_cutoff_removes_noise_from_positions_and_wrenches(self):
        fs_q, fs_w, fc = 200.0, 1000.0, 6.0
        tq = np.arange(401) / fs_q
        tw = np.arange(2001) / fs_w
        slow = lambda t: 0.4 * np.sin(2 * math.pi * 1.0 * t)
        fast = lambda t: 0.02 * np.sin(2 * math.pi * 40.0 * t)
        states = self.path("states.csv")
        write_csv(states, [("time", tq), ("q:joint1", slow(tq) + fast(tq)),
                           ("q:joint2", 0 * tq + 0.5), ("qd:joint1", 0 * tq),
                           ("qd:joint2", 0 * tq), ("qdd:joint1", 0 * tq), ("qdd:joint2", 0 * tq)])
        # force at the tip of link2 (welded frame; the default point is its origin)
        fy = -50.0 + 20.0 * np.sin(2 * math.pi * 40.0 * tw)
        wrenches = self.path("wrenches.csv")
        write_csv(wrenches, [("time", tw), ("fx:link2_tip", 0 * tw), ("fy:link2_tip", fy),
                             ("fz:link2_tip", 0 * tw)])
        args = ["--urdf", self.urdf("two_link.urdf"), "--states", states, "--wrenches", wrenches,
                "--gravity", "0,0,0"]
        _, c = self.analyze(*args, "--cutoff", str(fc))
        # away from the edges (0.4 s) each sinusoid comes out scaled by the
        # filter's gain at its frequency and sampling rate; 1e-4 covers the
        # decayed edge transient
        inner = slice(80, -80)
        g1, g40 = zero_lag_gain(1.0, fc, fs_q), zero_lag_gain(40.0, fc, fs_q)
        self.assertLess(g40, 1e-3)
        np.testing.assert_allclose(c["q:joint1"][inner], g1 * slow(tq[inner]), rtol=0,
                                   atol=0.02 * g40 + 1e-4)
        self.assertTrue(np.array_equal(c["q:joint2"], 0 * tq + 0.5))  # a constant is exact
        # tau2 = -(r x F)_z = -dx fy, dx = the tip's x offset from joint2 at the
        # q used; the 40 Hz force ripple filtered at 1 kHz with the same cutoff
        dx = L2 * np.cos(c["q:joint1"] + c["q:joint2"])
        ripple = 20.0 * zero_lag_gain(40.0, fc, fs_w) * L2
        np.testing.assert_allclose(c["tau:joint2"][inner], 50.0 * dx[inner], rtol=0,
                                   atol=ripple + 1e-3)
        # without the filter both ripples are there in full (the checks can fail)
        _, raw = self.analyze(*args, "--no-filter")
        self.assertGreater(np.max(np.abs(raw["q:joint1"] - slow(tq))), 0.019)
        dx = L2 * np.cos(raw["q:joint1"] + raw["q:joint2"])
        self.assertGreater(np.max(np.abs(raw["tau:joint2"] - 50.0 * dx)), 20.0 * L2 * 0.5)

    def test_non_uniform_sampling(self):
        t = np.arange(30) / 100.0
        t[10] += 0.002  # 20% off the median step
        states = self.path("states.csv")
        write_csv(states, [("time", t), ("q:swing", 0.1 * t + 0.5 * t * t)])
        args = ["--urdf", self.pendulum(), "--states", states]
        self.expect_error(args, 1, states, 12, 1, ["time step", "uniform", "--no-filter"])
        # the differences use the actual spacing and are exact for a quadratic
        # (rounding: 1e-16 q / h^2 ~ 1e-13)
        _, c = self.analyze(*args, "--no-filter")
        np.testing.assert_allclose(c["qd:swing"], 0.1 + t, rtol=0, atol=1e-10)
        np.testing.assert_allclose(c["qdd:swing"], 1.0, rtol=0, atol=1e-9)


AUTO = re.compile(r"^jk_analyze: --cutoff auto: (?P<fc>\S+) Hz, the lowest of the positions' "
                  r"residual-analysis cutoffs \(Winter 2009, sec\. 3\.4\.4\.3; noise line fitted "
                  r"over (?P<lo>\S+)\.\.(?P<hi>\S+) Hz\): (?P<cols>.*)$")
AUTO_COLUMN = re.compile(r"^(?P<col>q:\S+) (?P<fc>\S+) Hz \(noise rms (?P<noise>[^;)]+)"
                         r"(?P<unused>; not used: no motion above its noise)?\)$")


class AutoCutoffTest(AnalyzeTest):
    """--cutoff auto: Winter's residual analysis, reported on stderr. Oracles:
    the noise each input was made with, and a run with the reported cutoff."""

    def run_auto(self, *args):
        out = self.path("auto.csv")
        rc, stdout, stderr = self.run_tool(*args, "--cutoff", "auto", "--out", out)
        self.assertEqual(rc, 0, stderr)
        lines = stderr.split("\n")
        self.assertEqual(len(lines), 2, stderr)
        m = AUTO.match(lines[0])
        self.assertIsNotNone(m, stderr)
        cols = {}
        for part in m.group("cols").split(", "):
            c = AUTO_COLUMN.match(part)
            self.assertIsNotNone(c, part)
            cols[c.group("col")] = (float(c.group("fc")), float(c.group("noise")),
                                    c.group("unused") is None)
        with open(out) as f:
            return float(m.group("fc")), (float(m.group("lo")), float(m.group("hi"))), cols, \
                parse_csv(f.read())[1]

    def test_bundled_walking_trial(self):
        # made with 0.2 deg of Gaussian noise on each angle at 100 Hz
        # (scripts/make_walking_trial.py): each column's noise estimate within
        # 15 % of it (test_filter checks the estimator to that on known
        # signals), the chosen cutoff the lowest column's, and at this noise
        # and rate in Winter's 4..8 Hz range for gait kinematics
        args = ["--urdf", self.urdf("leg3.urdf"),
                "--states", os.path.join(SRC, "data", "leg3_walk_states.csv"),
                "--wrenches", os.path.join(SRC, "data", "leg3_walk_wrenches.csv"),
                "--gravity", "0,-9.81,0"]
        fc, fit_range, cols, auto = self.run_auto(*args)
        self.assertEqual(sorted(cols), ["q:ankle_joint", "q:hip_joint", "q:knee_joint"])
        for col, (col_fc, noise, used) in cols.items():
            self.assertAlmostEqual(noise / math.radians(0.2), 1.0, delta=0.15, msg=col)
            self.assertGreaterEqual(col_fc, fc, col)
            self.assertTrue(used, col)
        self.assertEqual(fc, min(c for c, _, _ in cols.values()))
        self.assertTrue(4.0 <= fc <= 8.0, fc)
        self.assertEqual(fit_range, (20.0, 40.0))  # 0.2..0.4 of the 100 Hz sampling
        # the same as the cutoff given by hand (it is printed to 10 digits)
        fixed = self.analyze(*args, "--cutoff", repr(fc))[1]
        for k in fixed:
            np.testing.assert_allclose(auto[k], fixed[k], rtol=1e-6, atol=1e-6, err_msg=k)

    def test_columns_without_motion_are_not_used(self):
        # a column that does not move above its noise says nothing of where
        # the signal ends, and its residual analysis gives the search's floor:
        # the bundled walking trial with the ankle replaced by a constant
        # (a joint that never moves, a root coordinate that is not used), by
        # a straight line, and by pure noise of 0.2 deg (a joint at rest):
        # the ankle is reported but not used, and the cutoff is the lower of
        # the hip's and the knee's, as they are without it. All columns
        # constant: the default 6 Hz, said so.
        with open(os.path.join(SRC, "data", "leg3_walk_states.csv")) as f:
            names, cols = parse_csv(f.read())
        urdf, wrenches = self.urdf("leg3.urdf"), os.path.join(SRC, "data", "leg3_walk_wrenches.csv")
        t = cols["time"]
        rng = np.random.default_rng(7)
        for ankle in (0 * t + 0.1, 0.2 + 0.05 * t, 0.1 + rng.normal(0.0, math.radians(0.2), t.size)):
            states = self.path("still.csv")
            write_csv(states, [(n, ankle if n == "q:ankle_joint" else cols[n])
                               for n in names if n.startswith(("time", "q:"))])
            fc, _, rep, _ = self.run_auto("--urdf", urdf, "--states", states, "--wrenches", wrenches,
                                          "--gravity", "0,-9.81,0")
            self.assertFalse(rep["q:ankle_joint"][2])
            self.assertTrue(rep["q:hip_joint"][2] and rep["q:knee_joint"][2])
            self.assertEqual(fc, min(rep["q:hip_joint"][0], rep["q:knee_joint"][0]))
            self.assertGreater(fc, 4.0)
        states = self.path("all_still.csv")
        write_csv(states, [(n, 0 * t + 0.1) if n.startswith("q:") else (n, t)
                           for n in names if n.startswith(("time", "q:"))])
        out = self.path("still_out.csv")
        rc, _, err = self.run_tool("--urdf", urdf, "--states", states, "--wrenches", wrenches,
                                   "--gravity", "0,-9.81,0", "--cutoff", "auto", "--out", out)
        self.assertEqual(rc, 0, err)
        self.assertIn("--cutoff auto: 6 Hz, the default: no position column moves above its noise", err)

    def test_follows_the_noise(self):
        # a 1 Hz pendulum at 1 kHz: more noise, lower cutoff; the estimate
        # within 15 % of the noise added; noise-free, nothing needs smoothing
        # and the cutoff is high (above 50 Hz: the search ends at 400 Hz).
        # Not with noise far above the signal's loss to a low cutoff (0.03 rad
        # here): the residual then lies flat on the noise floor, and the
        # crossing with the intercept moves by several Hz for a 1 % change
        t = np.arange(3001) / 1000.0
        q = pendulum_motion(t)[0]
        rng = np.random.default_rng(5)
        last = math.inf
        for sigma in (0.0, 0.0003, 0.003):
            states = self.path("states.csv")
            write_csv(states, [("time", t), ("q:swing", q + rng.normal(0.0, sigma, t.size))])
            fc, fit_range, cols, _ = self.run_auto("--urdf", self.pendulum(), "--states", states,
                                                   "--gravity", "0,-9.81,0")
            self.assertEqual(fit_range, (200.0, 400.0))
            self.assertLess(fc, last, sigma)
            last = fc
            if sigma == 0.0:
                self.assertGreater(fc, 50.0)
            else:
                self.assertAlmostEqual(cols["q:swing"][1] / sigma, 1.0, delta=0.15, msg=sigma)

    def test_search_stays_below_the_wrenches_rate(self):
        # states at 1 kHz, a wrench at 100 Hz: the cutoff must suit both
        # (matched filtering), so the search ends at 40 Hz
        t = np.arange(1001) / 1000.0
        tw = np.arange(101) / 100.0
        states, wrenches = self.path("states.csv"), self.path("wrenches.csv")
        write_csv(states, [("time", t), ("q:swing", pendulum_motion(t)[0])])
        write_csv(wrenches, [("time", tw), ("fx:arm", 0 * tw), ("fy:arm", 0 * tw + 1.0),
                             ("fz:arm", 0 * tw)])
        fc, fit_range, _, _ = self.run_auto("--urdf", self.pendulum(), "--states", states,
                                            "--wrenches", wrenches, "--gravity", "0,-9.81,0")
        self.assertEqual(fit_range, (20.0, 40.0))
        self.assertLessEqual(fc, 40.0)

    def test_needs_uniform_sampling_and_filtering(self):
        t = np.arange(30) / 100.0
        t[10] += 0.002
        states = self.path("states.csv")
        write_csv(states, [("time", t), ("q:swing", 0.1 * t)])
        args = ["--urdf", self.pendulum(), "--states", states, "--cutoff", "auto"]
        self.expect_error(args, 1, states, 12, 1, ["time step", "uniform"])
        self.expect_error(args + ["--no-filter"], 2, words=["exclude"])


class WrenchTest(AnalyzeTest):
    """Static poses: tau = -(r x F) . axis (the effort holding the leg against
    the external force), r from the joint to the point of application."""

    def two_link_static(self, q1, q2, n=5):
        t = np.arange(n) / 100.0
        states = self.path("states.csv")
        cols = [("time", t), ("q:joint1", 0 * t + q1), ("q:joint2", 0 * t + q2)]
        for j in ("joint1", "joint2"):
            cols += [("qd:" + j, 0 * t), ("qdd:" + j, 0 * t)]
        write_csv(states, cols)
        return t, states

    def test_force_at_point_and_free_moment(self):
        q1, q2 = 0.7, -1.1
        t, states = self.two_link_static(q1, q2)
        F = np.array([12.0, -30.0, 5.0])
        p = np.array([0.3, 0.55, 0.02])
        mz = 1.25
        tw = np.arange(11) / 200.0
        wrenches = self.path("wrenches.csv")
        cols = [("time", tw)]
        cols += [("%s:link2" % k, 0 * tw + v) for k, v in zip(("fx", "fy", "fz"), F)]
        cols += [("%s:link2" % k, 0 * tw + v) for k, v in zip(("px", "py", "pz"), p)]
        cols += [("mz:link2", 0 * tw + mz), ("mx:link2", 0 * tw + 3.0)]
        write_csv(wrenches, cols)
        _, c = self.analyze("--urdf", self.urdf("two_link.urdf"), "--states", states,
                            "--wrenches", wrenches, "--gravity", "0,0,0", "--no-filter")
        o2 = np.array([L1 * math.cos(q1), L1 * math.sin(q1), 0.0])
        for j, o in (("joint1", np.zeros(3)), ("joint2", o2)):
            expect = -(np.cross(p - o, F)[2] + mz)  # mx acts about x: no z part
            np.testing.assert_allclose(c["tau:" + j], expect, rtol=0, atol=1e-12)

    def test_default_point_is_link_origin(self):
        # link2_tip is welded to link2 at L2: its origin, not link2's, is the default
        q1, q2 = -0.4, 0.9
        t, states = self.two_link_static(q1, q2)
        F = np.array([-7.0, 40.0, 0.0])
        tw = np.arange(3) / 10.0
        wrenches = self.path("wrenches.csv")
        write_csv(wrenches, [("time", tw)] + [("%s:link2_tip" % k, 0 * tw + v)
                                              for k, v in zip(("fx", "fy", "fz"), F)])
        _, c = self.analyze("--urdf", self.urdf("two_link.urdf"), "--states", states,
                            "--wrenches", wrenches, "--gravity", "0,0,0", "--no-filter")
        o2 = np.array([L1 * math.cos(q1), L1 * math.sin(q1), 0.0])
        tip = o2 + L2 * np.array([math.cos(q1 + q2), math.sin(q1 + q2), 0.0])
        np.testing.assert_allclose(c["tau:joint1"], -np.cross(tip, F)[2], rtol=0, atol=1e-12)
        np.testing.assert_allclose(c["tau:joint2"], -np.cross(tip - o2, F)[2], rtol=0, atol=1e-12)

    def test_interpolates_1khz_wrench_at_100hz_states(self):
        q1, q2 = 0.2, 0.3
        ts = 0.0005 + np.arange(100) / 100.0  # between wrench samples
        states = self.path("states.csv")
        cols = [("time", ts), ("q:joint1", 0 * ts + q1), ("q:joint2", 0 * ts + q2)]
        for j in ("joint1", "joint2"):
            cols += [("qd:" + j, 0 * ts), ("qdd:" + j, 0 * ts)]
        write_csv(states, cols)
        tw = np.arange(1001) / 1000.0
        fy = 100.0 * np.sin(2 * math.pi * 3.0 * tw)
        wrenches = self.path("wrenches.csv")
        write_csv(wrenches, [("time", tw), ("fx:link2_tip", 0 * tw), ("fy:link2_tip", fy),
                             ("fz:link2_tip", 0 * tw)])
        _, c = self.analyze("--urdf", self.urdf("two_link.urdf"), "--states", states,
                            "--wrenches", wrenches, "--gravity", "0,0,0", "--no-filter")
        tip_x = L1 * math.cos(q1) + L2 * math.cos(q1 + q2)
        fy_at = np.interp(ts, tw, fy)
        np.testing.assert_allclose(c["tau:joint1"], -tip_x * fy_at, rtol=0, atol=1e-11)
        # and close to the true force: linear interpolation error <= h^2/8 |F''|
        bound = (1e-3) ** 2 / 8 * 100.0 * (2 * math.pi * 3.0) ** 2
        true = 100.0 * np.sin(2 * math.pi * 3.0 * ts)
        self.assertLess(np.max(np.abs(fy_at - true)), bound)
        # state times beyond the wrench range are refused, not extrapolated
        ts_late = np.arange(102) / 100.0  # 1.01 s > 1.0 s
        cols[0] = ("time", ts_late)
        cols = [(n, v if n == "time" else np.resize(v, 102)) for n, v in cols]
        write_csv(states, cols)
        self.expect_error(["--urdf", self.urdf("two_link.urdf"), "--states", states,
                           "--wrenches", wrenches, "--no-filter"], 1, states, 103, None,
                          ["1.01", "outside", wrenches, "extrapolated"])


class WeldedWrenchTest(AnalyzeTest):
    def test_wrench_on_link_fixed_to_world_warns_and_is_ignored(self):
        # "base" is two_link's root, welded to the world: its wrench goes
        # straight to the ground and loads no joint
        t = np.arange(20) / 100.0
        states = self.path("states.csv")
        write_csv(states, [("time", t), ("q:joint1", 0.3 + 0 * t), ("q:joint2", 0.5 + 0.1 * t)])
        link2 = [("fx:link2", 3 + t), ("fy:link2", -20 + t), ("fz:link2", 0 * t)]
        base = [("fx:base", 100 + t), ("fy:base", -500 + t), ("fz:base", 7 + 0 * t),
                ("mz:base", 40 + 0 * t)]
        with_base, without = self.path("with_base.csv"), self.path("without.csv")
        write_csv(with_base, [("time", t)] + base[:2] + link2 + base[2:])
        write_csv(without, [("time", t)] + link2)
        outputs = []
        for wrenches in (with_base, without):
            out = self.path("out.csv")
            rc, stdout, stderr = self.run_tool("--urdf", self.urdf("two_link.urdf"), "--states",
                                               states, "--wrenches", wrenches, "--out", out,
                                               "--gravity", "0,-9.81,0")
            self.assertEqual((rc, stdout), (0, ""), stderr)
            with open(out) as f:
                outputs.append(f.read())
            if wrenches == with_base:
                lines = stderr.split("\n")
                self.assertEqual(len(lines), 2, "not one warning line: %r" % stderr)
                for w in (WARNING, with_base + ":1:2:", "link 'base'", "loads no joint",
                          "ignored"):
                    self.assertIn(w, lines[0])
            else:
                self.assertEqual(stderr, "")
        self.assertEqual(outputs[0], outputs[1])
        # the check can fail: the same force on link2 changes the output
        write_csv(with_base, [("time", t)] + link2 + [(n.replace("base", "link2_tip"), v)
                                                      for n, v in base[:3]])
        rc, stdout, stderr = self.run_tool("--urdf", self.urdf("two_link.urdf"), "--states",
                                           states, "--wrenches", with_base,
                                           "--gravity", "0,-9.81,0")
        self.assertEqual((rc, stderr), (0, ""))
        self.assertNotEqual(stdout, outputs[1])


# gripper_mimic.urdf's followers, composed down to the independent master:
# knuckle = 12.5 q + 0.1; tip = 0.8 knuckle - 0.05 = 10 q + 0.03; right = q
GRIPPER_FOLLOWERS = {"knuckle_joint": ("left_finger_joint", 12.5, 0.1),
                     "tip_joint": ("left_finger_joint", 10.0, 0.03),
                     "right_finger_joint": ("left_finger_joint", 1.0, 0.0)}
GRIPPER_INDEPENDENT = ["shoulder", "elbow", "wrist", "left_finger_joint"]

# three links in a row; {joint2} is either a follower of joint1 with
# multiplier 0 (rigid at the offset) or the same joint welded at that angle
THREE_LINK = """<robot name="three_link">
  <link name="base"/>
  <link name="link1"><inertial><origin xyz="0.05 0.2 0.03"/><mass value="1.5"/>
    <inertia ixx="0.02" iyy="0.015" izz="0.01" ixy="0.002" ixz="-0.001" iyz="0.003"/>
  </inertial></link>
  <link name="link2"><inertial><origin xyz="0.1 0.02 -0.04"/><mass value="0.8"/>
    <inertia ixx="0.004" iyy="0.006" izz="0.005" ixy="0.0005" ixz="0.0002" iyz="-0.0004"/>
  </inertial></link>
  <link name="link3"><inertial><origin xyz="0.02 0.05 0.1"/><mass value="0.4"/>
    <inertia ixx="0.002" iyy="0.001" izz="0.0015" ixy="0" ixz="0.0001" iyz="0"/>
  </inertial></link>
  <joint name="joint1" type="revolute"><parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.1"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/></joint>
  {joint2}
  <joint name="joint3" type="revolute"><parent link="link2"/><child link="link3"/>
    <origin xyz="0.25 0.03 0" rpy="0.2 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/></joint>
</robot>
"""
THETA, PITCH0 = 0.7, 0.3  # joint2's mimic offset, and its origin's own pitch
JOINT2_MIMIC = """<joint name="joint2" type="revolute"><parent link="link1"/>
    <child link="link2"/><origin xyz="0.05 0.3 0" rpy="0 {p} 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
    <mimic joint="joint1" multiplier="0" offset="{theta}"/></joint>""".format(p=PITCH0,
                                                                             theta=THETA)
# origin rotation Ry(PITCH0) then the joint's Ry(THETA) about its y axis
JOINT2_WELDED = """<joint name="joint2" type="fixed"><parent link="link1"/>
    <child link="link2"/><origin xyz="0.05 0.3 0" rpy="0 {p} 0"/></joint>""".format(
    p=PITCH0 + THETA)


def smooth_motion(t, a, w, phase, mean):
    """q, qd, qdd of mean + a sin(w t + phase)."""
    s, c = np.sin(w * t + phase), np.cos(w * t + phase)
    return mean + a * s, a * w * c, -a * w * w * s


class MimicTest(AnalyzeTest):
    """URDF <mimic>: followers computed from their masters, masters' efforts
    folded by virtual work."""

    def gripper_states(self, path, followers=(), n=41, order=("q",)):
        """Exact q, qd, qdd of the independent joints; q (or `order`) columns
        of the listed followers computed from the master here. Returns
        {joint: (q, qd, qdd)} for every joint."""
        t = np.arange(n) / 100.0
        motion = {"shoulder": smooth_motion(t, 0.6, 2.0, 0.1, 0.2),
                  "elbow": smooth_motion(t, 0.8, 3.0, 1.0, -0.4),
                  "wrist": smooth_motion(t, 1.5, 1.5, -0.5, 0.0),
                  "left_finger_joint": smooth_motion(t, 0.015, 4.0, 0.3, 0.02)}
        for f, (master, mult, offset) in GRIPPER_FOLLOWERS.items():
            mq, mqd, mqdd = motion[master]
            motion[f] = (mult * mq + offset, mult * mqd, mult * mqdd)
        cols = [("time", t)]
        for j in GRIPPER_INDEPENDENT:
            cols += [(p + ":" + j, x) for p, x in zip(("q", "qd", "qdd"), motion[j])]
        for f in followers:
            cols += [(p + ":" + f, x) for p, x in zip(("q", "qd", "qdd"), motion[f]) if p in order]
        write_csv(path, cols)
        return t, motion

    def run_ok(self, *args):
        """Success; stderr only the model's warnings (via UrdfOptions::warn).
        Returns the output file's text and stderr."""
        out = self.path("out.csv")
        rc, stdout, stderr = self.run_tool(*args, "--out", out)
        self.assertEqual((rc, stdout), (0, ""), stderr)
        for line in stderr.split("\n")[:-1]:
            self.assertTrue(line.startswith(WARNING), line)
        with open(out) as f:
            return f.read(), stderr

    def test_followers_optional_and_computed_from_master(self):
        gripper = os.path.join(SRC, "test", "urdf", "gripper_mimic.urdf")
        bare, full = self.path("bare.csv"), self.path("full.csv")
        _, motion = self.gripper_states(bare)
        self.gripper_states(full, followers=GRIPPER_FOLLOWERS)
        out_bare, stderr = self.run_ok("--urdf", gripper, "--states", bare, "--no-filter")
        out_full, _ = self.run_ok("--urdf", gripper, "--states", full, "--no-filter")
        self.assertEqual(out_bare, out_full)
        # the adapter's warnings come through jk_analyze's own prefix
        self.assertIn(WARNING, stderr)
        self.assertIn("tool_joint", stderr)
        self.assertNotIn("joint_kinetics: warning", stderr)
        names, c = parse_csv(out_bare)
        joints = [n[4:] for n in names if n.startswith("tau:")]
        self.assertEqual(sorted(joints), sorted(GRIPPER_INDEPENDENT + list(GRIPPER_FOLLOWERS)))
        self.assertEqual(names, ["time"] + ["%s:%s" % (p, j) for p in
                                            ("tau", "power", "q", "qd", "qdd") for j in joints])
        # followers from the master as used, by the multiplier and offset
        # (1e-12: the model composes tip's 0.8 * 12.5 and 0.8 * 0.1 - 0.05 in
        # doubles, a few ulp from 10 and 0.03, times |q| <= 0.04)
        for f, (master, mult, offset) in GRIPPER_FOLLOWERS.items():
            np.testing.assert_allclose(c["q:" + f], mult * c["q:" + master] + offset,
                                       rtol=0, atol=1e-12)
            np.testing.assert_allclose(c["qd:" + f], mult * c["qd:" + master], rtol=0, atol=1e-12)
            np.testing.assert_allclose(c["qdd:" + f], mult * c["qdd:" + master],
                                       rtol=0, atol=1e-12)
        for j in GRIPPER_INDEPENDENT:  # given and unfiltered: exact round trip
            self.assertTrue(np.array_equal(c["q:" + j], motion[j][0]), j)
        for j in joints:
            np.testing.assert_allclose(c["power:" + j], c["tau:" + j] * c["qd:" + j],
                                       rtol=1e-15, atol=1e-15)

        # the fold, by virtual work over the plain tree: the same URDF without
        # <mimic> (every joint independent, given the same values) gives each
        # joint's own effort; the master's folded effort is its own plus
        # multiplier * each follower's, a follower's is its own. Tolerance:
        # the followers' values given here differ from jk_analyze's by an ulp
        # (tip's composed multiplier), efforts are <= ~10 N m.
        with open(gripper) as f:
            tree_urdf = re.sub(r"<mimic[^>]*/>", "", f.read())
        self.assertNotIn("<mimic joint", tree_urdf)
        tree = self.path("tree.urdf")
        with open(tree, "w") as f:
            f.write(tree_urdf)
        self.gripper_states(full, followers=GRIPPER_FOLLOWERS, order=("q", "qd", "qdd"))
        _, plain = parse_csv(self.run_ok("--urdf", tree, "--states", full, "--no-filter")[0])
        scale = max(np.max(np.abs(plain["tau:" + j])) for j in joints)
        folded = plain["tau:left_finger_joint"].copy()
        for f, (master, mult, _) in GRIPPER_FOLLOWERS.items():
            folded += mult * plain["tau:" + f]
            np.testing.assert_allclose(c["tau:" + f], plain["tau:" + f], rtol=0,
                                       atol=1e-12 * scale)
        np.testing.assert_allclose(c["tau:left_finger_joint"], folded, rtol=0, atol=1e-12 * scale)
        # the check can fail: the folded effort is not the tree's own
        self.assertGreater(np.max(np.abs(folded - plain["tau:left_finger_joint"])), 1e-3)
        for j in ("shoulder", "elbow", "wrist"):
            np.testing.assert_allclose(c["tau:" + j], plain["tau:" + j], rtol=0,
                                       atol=1e-12 * scale)

    def test_multiplier_zero_equals_welded_joint(self):
        # joint2 follows joint1 with multiplier 0: rigid at THETA about its y
        # axis, the same model as joint2 fixed with its origin pitched by THETA
        mimic, welded = self.path("mimic.urdf"), self.path("welded.urdf")
        for path, joint2 in ((mimic, JOINT2_MIMIC), (welded, JOINT2_WELDED)):
            with open(path, "w") as f:
                f.write(THREE_LINK.replace("{joint2}", joint2))
        t = np.arange(41) / 100.0
        q1, qd1, qdd1 = smooth_motion(t, 0.9, 2.5, 0.2, 0.3)
        q3, qd3, qdd3 = smooth_motion(t, 1.2, 3.5, -0.7, -0.2)
        states = self.path("states.csv")
        write_csv(states, [("time", t), ("q:joint1", q1), ("qd:joint1", qd1),
                           ("qdd:joint1", qdd1), ("q:joint3", q3), ("qd:joint3", qd3),
                           ("qdd:joint3", qdd3)])
        _, cm = parse_csv(self.run_ok("--urdf", mimic, "--states", states, "--no-filter")[0])
        _, cw = parse_csv(self.run_ok("--urdf", welded, "--states", states, "--no-filter")[0])
        self.assertTrue(np.array_equal(cm["q:joint2"], 0 * t + THETA))
        self.assertTrue(np.array_equal(cm["qd:joint2"], 0 * t))
        self.assertTrue(np.array_equal(cm["qdd:joint2"], 0 * t))
        self.assertNotIn("tau:joint2", cw)
        # same double-precision recursions in a different order (a joint
        # rotation vs a welded origin): 1e-9 relative to the largest effort
        for j in ("joint1", "joint3"):
            scale = np.max(np.abs(cw["tau:" + j]))
            self.assertGreater(scale, 0.1, j)  # gravity and inertia load both
            np.testing.assert_allclose(cm["tau:" + j], cw["tau:" + j], rtol=1e-9,
                                       atol=1e-9 * scale, err_msg=j)
        # the check can fail: joint2 left at 0 (its offset not applied) is
        # another model
        with open(welded, "w") as f:
            f.write(THREE_LINK.replace("{joint2}", JOINT2_WELDED.replace(
                'rpy="0 %r 0"' % (PITCH0 + THETA), 'rpy="0 %r 0"' % PITCH0)))
        _, c0 = parse_csv(self.run_ok("--urdf", welded, "--states", states, "--no-filter")[0])
        self.assertGreater(np.max(np.abs(c0["tau:joint1"] - cm["tau:joint1"])), 1e-3)

    def test_inconsistent_follower_is_an_error(self):
        gripper = os.path.join(SRC, "test", "urdf", "gripper_mimic.urdf")
        states = self.path("states.csv")
        _, motion = self.gripper_states(states, followers=["tip_joint"])
        with open(states) as f:
            lines = f.read().split("\n")
        header = lines[0].split(",")
        col = header.index("q:tip_joint")
        row = 5  # data row 5 is line 7
        cells = lines[row + 2 - 1].split(",")
        cells[col] = repr(float(cells[col]) + 1e-3)
        lines[row + 1] = ",".join(cells)
        with open(states, "w") as f:
            f.write("\n".join(lines))
        expected = 10.0 * motion["left_finger_joint"][0][row] + 0.03
        msg = self.expect_error(["--urdf", gripper, "--states", states, "--no-filter"], 1,
                                states, row + 2, col + 1,
                                ["q:tip_joint", "'tip_joint'", "'left_finger_joint'",
                                 "given %.10g" % (expected + 1e-3), "expected %.10g" % expected,
                                 "--mimic-tolerance"], warnings=True)
        self.assertNotIn("warning", msg)
        # the independent joints' columns stay required
        write_csv(states, [("time", np.arange(5) / 100.0)] +
                  [("q:" + j, np.zeros(5)) for j in GRIPPER_INDEPENDENT[:-1]])
        self.expect_error(["--urdf", gripper, "--states", states], 1, states, 1, None,
                          ["missing column", "q:left_finger_joint"], warnings=True)

    def test_follower_derivative_needs_the_masters(self):
        gripper = os.path.join(SRC, "test", "urdf", "gripper_mimic.urdf")
        states = self.path("states.csv")
        t = np.arange(10) / 100.0
        cols = [("time", t)] + [("q:" + j, 0.01 + 0 * t) for j in GRIPPER_INDEPENDENT]
        write_csv(states, cols + [("qd:knuckle_joint", 0 * t)])
        self.expect_error(["--urdf", gripper, "--states", states, "--no-filter"], 1, states, 1,
                          len(cols) + 1, ["qd:left_finger_joint", "knuckle_joint"],
                          warnings=True)

    def test_mimic_tolerance(self):
        # knuckle_joint 5e-5 rad off its master's value at every sample: a
        # rounded published follower, inside the default 1e-4, outside 1e-5
        gripper = os.path.join(SRC, "test", "urdf", "gripper_mimic.urdf")
        exact, off = self.path("exact.csv"), self.path("off.csv")
        _, motion = self.gripper_states(exact)
        t = np.arange(41) / 100.0
        q = motion["knuckle_joint"][0]
        with open(exact) as f:
            lines = f.read().rstrip("\n").split("\n")
        with open(off, "w") as f:
            f.write(lines[0] + ",q:knuckle_joint\n")
            for r in range(len(t)):
                f.write(lines[r + 1] + "," + repr(float(q[r] + 5e-5)) + "\n")
        base = ["--urdf", gripper, "--no-filter"]
        out_exact, _ = self.run_ok(*base, "--states", exact)
        out_off, _ = self.run_ok(*base, "--states", off)
        self.assertEqual(out_off, out_exact)  # the given follower is not used
        self.run_ok(*base, "--states", off, "--mimic-tolerance", "1e-4")
        self.expect_error(base + ["--states", off, "--mimic-tolerance", "1e-5"], 1, off, 2,
                          len(lines[0].split(",")) + 1,
                          ["knuckle_joint", "left_finger_joint", "1e-05"], warnings=True)
        for bad in ("-1", "x"):
            self.expect_error(base + ["--states", off, "--mimic-tolerance", bad], 2,
                              words=["--mimic-tolerance"])


# a link whose inertia is not positive semi-definite (principal moments
# 0.6, -0.4, 0.1 kg m^2)
BAD_INERTIA = """<robot name="bad_inertia">
  <link name="base"/>
  <link name="lever"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>
    <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0.5" ixz="0" iyz="0"/></inertial></link>
  <joint name="pivot" type="continuous"><parent link="base"/><child link="lever"/>
    <axis xyz="0 0 1"/></joint>
</robot>
"""


class RepairInertiaTest(AnalyzeTest):
    def test_repair_inertia(self):
        model = self.path("bad_inertia.urdf")
        with open(model, "w") as f:
            f.write(BAD_INERTIA)
        t = np.arange(10) / 100.0
        states = self.path("states.csv")
        write_csv(states, [("time", t), ("q:pivot", t), ("qd:pivot", 1 + 0 * t),
                           ("qdd:pivot", 2 + 0 * t)])
        args = ["--urdf", model, "--states", states, "--no-filter", "--gravity", "0,0,0"]
        self.expect_error(args, 1, words=["lever", "positive semi-definite", "--repair-inertia"])
        out = self.path("out.csv")
        rc, stdout, stderr = self.run_tool(*args, "--repair-inertia", "--out", out)
        self.assertEqual((rc, stdout), (0, ""), stderr)
        lines = stderr.split("\n")
        self.assertEqual(len(lines), 2, stderr)
        for w in (WARNING, "lever", "repaired"):
            self.assertIn(w, lines[0])
        # repaired: izz becomes the mean principal moment (0.6 - 0.4 + 0.1)/3,
        # plus m r^2 about the pivot; no gravity, so tau = I qdd
        with open(out) as f:
            _, c = parse_csv(f.read())
        np.testing.assert_allclose(c["tau:pivot"], (0.1 + 1 * 0.2 ** 2) * 2.0, rtol=1e-12)


class LocaleTest(AnalyzeTest):
    def test_output_independent_of_locale(self):
        # a decimal-comma locale would change strtod and printf's %g only if
        # jk_analyze called setlocale: it must not
        locale = "de_DE.UTF-8"
        env = dict(os.environ, LC_ALL=locale)
        p = subprocess.run(["/usr/bin/printf", "%.1f", "1.5"], capture_output=True, text=True,
                           env=env)
        self.assertEqual(p.stdout, "1,5", "locale %s is missing (scripts/deps.sh generates it): "
                         "the test would prove nothing" % locale)
        data = os.path.join(SRC, "data")
        args = ["--urdf", self.urdf("leg3.urdf"),
                "--states", os.path.join(data, "leg3_trial_states.csv"),
                "--wrenches", os.path.join(data, "leg3_trial_wrenches.csv"),
                "--gravity", "0,-9.81,0", "--cutoff", "6.5"]
        outputs = []
        for lc in ("C", locale):
            rc, stdout, stderr = self.run_tool(*args, env=dict(os.environ, LC_ALL=lc))
            self.assertEqual((rc, stderr), (0, ""), lc)
            outputs.append(stdout)
        self.assertGreater(len(outputs[0].split("\n")), 50)  # 88 samples
        self.assertIn(".", outputs[0].split("\n")[1])
        self.assertEqual(outputs[1], outputs[0])


class BadInputTest(AnalyzeTest):
    def setUp(self):
        super().setUp()
        self.model = self.urdf("two_link.urdf")
        self.t = np.arange(20) / 100.0
        self.states = self.path("states.csv")
        write_csv(self.states, [("time", self.t), ("q:joint1", 0.1 * self.t),
                                ("q:joint2", 0.2 * self.t)])
        self.wrenches = self.path("wrenches.csv")
        write_csv(self.wrenches, [("time", self.t), ("fx:link2", self.t), ("fy:link2", self.t),
                                  ("fz:link2", self.t)])

    def args(self, states=None, wrenches=None, *more):
        a = ["--urdf", self.model, "--states", states or self.states]
        if wrenches:
            a += ["--wrenches", wrenches]
        return a + list(more)

    def edit(self, path, line, new):
        """Replaces line `line` (1-based) of a CSV file."""
        with open(path) as f:
            lines = f.read().split("\n")
        lines[line - 1] = new
        with open(path, "w") as f:
            f.write("\n".join(lines))

    def cell(self, path, line, col, text):
        with open(path) as f:
            cells = f.read().split("\n")[line - 1].split(",")
        cells[col - 1] = text
        self.edit(path, line, ",".join(cells))

    def test_nul_byte(self):
        # fuzz_csv found a number cell "0<NUL>junk" read as 0 (strtod stops at
        # the NUL): a NUL is refused where it is, in a cell and in a name
        self.edit(self.states, 4, "0.03,0\0junk,0.006")
        self.expect_error(self.args(), 1, self.states, 4, 2, ["NUL byte"])
        self.edit(self.states, 4, "0.03,0.003,0.006")
        self.edit(self.states, 1, "time,q:joint1\0x,q:joint2")
        self.expect_error(self.args(), 1, self.states, 1, 2, ["NUL byte"])

    def test_unknown_joint_column(self):
        self.edit(self.states, 1, "time,q:joint1,q:elbow")
        self.expect_error(self.args(), 1, self.states, 1, 3, ["q:elbow", "unknown joint 'elbow'"])

    def test_fixed_joint_column(self):
        self.edit(self.states, 1, "time,q:joint1,q:link2_tip_joint")
        self.expect_error(self.args(), 1, self.states, 1, 3, ["link2_tip_joint"])

    def test_unknown_column_prefix(self):
        self.edit(self.states, 1, "time,q:joint1,angle:joint2")
        self.expect_error(self.args(), 1, self.states, 1, 3, ["angle:joint2", "unknown column"])

    def test_missing_joint_column(self):
        write_csv(self.states, [("time", self.t), ("q:joint1", self.t)])
        self.expect_error(self.args(), 1, self.states, 1, None, ["missing column", "q:joint2"])

    def test_missing_time_column(self):
        write_csv(self.states, [("q:joint1", self.t), ("q:joint2", self.t)])
        self.expect_error(self.args(), 1, self.states, 1, None, ["missing column", "time"])

    def test_duplicate_column(self):
        self.edit(self.states, 1, "time,q:joint1,q:joint1")
        self.expect_error(self.args(), 1, self.states, 1, 3, ["duplicate"])

    def test_bad_cells(self):
        for text, word in (("abc", "not a number"), ("", "empty cell"), ("1.5x", "not a number"),
                           ("nan", "non-finite"), ("-inf", "non-finite"),
                           ("1e999", "non-finite"), ('"0.5"', "quoted cells"),
                           ('0.5"', "quoted cells")):
            with self.subTest(cell=text):
                write_csv(self.states, [("time", self.t), ("q:joint1", 0.1 * self.t),
                                        ("q:joint2", 0.2 * self.t)])
                self.cell(self.states, 5, 3, text)
                self.expect_error(self.args(), 1, self.states, 5, 3, [word, '"q:joint2"'])

    def test_bad_rows_of_a_long_file_first_reported(self):
        # 60000 rows are parsed in ranges of 20000 or more on every core
        # (csv.cpp): the error reported is the first in the file whichever
        # range finds one, and a late one alone is found with its own line
        n = 60000
        t = np.arange(n) / 1000.0
        for late, early in ((59990, None), (59990, 30), (40002, 20001), (45000, 44999)):
            with self.subTest(late=late, early=early):
                write_csv(self.states, [("time", t), ("q:joint1", 0.1 * t), ("q:joint2", 0.2 * t)])
                with open(self.states) as f:
                    lines = f.read().split("\n")
                lines[late - 1] = "0.5,0.1"  # ragged
                if early:
                    cells = lines[early - 1].split(",")
                    cells[2] = "x"
                    lines[early - 1] = ",".join(cells)
                with open(self.states, "w") as f:
                    f.write("\n".join(lines))
                if early:
                    self.expect_error(self.args(), 1, self.states, early, 3, ["not a number"])
                else:
                    self.expect_error(self.args(), 1, self.states, late, None, ["2 cells"])

    def test_overflow_of_a_long_trial_first_reported(self):
        # the samples' dynamics run in ranges of 20000 or more on every core
        # (jk_analyze.cpp): an effort that overflows is reported at its line,
        # the first in the file whichever range meets it
        n = 60000
        t = np.arange(n) / 1000.0
        for lines in ((50000,), (100, 50000), (40000, 50000)):
            with self.subTest(lines=lines):
                qd = np.zeros(n)
                for line in lines:
                    qd[line - 2] = 1e200  # finite, but the velocity terms are not
                write_csv(self.states, [("time", t), ("q:joint1", 0 * t), ("q:joint2", 0 * t),
                                        ("qd:joint1", qd), ("qd:joint2", 0 * t),
                                        ("qdd:joint1", 0 * t), ("qdd:joint2", 0 * t)])
                self.expect_error(self.args(None, None, "--gravity", "0,-9.81,0"), 1, self.states,
                                  lines[0], None, ["overflows"])

    def test_ragged_row(self):
        self.edit(self.states, 7, "0.05,0.1")
        self.expect_error(self.args(), 1, self.states, 7, None, ["2 cells", "3"])

    def test_empty_line_inside(self):
        self.edit(self.states, 7, "")
        self.expect_error(self.args(), 1, self.states, 7, None, ["empty line"])

    def test_non_monotonic_time(self):
        self.cell(self.states, 9, 1, "0.01")
        self.expect_error(self.args(), 1, self.states, 9, 1, ["increase"])
        self.expect_error(self.args(None, None, "--no-filter"), 1, self.states, 9, 1, ["increase"])

    def test_too_few_rows_to_differentiate(self):
        write_csv(self.states, [("time", self.t[:2]), ("q:joint1", self.t[:2]),
                                ("q:joint2", self.t[:2])])
        self.expect_error(self.args(), 1, self.states, None, None, ["at least 3"])

    def test_cutoff_above_nyquist(self):
        self.expect_error(self.args(None, None, "--cutoff", "60"), 1, self.states, None, None,
                          ["Nyquist"])

    def test_wrench_unknown_link(self):
        self.edit(self.wrenches, 1, "time,fx:link2,fy:link2,fz:hand")
        self.expect_error(self.args(None, self.wrenches), 1, self.wrenches, 1, 4,
                          ["unknown link 'hand'"])

    def test_wrench_missing_force_component(self):
        write_csv(self.wrenches, [("time", self.t), ("fx:link2", self.t), ("fz:link2", self.t)])
        self.expect_error(self.args(None, self.wrenches), 1, self.wrenches, 1, None,
                          ["missing column", "fy:link2"])

    def test_wrench_partial_point(self):
        write_csv(self.wrenches, [("time", self.t), ("fx:link2", self.t), ("fy:link2", self.t),
                                  ("fz:link2", self.t), ("px:link2", self.t)])
        self.expect_error(self.args(None, self.wrenches), 1, self.wrenches, 1, None,
                          ["missing column", "py:link2"])

    def test_wrench_bad_cell_and_time(self):
        self.cell(self.wrenches, 4, 2, "NaN")
        self.expect_error(self.args(None, self.wrenches), 1, self.wrenches, 4, 2, ["non-finite"])
        self.cell(self.wrenches, 4, 2, "0")
        self.cell(self.wrenches, 6, 1, "0.0")
        self.expect_error(self.args(None, self.wrenches), 1, self.wrenches, 6, 1, ["increase"])

    def test_missing_and_empty_files(self):
        missing = self.path("nope.csv")
        self.expect_error(self.args(missing), 1, words=[missing, "cannot open"])
        empty = self.path("empty.csv")
        open(empty, "w").close()
        self.expect_error(self.args(empty), 1, empty, 1, None, ["empty file"])

    def test_bad_urdf(self):
        bad = self.path("bad.urdf")
        with open(bad, "w") as f:
            f.write("<robot name='x'><link name='a'/><joint name='j' type='continuous'>"
                    "<parent link='ghost'/><child link='a'/></joint></robot>")
        self.model = bad
        msg = self.expect_error(self.args(), 1)
        self.assertIn(bad, msg)
        self.assertIn("ghost", msg)

    def test_multi_dof_joint_inside_the_tree_rejected(self):
        # a planar or floating root joint is a moving base
        # (test_jk_analyze_base.py); anywhere else it is refused
        inertial = ("<inertial><mass value='1'/>"
                    "<inertia ixx='1' iyy='1' izz='1' ixy='0' ixz='0' iyz='0'/></inertial>")
        planar = self.path("planar.urdf")
        with open(planar, "w") as f:
            f.write("<robot name='p'><link name='a'/><link name='b'>" + inertial + "</link>"
                    "<link name='c'>" + inertial + "</link>"
                    "<joint name='hinge' type='continuous'><parent link='a'/><child link='b'/>"
                    "</joint><joint name='slide' type='planar'><parent link='b'/>"
                    "<child link='c'/><axis xyz='0 0 1'/></joint></robot>")
        self.model = planar
        self.expect_error(self.args(), 1, words=["slide", "planar inside the tree"])

    def test_ten_megabyte_line(self):
        # a cell and a column name of 10 MB: the one error line stays short,
        # with the start and end of what it quotes and its length
        self.edit(self.states, 5, "0.03," + "1" * 10_000_000 + ",0.006")
        msg = self.expect_error(self.args(), 1, self.states, 5, 2, ["non-finite", "(10000002 characters)"])
        self.assertLess(len(msg), 400, msg)
        self.edit(self.states, 5, "0.03,0.003,0.006")
        self.edit(self.states, 1, "time,q:joint1,q:" + "j" * 10_000_000)
        msg = self.expect_error(self.args(), 1, None, None, None, ["characters)"])
        self.assertLess(len(msg), 400, msg)

    def test_existing_output_kept_on_error(self):
        out = self.path("bad_out.csv")
        with open(out, "w") as f:
            f.write("previous result\n")
        self.edit(self.states, 1, "time,q:joint1,q:elbow")
        code, _, _ = self.run_tool(*self.args(), "--out", out)
        self.assertEqual(code, 1)
        with open(out) as f:
            self.assertEqual(f.read(), "previous result\n")
        self.assertEqual(sorted(os.listdir(self.dir)), ["bad_out.csv", "states.csv",
                                                        "wrenches.csv"])

    def test_bad_options(self):
        cases = [
            (["--states", self.states], "--urdf is required"),
            (["--urdf", self.model], "--states is required"),
            (self.args(None, None, "--frobnicate"), "unknown option --frobnicate"),
            (self.args(None, None, "--cutoff"), "needs a value"),
            (self.args(None, None, "--cutoff", "fast"), "not a finite number"),
            (self.args(None, None, "--cutoff", "-3"), "> 0"),
            (self.args(None, None, "--cutoff", "6", "--no-filter"), "exclude"),
            (self.args(None, None, "--gravity", "0,-9.81"), "3 comma-separated"),
            (self.args(None, None, "--gravity", "0,nan,0"), "not a finite number"),
            (self.args(None, None, "--states", self.states), "given twice"),
            (self.args(None, None, "stray"), "unexpected argument"),
        ]
        for args, words in cases:
            with self.subTest(args=args):
                self.expect_error(args, 2, words=[words])


class _Recorder(unittest.TextTestResult):
    """Keeps every test's outcome for the JUnit file."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.outcomes = []

    def addSuccess(self, test):
        super().addSuccess(test)
        self.outcomes.append((test.id(), None))

    def addFailure(self, test, err):
        super().addFailure(test, err)
        self.outcomes.append((test.id(), self.failures[-1][1]))

    def addError(self, test, err):
        super().addError(test, err)
        self.outcomes.append((test.id(), self.errors[-1][1]))


def write_junit(path, outcomes):
    import xml.etree.ElementTree as ET
    suite = ET.Element("testsuite", name="test_jk_analyze", tests=str(len(outcomes)),
                       failures=str(sum(1 for _, e in outcomes if e)))
    for name, err in outcomes:
        cls, _, meth = name.rpartition(".")
        case = ET.SubElement(suite, "testcase", classname=cls, name=meth)
        if err:
            ET.SubElement(case, "failure", message="failed").text = err
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    ET.ElementTree(suite).write(path, encoding="utf-8", xml_declaration=True)


def main(module=__name__):
    """Runs the tests of `module` (another test file may pass its own)."""
    global EXE, SRC
    args = sys.argv[1:]
    junit = None
    if "--junit" in args:
        k = args.index("--junit")
        junit = args[k + 1]
        del args[k:k + 2]
    if len(args) < 2:
        print(__doc__)
        return 2
    EXE, SRC = os.path.abspath(args[0]), os.path.abspath(args[1])
    suite = unittest.defaultTestLoader.loadTestsFromModule(sys.modules[module])
    result = unittest.TextTestRunner(verbosity=2, resultclass=_Recorder).run(suite)
    if junit:
        write_junit(junit, result.outcomes)
    failed = len(result.failures) + len(result.errors)
    print("%d passed, %d failed" % (result.testsRun - failed, failed))
    return 0 if failed == 0 and result.testsRun > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
