#!/usr/bin/python3
"""End-to-end tests of jk_analyze with a moving base (a floating or planar root
joint, src/tools/moving_base.h; DESIGN.md "jk_analyze on bags, moving bases").

Usage: /usr/bin/python3 test/test_jk_analyze_base.py PATH/TO/jk_analyze SOURCE_DIR [--junit OUT.xml]

Oracles, never jk_analyze itself:
- a free rigid body simulated here (Newton's and Euler's equations integrated
  by RK4 in numpy, independent of the C core) under gravity and a known
  wrench: the residual is ~0, and without the wrench it is that wrench;
- invariances with the fixed-base model of the same limb: a base at rest in
  any orientation (the fixed model with gravity rotated into the base), a
  base moving at constant velocity (Galilean); the residual of a base at rest
  from the limb's momentum in closed form;
- re-expressions of the same data: quaternions of either sign, slightly off
  unit norm, angles wrapped into (-pi, pi].
Prints "N passed, N failed" last and exits non-zero on any failure.
"""
import functools
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import test_jk_analyze as common  # noqa: E402  (the CSV tests' helpers)

G = 9.81
# the free body: com off the link origin, unequal principal moments (so it
# tumbles: omega turns in the body)
BODY_M, BODY_C = 10.0, np.array([0.05, -0.02, 0.1])
BODY_I = np.diag([0.3, 0.2, 0.1])


def massive_link(name, mass, com, moments):
    """A URDF link with its com at `com` and principal moments along its axes."""
    return ('<link name="%s"><inertial><origin xyz="%r %r %r"/><mass value="%r"/>'
            '<inertia ixx="%r" iyy="%r" izz="%r" ixy="0" ixz="0" iyz="0"/></inertial></link>'
            % ((name, *com, mass, *moments)))


# a limb on a base: the arm of test_jk_analyze's pendulum (com at R along x,
# isotropic inertia I_C) hinged at the base origin about y (floating) or z
# (planar, with gravity along -y); the base link has its own mass. The fixed
# version welds the base to the world.
PELVIS_M, PELVIS_C = 4.0, (0.02, 0.03, -0.05)
PELVIS = massive_link("pelvis", PELVIS_M, PELVIS_C, (0.05, 0.06, 0.07))
ROOT = {"floating": '<joint name="base" type="floating"><parent link="world"/>'
                    '<child link="pelvis"/></joint>',
        "planar": '<joint name="base" type="planar"><parent link="world"/>'
                  '<child link="pelvis"/><axis xyz="0 0 1"/></joint>'}
FREE = ('<robot name="free"><link name="world"/>' +
        massive_link("pelvis", BODY_M, tuple(BODY_C), np.diag(BODY_I)) + ROOT["floating"] +
        "</robot>")


def limb(root, axis):
    """The pendulum of test_jk_analyze on a pelvis (root None: welded to the world)."""
    xml = common.PENDULUM.format(r=common.R, m=common.M, i=common.I_C, axis=axis)
    xml = xml.replace('<link name="base"/>', PELVIS).replace('parent link="base"',
                                                             'parent link="pelvis"')
    if root:
        xml = xml.replace("</robot>", '<link name="world"/>' + ROOT[root] + "</robot>")
    return xml


LIMB = {"floating": limb("floating", "0 1 0"), "planar": limb("planar", "0 0 1"),
        "fixed_y": limb(None, "0 1 0"), "fixed_z": limb(None, "0 0 1")}
FLOATING_Q = ["x", "y", "z", "qx", "qy", "qz", "qw"]
FLOATING_V = ["wx", "wy", "wz", "vx", "vy", "vz"]


def quat_mul(a, b):
    """Hamilton product of (x y z w) quaternions."""
    av, aw, bv, bw = a[:3], a[3], b[:3], b[3]
    return np.concatenate([aw * bv + bw * av + np.cross(av, bv), [aw * bw - av @ bv]])


def quat_rot(u):
    """Rotation matrix (body axes in the world) of the unit quaternion u (x y z w)."""
    x, y, z, w = u
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def applied(t):
    """The known wrench on the free body: a force (N, world) at its com, and a
    free moment (N m, world)."""
    f = np.array([3 * math.sin(2 * t), -2 * math.cos(3 * t), BODY_M * G + 20 * math.sin(t)])
    n = np.array([0.5 * math.sin(2 * t), 0.3 * math.cos(t), -0.4 * math.sin(3 * t)])
    return f, n


def composite_limb(q0):
    """The limb (LIMB["floating"]) with its swing joint held at q0, one rigid
    body: mass, com and inertia about the com in pelvis axes (parallel axis
    theorem), and the arm's com r."""
    r = common.R * np.array([math.cos(q0), 0.0, -math.sin(q0)])  # R_y(q0) x
    parts = [(PELVIS_M, np.array(PELVIS_C), np.diag([0.05, 0.06, 0.07])),
             (common.M, r, common.I_C * np.eye(3))]
    mass = sum(m for m, _, _ in parts)
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = sum(I + m * ((d @ d) * np.eye(3) - np.outer(d, d))
                  for m, c, I in parts for d in [c - com])
    return mass, com, inertia, r


LIMB_Q0 = 0.6  # rad: the held swing angle of the composite limb
BODIES = {"free": (BODY_M, BODY_C, BODY_I), "limb": composite_limb(LIMB_Q0)[:3]}


class Motion:
    """A simulated rigid-body motion, per sample: t, the link origin p (world),
    the quaternion u (body to world), omega w and its rate wd (body axes), the
    com acceleration ac (world)."""

    def __init__(self, **kw):
        self.__dict__.update({k: np.array(v) for k, v in kw.items()})


