#!/usr/bin/python3
"""End-to-end tests of jk_analyze against DESIGN.md's "jk_analyze CSV contract".

Usage: /usr/bin/python3 test/test_jk_analyze.py PATH/TO/jk_analyze SOURCE_DIR [--junit OUT.xml]

Oracles are closed forms computed here, never jk_analyze itself: a single
pendulum's equation of motion, the moment of a static force about each joint
from planar forward kinematics, numpy's linear interpolation, and the
Butterworth magnitude response. Prints "N passed, N failed" last and exits
non-zero on any failure.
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

    def run_tool(self, *args):
        p = subprocess.run([EXE] + [str(a) for a in args], capture_output=True, text=True,
                           timeout=60)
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

    def expect_error(self, args, rc, file=None, line=None, col=None, words=()):
        """Runs a failing case: exit status, ONE stderr line with the location,
        and neither the --out file nor any temporary beside it left behind."""
        out = self.path("bad_out.csv")
        before = sorted(os.listdir(self.dir))
        code, stdout, stderr = self.run_tool(*args, "--out", out)
        self.assertEqual(code, rc, stderr)
        self.assertEqual(stdout, "")
        lines = stderr.split("\n")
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
        args = ["--urdf", self.pendulum(), "--states", states]
        rc, stdout, stderr = self.run_tool(*args)
        self.assertEqual((rc, stderr), (0, ""))
        self.analyze(*args)
        with open(self.path("out.csv")) as f:
            self.assertEqual(stdout, f.read())

    def test_help_documents_default_cutoff(self):
        rc, stdout, _ = self.run_tool("--help")
        self.assertEqual(rc, 0)
        self.assertIn("Default 6 Hz", stdout)
        self.assertIn("1-dof", stdout)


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
                           ("1e999", "non-finite")):
            with self.subTest(cell=text):
                write_csv(self.states, [("time", self.t), ("q:joint1", 0.1 * self.t),
                                        ("q:joint2", 0.2 * self.t)])
                self.cell(self.states, 5, 3, text)
                self.expect_error(self.args(), 1, self.states, 5, 3, [word, '"q:joint2"'])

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

    def test_wrench_on_fixed_root(self):
        self.edit(self.wrenches, 1, "time,fx:base,fy:base,fz:base")
        self.expect_error(self.args(None, self.wrenches), 1, self.wrenches, 1, 2,
                          ["base", "world"])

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

    def test_multi_dof_joint_rejected(self):
        planar = self.path("planar.urdf")
        with open(planar, "w") as f:
            f.write("<robot name='p'><link name='a'/><link name='b'><inertial><mass value='1'/>"
                    "<inertia ixx='1' iyy='1' izz='1' ixy='0' ixz='0' iyz='0'/></inertial></link>"
                    "<joint name='slide' type='planar'><parent link='a'/><child link='b'/>"
                    "<axis xyz='0 0 1'/></joint></robot>")
        self.model = planar
        self.expect_error(self.args(), 1, words=["slide", "1-dof"])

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


def main():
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
    suite = unittest.defaultTestLoader.loadTestsFromModule(sys.modules[__name__])
    result = unittest.TextTestRunner(verbosity=2, resultclass=_Recorder).run(suite)
    if junit:
        write_junit(junit, result.outcomes)
    failed = len(result.failures) + len(result.errors)
    print("%d passed, %d failed" % (result.testsRun - failed, failed))
    return 0 if failed == 0 and result.testsRun > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