@functools.lru_cache(maxsize=None)
def simulate_free_body(rate, body="free", duration=2.0, substeps=5):
    """BODIES[body] under gravity (0, 0, -G) and applied(t) (at its com),
    sampled at `rate`: a Motion. State: com position and velocity (world), u,
    omega (body); RK4 with `substeps` steps per sample (local error
    ~(|omega| h)^5 ~ 1e-15 per step at 1 kHz, far below what is tested).
    Cached: the arrays are read only."""
    mass, com, inertia = BODIES[body]

    def deriv(t, s):
        pc, vc, u, w = s[:3], s[3:6], s[6:10], s[10:]
        f, n = applied(t)
        Rm = quat_rot(u / np.linalg.norm(u))
        a = f / mass + np.array([0, 0, -G])
        wd = np.linalg.solve(inertia, Rm.T @ n - np.cross(w, inertia @ w))
        ud = 0.5 * quat_mul(u, np.concatenate([w, [0.0]]))
        return np.concatenate([vc, a, ud, wd])

    u0 = np.array([0.2, -0.1, 0.3, 0.9])
    u0 /= np.linalg.norm(u0)
    s = np.concatenate([[0.3, -0.2, 1.0], [0.5, 0.2, 1.5], u0, [1.5, -2.0, 3.0]])
    n = int(round(duration * rate)) + 1
    h = 1.0 / rate / substeps
    rows = {k: [] for k in ("t", "p", "u", "w", "wd", "ac")}
    for k in range(n):
        t = k / rate
        uk = s[6:10] / np.linalg.norm(s[6:10])
        d = deriv(t, s)
        for name, v in (("t", t), ("p", s[:3] - quat_rot(uk) @ com), ("u", uk), ("w", s[10:]),
                        ("wd", d[10:]), ("ac", d[3:6])):
            rows[name].append(v)
        for j in range(substeps):
            tj = t + j * h
            k1 = deriv(tj, s)
            k2 = deriv(tj + h / 2, s + h / 2 * k1)
            k3 = deriv(tj + h / 2, s + h / 2 * k2)
            k4 = deriv(tj + h, s + h * k3)
            s = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            s[6:10] /= np.linalg.norm(s[6:10])
    return Motion(**rows)


def floating_columns(joint, p, u):
    cols = [("q:%s:%s" % (joint, c), p[:, k]) for k, c in enumerate("xyz")]
    return cols + [("q:%s:%s" % (joint, c), u[:, k]) for k, c in enumerate(FLOATING_Q[3:])]


def residual(out, joint="base"):
    """The root's tau: columns as (moment, force), each (samples x 3)."""
    v = np.array([out["tau:%s:%s" % (joint, c)] for c in FLOATING_V]).T
    return v[:, :3], v[:, 3:]


class BaseTest(common.AnalyzeTest):
    def write(self, name, text):
        path = self.path(name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def free_trial(self, rate, with_wrench=True, flip=False):
        """Writes the simulated free body at `rate`; returns (states, wrenches or
        None, times, p, u). flip: every other quaternion negated."""
        sim = simulate_free_body(rate)
        t, p, u = sim.t, sim.p, sim.u
        us = u * np.where(np.arange(len(t)) % 2 == 1, -1.0, 1.0)[:, None] if flip else u
        states = self.path("free_%d%s.csv" % (rate, "_flip" if flip else ""))
        common.write_csv(states, [("time", t)] + floating_columns("base", p, us))
        wrenches = None
        if with_wrench:
            pc = p + np.einsum("kij,j->ki", np.array([quat_rot(x) for x in u]), BODY_C)
            fn = np.array([np.concatenate(applied(x)) for x in t])
            wrenches = self.path("free_wrench_%d.csv" % rate)
            common.write_csv(wrenches, [("time", t)] +
                             [("%s:pelvis" % c, fn[:, k]) for k, c in enumerate(["fx", "fy", "fz"])] +
                             [("%s:pelvis" % c, pc[:, k]) for k, c in enumerate(["px", "py", "pz"])] +
                             [("%s:pelvis" % c, fn[:, 3 + k]) for k, c in enumerate(["mx", "my", "mz"])])
        return states, wrenches, t, p, u


class FreeBodyTest(BaseTest):
    """The consistent trial: residual ~0, and the dropped wrench comes back as
    the residual. Without filtering the only error is the central
    differences', ~h^2/12 x'''' in the accelerations: here (|omega| ~ 4 rad/s,
    a com 0.11 m off the origin) ~1e-5 N and N m at 1 kHz (seen: rms 1.1e-5,
    max 7e-5 inside), ~11 times more at the first and last sample, where the
    four-point one-sided second difference errs by 11/12 h^2 x'''' (seen:
    5.7e-4). The bounds 3e-4 inside and 3e-3 at the ends leave a margin of 4
    to 5; and the error must fall as h^2 (a quarter at twice the rate)."""

    def assert_small(self, err):
        """err (samples x k): residual errors, N or N m."""
        self.assertLess(np.max(np.abs(err[1:-1])), 3e-4)
        self.assertLess(np.max(np.abs(err)), 3e-3)

    def analyze_free(self, rate, with_wrench=True):
        states, wrenches, t, p, u = self.free_trial(rate, with_wrench=with_wrench)
        self.urdf_path = self.write("free.urdf", FREE)
        args = ["--urdf", self.urdf_path, "--states", states, "--no-filter"]
        if with_wrench:
            args += ["--wrenches", wrenches]
        _, out = self.analyze(*args)
        return out, t, p, u

    def test_residual_is_zero_and_falls_as_h_squared(self):
        rms = {}
        for rate in (500, 1000):
            out, _, _, _ = self.analyze_free(rate)
            n, f = residual(out)
            err = np.hstack([n, f])
            rms[rate] = math.sqrt(np.mean(err ** 2))
            print("free body at %d Hz: residual rms %.3g, max %.3g" %
                  (rate, rms[rate], np.max(np.abs(err))), file=sys.stderr)
            if rate == 1000:
                self.assert_small(err)
        self.assertGreater(rms[500] / rms[1000], 3.0, rms)
        self.assertLess(rms[500] / rms[1000], 5.0, rms)

    def test_dropped_wrench_is_the_residual(self):
        out, t, p, u = self.analyze_free(1000, with_wrench=False)
        n, f = residual(out)
        expected = []
        for k in range(len(t)):
            Rm = quat_rot(u[k])
            fw, nw = applied(t[k])
            # on the body, in body axes, about the link origin (the com is at BODY_C)
            fb = Rm.T @ fw
            expected.append(np.concatenate([Rm.T @ nw + np.cross(BODY_C, fb), fb]))
        self.assert_small(np.hstack([n, f]) - np.array(expected))

    def test_velocity_is_the_body_twist(self):
        """qd: of the floating joint is [omega; v] in body axes: v the world
        velocity of the link origin rotated into the body (differences of
        the simulated positions as the reference, second order)."""
        out, t, p, u = self.analyze_free(1000)
        k = len(t) // 2
        h = t[1] - t[0]
        v_world = (p[k + 1] - p[k - 1]) / (2 * h)
        dR = (quat_rot(u[k + 1]) - quat_rot(u[k - 1])) / (2 * h)
        W = quat_rot(u[k]).T @ dR  # [omega]x in body axes
        omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
        got = np.array([out["qd:base:%s" % c][k] for c in FLOATING_V])
        np.testing.assert_allclose(got[:3], omega, atol=1e-4)
        np.testing.assert_allclose(got[3:], quat_rot(u[k]).T @ v_world, atol=1e-4)

    def test_quaternion_sign_and_norm_do_not_matter(self):
        """With the default filter: q and -q on alternate rows (a filter across
        the flip would pass through 0) give the output of the plain
        quaternions exactly, and a norm 1.0005 (inside the 1e-3 tolerance) to
        rounding: normalising rounds by ~1e-16, and the second differences
        amplify that by ~4 / h^2 = 4e6, so 1e-9 of the accelerations."""
        states, wrenches, t, p, u = self.free_trial(1000)
        urdf = self.write("free.urdf", FREE)
        _, ref = self.analyze("--urdf", urdf, "--states", states, "--wrenches", wrenches)
        flipped, _, _, _, _ = self.free_trial(1000, flip=True)
        _, got = self.analyze("--urdf", urdf, "--states", flipped, "--wrenches", wrenches)
        for name in ref:
            np.testing.assert_array_equal(got[name], ref[name], name)
        scaled = self.path("scaled.csv")
        common.write_csv(scaled, [("time", t)] + floating_columns("base", p, 1.0005 * u))
        _, got = self.analyze("--urdf", urdf, "--states", scaled, "--wrenches", wrenches)
        for name in ref:
            np.testing.assert_allclose(got[name], ref[name], rtol=1e-9, atol=1e-8, err_msg=name)


class HeldLimbTest(BaseTest):
    """Coupling of the base and a joint: the limb with its swing joint held at
    LIMB_Q0 is one rigid body, simulated as the free body is (its composite
    mass and inertia), tumbling under gravity and applied(t) on the pelvis.
    The residual is ~0, and the swing effort is what holds the arm on the
    accelerating, turning base: from the arm's own Newton-Euler equations
    about the joint (pelvis axes), y . (I_C alpha + r x m (a_arm - g)),
    a_arm = a_com + alpha x (r - c) + omega x (omega x (r - c)). The same
    error bounds as FreeBodyTest (the same differences of the same kind of
    motion; seen on the swing: rms 2.4e-6, max 2.9e-5 N m of up to 17 N m)."""

    def test_residual_and_joint_effort(self):
        sim = simulate_free_body(1000, "limb")
        mass, com, _, r = composite_limb(LIMB_Q0)
        urdf = self.write("limb.urdf", LIMB["floating"])
        states = self.path("held.csv")
        common.write_csv(states, [("time", sim.t)] + floating_columns("base", sim.p, sim.u) +
                         [("q:swing", 0 * sim.t + LIMB_Q0)])
        pc = sim.p + np.einsum("kij,j->ki", np.array([quat_rot(x) for x in sim.u]), com)
        fn = np.array([np.concatenate(applied(x)) for x in sim.t])
        wrenches = self.path("held_wrenches.csv")
        common.write_csv(wrenches, [("time", sim.t)] +
                         [("%s:pelvis" % c, fn[:, k]) for k, c in enumerate(["fx", "fy", "fz"])] +
                         [("%s:pelvis" % c, pc[:, k]) for k, c in enumerate(["px", "py", "pz"])] +
                         [("%s:pelvis" % c, fn[:, 3 + k]) for k, c in enumerate(["mx", "my", "mz"])])
        _, out = self.analyze("--urdf", urdf, "--states", states, "--wrenches", wrenches,
                              "--no-filter")
        n, f = residual(out)
        self.assert_small(np.hstack([n, f]))
        expected = []
        for k in range(len(sim.t)):
            Rm, w, wd = quat_rot(sim.u[k]), sim.w[k], sim.wd[k]
            d = r - com
            a_arm = Rm.T @ sim.ac[k] + np.cross(wd, d) + np.cross(w, np.cross(w, d))
            g = Rm.T @ np.array([0.0, 0.0, -G])
            expected.append((common.I_C * wd + np.cross(r, common.M * (a_arm - g)))[1])
        err = out["tau:swing"] - np.array(expected)
        print("held limb: swing effort error rms %.3g, max %.3g (effort up to %.3g N m)" %
              (math.sqrt(np.mean(err ** 2)), np.max(np.abs(err)), np.max(np.abs(expected))),
              file=sys.stderr)
        self.assert_small(err[:, None])

    assert_small = FreeBodyTest.assert_small


def swing(t):
    """The arm's angle, rate and acceleration: a swing of 0.8 rad at 0.7 Hz."""
    w = 2 * math.pi * 0.7
    return 0.8 * np.sin(w * t) + 0.3, 0.8 * w * np.cos(w * t), -0.8 * w * w * np.sin(w * t)


class LimbTest(BaseTest):
    """A moving base against the fixed-base model of the same limb: the joint
    efforts agree where mechanics says they must, to rounding (1e-9 N m: the
    base motions below are differenced and filtered exactly, a constant and a
    straight line)."""

    N, RATE = 401, 200.0

    def trial(self, kind, base_cols, gravity, filtered=True, extra=()):
        t = np.arange(self.N) / self.RATE
        q, _, _ = swing(t)
        urdf = self.write(kind + ".urdf", LIMB[kind])
        states = self.path(kind + "_states.csv")
        common.write_csv(states, [("time", t)] + base_cols(t) + [("q:swing", q)])
        args = ["--urdf", urdf, "--states", states, "--gravity", ",".join(map(repr, gravity))]
        return self.analyze(*(args + ([] if filtered else ["--no-filter"]) + list(extra)))[1]

    def fixed(self, axis, gravity, filtered=True):
        return self.trial("fixed_" + axis, lambda t: [], gravity, filtered)

    def test_floating_at_rest_in_any_orientation(self):
        u0 = np.array([0.3, -0.5, 0.2, 0.7])
        u0 /= np.linalg.norm(u0)
        R0 = quat_rot(u0)
        p0 = np.array([0.4, -1.2, 0.9])
        g = np.array([0.0, 0.0, -G])

        def base(t):
            return floating_columns("base", np.tile(p0, (len(t), 1)), np.tile(u0, (len(t), 1)))

        for filtered in (True, False):
            out = self.trial("floating", base, g, filtered)
            ref = self.fixed("y", R0.T @ g, filtered)
            np.testing.assert_allclose(out["tau:swing"], ref["tau:swing"], rtol=0, atol=1e-9)
            for c in FLOATING_V:
                np.testing.assert_array_equal(out["qd:base:" + c], 0.0)
        # the residual without filtering: what the world must apply to hold the
        # base still, from the limb's momentum (base axes, about its origin).
        # The arm's com is at r = R (cos q, 0, -sin q) turning about y.
        out = self.trial("floating", base, g, filtered=False)
        t = out["time"]
        q, qd, qdd = out["q:swing"], out["qd:swing"], out["qdd:swing"]
        gb = R0.T @ g
        c, s = np.cos(q), np.sin(q)
        r = common.R * np.array([c, 0 * c, -s]).T
        a = common.R * np.array([-s * qdd - c * qd ** 2, 0 * c, -c * qdd + s * qd ** 2]).T
        force = common.M * a - (common.M + PELVIS_M) * gb
        moment = np.zeros((len(t), 3))
        moment[:, 1] = (common.I_C + common.M * common.R ** 2) * qdd
        moment -= np.cross(r, common.M * gb) + np.cross(np.array(PELVIS_C), PELVIS_M * gb)
        n, f = residual(out)
        np.testing.assert_allclose(f, force, rtol=0, atol=1e-9)
        np.testing.assert_allclose(n, moment, rtol=0, atol=1e-9)

    def test_floating_at_constant_velocity(self):
        """Galilean: a base sliding at constant velocity changes no effort."""
        u0 = np.array([0.0, 0.0, 0.0, 1.0])
        g = np.array([0.0, 0.0, -G])
        v = np.array([1.3, -0.4, 0.25])

        def base(t):
            p = np.array([0.1, 0.2, 0.3]) + t[:, None] * v
            return floating_columns("base", p, np.tile(u0, (len(t), 1)))

        def at_rest(t):
            return floating_columns("base", np.tile([0.1, 0.2, 0.3], (len(t), 1)),
                                    np.tile(u0, (len(t), 1)))

        for filtered in (True, False):
            out = self.trial("floating", base, g, filtered)
            rest = self.trial("floating", at_rest, g, filtered)
            ref = self.fixed("y", g, filtered)
            np.testing.assert_allclose(out["tau:swing"], ref["tau:swing"], rtol=0, atol=1e-9)
            for c in FLOATING_V:
                np.testing.assert_allclose(out["tau:base:" + c], rest["tau:base:" + c], atol=1e-9)
            for k, c in enumerate(FLOATING_V[3:]):
                np.testing.assert_allclose(out["qd:base:" + c], v[k], rtol=1e-12)
                np.testing.assert_allclose(out["qdd:base:" + c], 0.0, atol=1e-9)

    def test_planar_at_rest_and_at_constant_velocity(self):
        """Planar root (plane x-y, gravity -y): at rest turned by theta0, the
        fixed model with gravity rotated by -theta0; sliding at constant
        velocity, the fixed model itself."""
        th0 = 0.7
        g = np.array([0.0, -G, 0.0])
        g_base = np.array([-G * math.sin(th0), -G * math.cos(th0), 0.0])

        def rest(t):
            return [("q:base:x", 0 * t + 0.2), ("q:base:y", 0 * t - 0.1), ("q:base:theta", 0 * t + th0)]

        def sliding(t):
            return [("q:base:x", 0.2 + 1.1 * t), ("q:base:y", -0.1 - 0.6 * t), ("q:base:theta", 0 * t)]

        for filtered in (True, False):
            out = self.trial("planar", rest, g, filtered)
            ref = self.fixed("z", g_base, filtered)
            np.testing.assert_allclose(out["tau:swing"], ref["tau:swing"], rtol=0, atol=1e-9)
            out = self.trial("planar", sliding, g, filtered)
            ref = self.fixed("z", g, filtered)
            np.testing.assert_allclose(out["tau:swing"], ref["tau:swing"], rtol=0, atol=1e-9)
            np.testing.assert_allclose(out["qd:base:x"], 1.1, rtol=1e-12)
            # in the plane the residual force is the weight and the arm's
            # inertia; out of the plane nothing moves: x, y, theta only
            self.assertEqual(sorted(c for c in out if c.startswith("tau:base:")),
                             ["tau:base:theta", "tau:base:x", "tau:base:y"])


class GaitTest(BaseTest):
    """--gait with a moving base: the walking trial with a base at rest where
    the fixed model's root is (--world-frame) gives the fixed-base report,
    figure included, plus the residual's curves in cycle.csv."""

    def test_report_as_fixed_base(self):
        leg, src = self.urdf("leg3.urdf"), os.path.join(common.SRC, "data")
        names, cols = common.parse_csv(open(os.path.join(src, "leg3_walk_states.csv")).read())
        n = len(cols["time"])
        pose = [0.0] * 6 + [1.0]
        states = self.path("walk_states.csv")
        common.write_csv(states, [(c, cols[c]) for c in names] +
                         [("q:hip_root:" + c, np.full(n, v)) for c, v in zip(FLOATING_Q, pose)])
        common_args = ["--urdf", leg, "--gravity", "0,-9.81,0", "--wrenches",
                       os.path.join(src, "leg3_walk_wrenches.csv"), "--gait", "foot", "--mass", "70"]
        self.analyze(*common_args, "--states", os.path.join(src, "leg3_walk_states.csv"),
                     "--report", self.path("fixed"), "--no-plot")
        self.analyze(*common_args, "--states", states, "--world-frame", "world",
                     "--report", self.path("moving"))
        self.assertTrue(os.path.exists(self.path("moving/gait.png")))
        for f in ("events.csv", "strides.csv", "joints.csv", "summary.csv"):
            with open(self.path("fixed/" + f)) as a, open(self.path("moving/" + f)) as b:
                self.assertEqual(b.read(), a.read(), f)
        fixed = common.parse_csv(open(self.path("fixed/cycle.csv")).read())
        moving = common.parse_csv(open(self.path("moving/cycle.csv")).read())
        self.assertEqual([c for c in moving[0] if "hip_root" not in c], fixed[0])
        self.assertIn("mean:tau:hip_root:vy", moving[0])
        for c in fixed[0]:
            np.testing.assert_array_equal(moving[1][c], fixed[1][c], c)
        with open(self.path("moving/units.csv")) as f:
            units = {tuple(line.split(",")[:2]): line.strip().split(",")[2] for line in f}
        self.assertEqual(units[("cycle.csv", "mean:q:hip_root:qw")], "1")
        self.assertEqual(units[("cycle.csv", "mean:q:hip_root:x")], "m")
        self.assertEqual(units[("cycle.csv", "mean:tau:hip_root:vy")], "N/kg")
        self.assertEqual(units[("cycle.csv", "mean:tau:hip_root:wz")], "N m/kg")


class UnwrapTest(BaseTest):
    """Angles given wrapped into (-pi, pi] are unwrapped before filtering and
    differencing: the output is that of the continuous angle (a wrap is a
    2 pi step, which a low-pass would smear over the samples around it)."""

    def compare(self, urdf, columns_of, angle_columns):
        t = np.arange(0, 2.0, 0.005)
        theta = 0.4 + 5.0 * t + 0.5 * np.sin(3 * t)  # crosses pi three times
        wrapped = np.arctan2(np.sin(theta), np.cos(theta))
        self.assertGreater(np.max(np.abs(np.diff(wrapped))), 6)
        for filtered in (True, False):
            res = []
            for name, angle in (("plain", theta), ("wrapped", wrapped)):
                states = self.path(name + ".csv")
                common.write_csv(states, [("time", t)] + columns_of(t, angle))
                extra = [] if filtered else ["--no-filter"]
                res.append(self.analyze("--urdf", urdf, "--states", states, "--gravity",
                                        "0,-9.81,0", *extra)[1])
            for name in res[0]:
                np.testing.assert_allclose(res[1][name], res[0][name], rtol=1e-9, atol=1e-9,
                                           err_msg=name)
            for c in angle_columns:
                self.assertLess(np.max(np.abs(np.diff(res[1][c]))), 0.1, c)

    def test_cutoff_auto_sees_the_continuous_signals(self):
        """--cutoff auto analyses the positions as they are filtered: a wrapped
        theta, or quaternions of alternating sign, choose the cutoff (said on
        stderr) and give the output of the continuous ones."""
        urdf = self.write("planar.urdf", LIMB["planar"])
        t = np.arange(0, 2.0, 0.005)
        theta = 0.4 + 5.0 * t + 0.5 * np.sin(3 * t) + 1e-4 * np.sin(37 * t * t)
        wrapped = np.arctan2(np.sin(theta), np.cos(theta))
        free = self.write("free.urdf", FREE)
        sim = simulate_free_body(200)
        flip = np.where(np.arange(len(sim.t)) % 2 == 1, -1.0, 1.0)[:, None]
        cases = [(urdf, [[("time", t), ("q:base:x", 0.1 * t), ("q:base:y", 0 * t),
                          ("q:base:theta", a), ("q:swing", 0.2 * np.sin(t))]
                         for a in (theta, wrapped)]),
                 (free, [[("time", sim.t)] + floating_columns("base", sim.p, u)
                         for u in (sim.u, sim.u * flip)])]
        for model, (plain, other) in cases:
            res = []
            for name, cols in (("plain", plain), ("other", other)):
                states = self.path(name + ".csv")
                common.write_csv(states, cols)
                out = self.path(name + "_out.csv")
                rc, _, err = self.run_tool("--urdf", model, "--states", states, "--cutoff", "auto",
                                           "--gravity", "0,-9.81,0", "--out", out)
                self.assertEqual(rc, 0, err)
                self.assertIn("--cutoff auto: ", err)
                with open(out) as f:
                    res.append((err.split(" Hz,")[0], common.parse_csv(f.read())[1]))
            self.assertEqual(res[1][0], res[0][0])
            for name in res[0][1]:
                np.testing.assert_allclose(res[1][1][name], res[0][1][name], rtol=1e-9,
                                           atol=1e-9, err_msg=name)

    def test_planar_theta(self):
        urdf = self.write("planar.urdf", LIMB["planar"])
        self.compare(urdf, lambda t, a: [("q:base:x", 0.1 * t), ("q:base:y", 0 * t),
                                         ("q:base:theta", a), ("q:swing", 0.2 * np.sin(t))],
                     ["q:base:theta"])

    def test_revolute_angle(self):
        urdf = self.write("fixed.urdf", LIMB["fixed_z"])
        self.compare(urdf, lambda t, a: [("q:swing", a)], ["q:swing"])


class BadBaseTest(BaseTest):
    """Bad input: one located line, nothing written."""

    def setUp(self):
        super().setUp()
        self.urdf_path = self.write("free.urdf", FREE)
        t = np.arange(10) * 0.01
        self.cols = [("time", t)] + floating_columns("base", np.zeros((10, 3)),
                                                     np.tile([0.0, 0.0, 0.0, 1.0], (10, 1)))

    def states(self, cols):
        path = self.path("bad_states.csv")
        common.write_csv(path, cols)
        return path

    def fails(self, cols, line, col, words, args=()):
        path = self.states(cols)
        return self.expect_error(["--urdf", self.urdf_path, "--states", path] + list(args), 1,
                                 file=path, line=line, col=col, words=words)

    def test_missing_component(self):
        self.fails([c for c in self.cols if c[0] != "q:base:qw"], 1, None,
                   ['missing column "q:base:qw"', "root joint 'base'"])

    def test_partial_velocity(self):
        cols = self.cols + [("qd:base:wx", np.zeros(10))]
        self.fails(cols, 1, None, ['missing column "qd:base:wy"', "all or none"])

    def test_zero_and_non_unit_quaternion(self):
        for scale, words in ((0.0, "norm 0,"), (1.01, "norm 1.01")):
            cols = [(n, v.copy()) for n, v in self.cols]
            for k in range(4, 8):
                cols[k][1][5] *= scale
            self.fails(cols, 7, 8, [words, "joint 'base'", "not 1"])

    def test_unknown_component_and_bare_name(self):
        for name, words in (("q:base:theta", 'unknown component "theta"'),
                            ("q:base", "its columns end in :x y z qx qy qz qw"),
                            ("qd:base:x", 'unknown component "x"')):
            self.fails(self.cols + [(name, np.zeros(10))], 1, 9, [words, "floating"])

    def test_floating_joint_inside_the_tree(self):
        urdf = self.write("inside.urdf", LIMB["floating"].replace(
            'type="continuous"', 'type="floating"'))
        self.expect_error(["--urdf", urdf, "--states", self.states(self.cols)], 1,
                          words=["joint 'swing' is floating inside the tree"])


class BagBaseTest(BaseTest):
    """--bag with world_frame: the root link's pose from the bag's /tf at each
    joint state's stamp (the node's moving base), against the CSV path on the
    same data (the floating root's columns written out), to 1e-9."""

    RATE = 200

    def setUp(self):
        super().setUp()
        import test_jk_analyze_bag as bags  # rosbag, rospy: only these tests need them
        self.bags = bags
        self.urdf_path = self.write("limb.urdf", LIMB["fixed_y"])
        sim = simulate_free_body(self.RATE)
        self.t, self.p, self.u = sim.t, sim.p, sim.u
        self.q = swing(self.t)[0]
        # the plate: turned about z and shifted, on /tf_static
        self.plate_q = np.array([0.0, 0.0, math.sin(0.3), math.cos(0.3)])
        self.plate_p = np.array([0.5, -0.2, 0.0])

    def wrenches(self, k):
        """The two loads at sample k: on the arm in the plate frame, on the
        pelvis in its own frame (each a force and a moment about the frame's
        origin)."""
        t = self.t[k]
        arm = (np.array([5 * math.sin(t), 2.0, 30 + 3 * math.cos(2 * t)]),
               np.array([0.1 * t, -0.2, 0.05 * math.sin(t)]))
        pelvis = (np.array([-4.0, 3 * math.cos(t), 60.0]), np.array([0.3, 0.1 * math.sin(3 * t), -0.2]))
        return arm, pelvis

    def write_bag(self, flip=True, tf_rows=None, mid=False):
        """mid: the wrenches half a sample after each joint state but the
        last, so that the pelvis' is placed by interpolated positions."""
        b = self.bags
        msgs = [("/tf_static", b.TFMessage([b.transform(b.T0, "world", "plate",
                                                         tuple(self.plate_q), tuple(self.plate_p))]))]
        n = len(self.t) if tf_rows is None else tf_rows
        for k, t in enumerate(self.t):
            st = b.stamp(t)
            # tf's quaternions of either sign (q and -q are one rotation)
            u = -self.u[k] if flip and k % 2 else self.u[k]
            if k < n:
                msgs.append(("/tf", b.TFMessage([b.transform(st, "world", "pelvis", tuple(u),
                                                             tuple(self.p[k]))])))
            if not mid or k + 1 < len(self.t):
                sw = b.stamp(t + 0.5 / self.RATE) if mid else st
                (fa, na), (fp, np_) = self.wrenches(k)
                msgs.append(("/plate/wrench", b.wrench_msg(sw, "plate", fa, na)))
                msgs.append(("/pelvis/wrench", b.wrench_msg(sw, "pelvis", fp, np_)))
            msgs.append(("/joint_states", b.joint_state(st, ["swing"], [self.q[k]])))
        path = self.path("moving.bag")
        b.write_bag(path, msgs)
        return path

    def write_csv(self, base=None, mid_pose=None):
        """The same trial as CSV files; base: the root's columns (default the
        floating joint world_frame adds, from p and u); mid_pose(k): the
        pelvis' R, o half a sample after state k, for write_bag(mid=True)."""
        states = self.path("moving_states.csv")
        if base is None:
            base = floating_columns("pelvis_root", self.p, self.u)
        # with mid_pose, the first and the last state lie outside the
        # wrenches' span (the bag path leaves them out, warned)
        keep = slice(1, -1) if mid_pose else slice(None)
        common.write_csv(states, [(n, c[keep]) for n, c in
                                  [("time", self.t)] + base + [("q:swing", self.q)]])
        Rp = quat_rot(self.plate_q)
        cols = {}
        rows = range(len(self.t) - 1) if mid_pose else range(len(self.t))
        for k in rows:
            Rb, ob = mid_pose(k) if mid_pose else (quat_rot(self.u[k]), self.p[k])
            (fa, na), (fp, np_) = self.wrenches(k)
            # world force, moment about the world origin (px = py = pz = 0)
            for link, R, o, f, n in (("arm", Rp, self.plate_p, fa, na),
                                     ("pelvis", Rb, ob, fp, np_)):
                fw = R @ f
                mw = R @ n + np.cross(o, fw)
                for c, v in zip(["fx", "fy", "fz", "px", "py", "pz", "mx", "my", "mz"],
                                [*fw, 0, 0, 0, *mw]):
                    cols.setdefault("%s:%s" % (c, link), []).append(v)
        wrenches = self.path("moving_wrenches.csv")
        times = self.t[:-1] + 0.5 / self.RATE if mid_pose else self.t
        common.write_csv(wrenches, [("time", times)] + [(n, np.array(v)) for n, v in cols.items()])
        return states, wrenches

    def bag_args(self, bag, urdf=None):
        return ["--urdf", urdf or self.urdf_path, "--bag", bag, "--wrench", "/plate/wrench=arm",
                "--wrench", "/pelvis/wrench=pelvis"]

    def test_bag_matches_csv(self):
        bag = self.write_bag()
        states, wrenches = self.write_csv()
        ref, got, _ = self.assert_bag_matches_csv(self.urdf_path, bag, states, wrenches,
                                                  "--world-frame", "world")
        self.assertIn("tau:pelvis_root:vz", ref[0])
        # world_frame from the node's yaml: the same
        params = self.write("node.yaml", "world_frame: world\n")
        again = self.analyze(*self.bag_args(bag), "--params", params)
        for name in ref[0]:
            np.testing.assert_array_equal(again[1][name], got[1][name], name)

    def test_out_bag_base_residual(self):
        import rosbag
        bag = self.write_bag()
        out_bag = self.path("kinetics.bag")
        _, out = self.analyze(*self.bag_args(bag), "--world-frame", "world", "--out-bag", out_bag)
        with rosbag.Bag(out_bag) as b:
            res = [m for _, m, _ in b.read_messages(topics=["/base_residual"])]
            efforts = [m for _, m, _ in b.read_messages(topics=["/joint_efforts"])]
        self.assertEqual(len(res), len(self.t))
        self.assertEqual(res[0].header.frame_id, "pelvis")
        self.assertEqual(efforts[0].name, ["swing"])
        got = np.array([[m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z,
                         m.wrench.force.x, m.wrench.force.y, m.wrench.force.z] for m in res])
        for k, c in enumerate(FLOATING_V):
            np.testing.assert_array_equal(got[:, k], out["tau:pelvis_root:" + c], c)
        np.testing.assert_array_equal([m.effort[0] for m in efforts], out["tau:swing"])

    def test_no_pose_at_a_stamp(self):
        bag = self.write_bag(tf_rows=100)
        b = self.bags
        # tf interpolates, never extrapolates: the first stamp after the last
        # transform has no pose
        msg = b.BagTest.expect_bag_error(self, self.bag_args(bag) + ["--world-frame", "world"],
                                         b.AT_STAMP, topic="/joint_states", st=b.stamp(self.t[100]),
                                         words=["no base pose", "root link 'pelvis'",
                                                "world_frame 'world'"])
        self.assertIn("extrapolation", msg.lower())

    def test_own_root_without_a_pose_at_a_stamp(self):
        urdf = self.write("own_floating.urdf", LIMB["floating"])
        b = self.bags
        b.BagTest.expect_bag_error(self, ["--urdf", urdf, "--bag", self.write_bag(tf_rows=100),
                                          "--wrench", "/plate/wrench=arm"],
                                   b.AT_STAMP, topic="/joint_states", st=b.stamp(self.t[100]),
                                   words=["no base pose", "root link 'pelvis' in 'world' (the "
                                          "URDF's root link, above joint 'base')"])

    def assert_bag_matches_csv(self, urdf, bag, states, wrenches, *extra):
        """The bag path's output (bag_args, with urdf) equals the CSV path's to
        1e-9; returns both outputs and the bag path's stderr."""
        ref = self.analyze("--urdf", urdf, "--states", states, "--wrenches", wrenches, *extra)
        out = self.path("out.csv")
        rc, _, err = self.run_tool(*self.bag_args(bag, urdf), *extra, "--out", out)
        self.assertEqual(rc, 0, err)
        with open(out) as f:
            got = common.parse_csv(f.read())
        self.assertEqual(got[0], ref[0])
        for name in ref[0]:
            np.testing.assert_allclose(got[1][name], ref[1][name], rtol=0, atol=1e-9, err_msg=name)
        return ref, got, err

    def test_own_floating_root_in_a_bag(self):
        # the URDF's own floating joint 'base' from its root link 'world' to
        # the pelvis: the pelvis' pose in 'world' from tf, as with world_frame;
        # with an origin on the joint, its coordinates are the pose relative
        # to that origin
        bag = self.write_bag()
        p0, q0 = np.array([0.1, -0.2, 0.3]), np.array([0.0, 0.0, math.sin(0.2), math.cos(0.2)])
        shifted = LIMB["floating"].replace(
            '<joint name="base" type="floating">',
            '<joint name="base" type="floating"><origin xyz="0.1 -0.2 0.3" rpy="0 0 0.4"/>')
        self.assertNotEqual(shifted, LIMB["floating"])
        R0t, q0c = quat_rot(q0).T, q0 * np.array([-1, -1, -1, 1])
        for name, xml, p, u in (
                ("own_floating.urdf", LIMB["floating"], self.p, self.u),
                ("own_floating_origin.urdf", shifted, (self.p - p0) @ R0t.T,
                 np.array([quat_mul(q0c, uk) for uk in self.u]))):
            urdf = self.write(name, xml)
            states, wrenches = self.write_csv(floating_columns("base", p, u))
            ref, _, _ = self.assert_bag_matches_csv(urdf, bag, states, wrenches)
            self.assertIn("tau:base:vz", ref[0])
        import rosbag
        out_bag = self.path("own_kinetics.bag")
        _, out = self.analyze("--urdf", urdf, "--bag", bag, "--wrench", "/plate/wrench=arm",
                              "--out-bag", out_bag)
        with rosbag.Bag(out_bag) as b:
            res = [m for _, m, _ in b.read_messages(topics=["/base_residual"])]
        self.assertEqual(len(res), len(self.t))
        self.assertEqual(res[0].header.frame_id, "pelvis")
        np.testing.assert_array_equal([m.wrench.force.z for m in res], out["tau:base:vz"])

    def test_own_planar_root_in_a_bag(self):
        # the planar limb (joints about z, y up): the pelvis moves in the x-y
        # plane and turns past pi (the bag's quaternions give theta wrapped);
        # the wrenches come half a sample after the states, so the pelvis'
        # is placed by positions interpolated across the wrap; its pose in
        # the bag is 2 mm off the plane (ignored, warned)
        urdf = self.write("own_planar.urdf", LIMB["planar"])
        t = self.t
        x, y = 0.3 * np.sin(t), 0.9 + 0.05 * np.cos(2 * t)
        theta = 2.6 + 1.2 * np.sin(0.8 * t)
        self.assertGreater(theta.max(), math.pi)
        self.u = np.stack([0 * t, 0 * t, np.sin(theta / 2), np.cos(theta / 2)], axis=1)
        self.p = np.stack([x, y, 0 * t + 0.002], axis=1)
        bag = self.write_bag(flip=False, mid=True)

        def mid_pose(k):  # the planar coordinates interpolated, as PositionsAt does
            th, xm, ym = [(c[k] + c[k + 1]) / 2 for c in (theta, x, y)]
            return quat_rot([0, 0, math.sin(th / 2), math.cos(th / 2)]), np.array([xm, ym, 0])

        states, wrenches = self.write_csv([("q:base:x", x), ("q:base:y", y), ("q:base:theta", theta)],
                                          mid_pose)
        ref, _, err = self.assert_bag_matches_csv(urdf, bag, states, wrenches, "--gravity", "0,-9.81,0")
        self.assertIn("tau:base:theta", ref[0])
        self.assertIn("leaves the plane of the planar joint 'base' (up to 0.002000 m", err)


if __name__ == "__main__":
    sys.exit(common.main(__name__))
