#!/usr/bin/python3
"""End-to-end tests of jk_analyze --bag / --out-bag / --params (DESIGN.md
"jk_analyze on bags, moving bases and gait cycles", docs/jk_analyze.md).

Usage: /usr/bin/python3 test/test_jk_analyze_bag.py PATH/TO/jk_analyze SOURCE_DIR [--junit OUT.xml]

Oracles: the CSV path on the same data (bags are written here, with
python3-rosbag, from the bundled CSV trial), with the wrench re-expressed in
a force-plate frame on /tf_static, a plate frame on /tf, and a link frame
placed by a forward kinematics of the URDF computed here (numpy, from the
URDF's joint origins); for --out-bag, the CSV output and the joint axis
(a joint's effort is its reaction moment about the axis); for the
simulator's bag, the efforts the simulator applied. Prints "N passed, N
failed" last and exits non-zero on any failure.
"""
import math
import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import rosbag
import rospy
from geometry_msgs.msg import TransformStamped, WrenchStamped
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import test_jk_analyze as base  # noqa: E402  (the CSV tests' helpers)

T0 = rospy.Time(1797107740, 123456789)  # a wall-clock stamp, as real bags have
GRAVITY = "0,-9.81,0"  # leg3 has y up
JOINTS = ["hip_joint", "knee_joint", "ankle_joint"]
# the plate frame: 90 degrees about x (z up becomes y up) and 0.9 m down
PLATE_Q = (-math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5))
PLATE_P = (0.1, -0.9, 0.05)
# bag tool output: "jk_analyze: BAG: TOPIC at stamp SEC.NSEC: message"
AT_STAMP = re.compile(r"^jk_analyze: (?P<bag>[^:]+): (?P<topic>/[^ :]+) at stamp "
                      r"(?P<stamp>\d+\.\d{9}): (?P<msg>.+)$")
AT_TOPIC = re.compile(r"^jk_analyze: (?P<bag>[^:]+): (?P<topic>/[^ :]+): (?P<msg>.+)$")


def stamp(t):
    """rospy.Time at T0 + t (t in s, exact to the nanosecond)."""
    return T0 + rospy.Duration(0, int(round(t * 1e9)))


def stamp_text(st):
    return "%d.%09d" % (st.secs, st.nsecs)


def quat_matrix(q):
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def axis_angle(axis, a):
    k = np.array(axis) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K


def link_pose(urdf, link, q):
    """Pose (R, p) of link in the root frame for joint positions q (dict):
    the URDF's chain of joint origins and revolute axes, composed here."""
    root = ET.parse(urdf).getroot()
    by_child = {j.find("child").get("link"): j for j in root.findall("joint")}
    chain = []
    while link in by_child:
        chain.append(by_child[link])
        link = by_child[link].find("parent").get("link")
    R, p = np.eye(3), np.zeros(3)
    for j in reversed(chain):
        o = j.find("origin")
        xyz = [float(v) for v in o.get("xyz", "0 0 0").split()] if o is not None else [0, 0, 0]
        rpy = [float(v) for v in o.get("rpy", "0 0 0").split()] if o is not None else [0, 0, 0]
        p = p + R @ np.array(xyz)
        R = R @ rpy_matrix(*rpy)
        if j.get("type") in ("revolute", "continuous"):
            ax = j.find("axis")
            R = R @ axis_angle([float(v) for v in ax.get("xyz").split()], q[j.get("name")])
    return R, p


def read_csv(path):
    with open(path) as f:
        return base.parse_csv(f.read())


def trial():
    """The bundled trial: states (100 Hz) and the foot's wrench (1 kHz, world
    frame, force at a point), as numpy columns."""
    _, s = read_csv(os.path.join(base.SRC, "data", "leg3_trial_states.csv"))
    _, w = read_csv(os.path.join(base.SRC, "data", "leg3_trial_wrenches.csv"))
    return s, w


def world_wrench(w, k):
    """Force and moment about the world origin of wrench row k."""
    F = np.array([w["fx:foot"][k], w["fy:foot"][k], w["fz:foot"][k]])
    P = np.array([w["px:foot"][k], w["py:foot"][k], w["pz:foot"][k]])
    return F, np.cross(P, F)


def wrench_msg(t, frame, force, torque):
    m = WrenchStamped()
    m.header.stamp = stamp(t) if not isinstance(t, rospy.Time) else t
    m.header.frame_id = frame
    m.wrench.force.x, m.wrench.force.y, m.wrench.force.z = [float(v) for v in force]
    m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z = [float(v) for v in torque]
    return m


def transform(t, parent, child, q, p):
    T = TransformStamped()
    T.header.stamp = t
    T.header.frame_id = parent
    T.child_frame_id = child
    T.transform.translation.x, T.transform.translation.y, T.transform.translation.z = p
    (T.transform.rotation.x, T.transform.rotation.y, T.transform.rotation.z,
     T.transform.rotation.w) = q
    return T


def joint_state(t, names, q, qd=None):
    m = JointState()
    m.header.stamp = stamp(t) if not isinstance(t, rospy.Time) else t
    m.name = list(names)
    m.position = [float(v) for v in q]
    if qd is not None:
        m.velocity = [float(v) for v in qd]
    return m


def write_bag(path, messages, compression="none", close=True):
    """messages: (topic, msg[, record time]) in record order; recorded at
    their header stamps (TFMessage: the first transform's) unless given."""
    b = rosbag.Bag(path, "w", compression=compression, chunk_threshold=4096)
    for topic, m, *record in messages:
        st = m.transforms[0].header.stamp if isinstance(m, TFMessage) else m.header.stamp
        b.write(topic, m, record[0] if record else st)
    if close:
        b.close()
    return b


def plate_messages(s, w, frame="force_plate"):
    """The trial as a bag: joint states, and the wrench expressed in a plate
    frame on /tf_static (about the plate origin)."""
    R, P = quat_matrix(PLATE_Q), np.array(PLATE_P)
    msgs = [("/tf_static", TFMessage([transform(T0, "hip", frame, PLATE_Q, PLATE_P)]))]
    msgs += wrench_stream(w, lambda k, F, M: (frame, R.T @ F, R.T @ (M - np.cross(P, F))))
    msgs += state_stream(s)
    return msgs


def wrench_stream(w, express, topic="/force_plate/wrench"):
    out = []
    for k, t in enumerate(w["time"]):
        F, M = world_wrench(w, k)
        frame, f, n = express(k, F, M)
        out.append((topic, wrench_msg(t, frame, f, n)))
    return out


def state_stream(s, names=JOINTS, topic="/joint_states"):
    return [(topic, joint_state(t, names, [s["q:" + j][k] for j in names]))
            for k, t in enumerate(s["time"])]


class BagTest(base.AnalyzeTest):
    def setUp(self):
        super().setUp()
        self.leg = self.urdf("leg3.urdf")
        self.states_csv = os.path.join(base.SRC, "data", "leg3_trial_states.csv")
        self.wrenches_csv = os.path.join(base.SRC, "data", "leg3_trial_wrenches.csv")

    def bag(self, messages, name="trial.bag", **kw):
        path = self.path(name)
        write_bag(path, messages, **kw)
        return path

    def csv_reference(self, *more):
        return self.analyze("--urdf", self.leg, "--states", self.states_csv, "--wrenches",
                            self.wrenches_csv, "--gravity", GRAVITY, *more)

    def assert_same(self, got, want, tol=1e-9):
        names_got, cols_got = got
        names_want, cols_want = want
        self.assertEqual(names_got, names_want)
        for n in names_want:
            self.assertEqual(len(cols_got[n]), len(cols_want[n]), n)
            err = np.max(np.abs(cols_got[n] - cols_want[n]))
            self.assertLess(err, tol, "%s differs by %g" % (n, err))

    def expect_bag_error(self, args, pattern, topic=None, st=None, words=(), warnings=False):
        """One stderr line matching pattern (AT_STAMP/AT_TOPIC), exit 1, and
        neither --out nor --out-bag (nor a temporary) left behind."""
        out, out_bag = self.path("bad_out.csv"), self.path("bad_out.bag")
        before = sorted(os.listdir(self.dir))
        code, stdout, stderr = self.run_tool(*args, "--out", out, "--out-bag", out_bag)
        self.assertEqual(code, 1, stderr)
        self.assertEqual(stdout, "")
        lines = stderr.split("\n")
        if warnings:
            while len(lines) > 2 and lines[0].startswith(base.WARNING):
                lines.pop(0)
        self.assertEqual(len(lines), 2, "not one line: %r" % stderr)
        msg = lines[0]
        if pattern is not None:
            m = pattern.match(msg)
            self.assertIsNotNone(m, msg)
            if topic is not None:
                self.assertEqual(m.group("topic"), topic, msg)
            if st is not None:
                self.assertEqual(m.group("stamp"), stamp_text(st), msg)
        for w in words:
            self.assertIn(w, msg)
        self.assertEqual(sorted(os.listdir(self.dir)), before)
        return msg


class SameAsCsvTest(BagTest):
    """The bag path gives the CSV path's results on the same data."""

    def test_plate_frame_on_tf_static(self):
        s, w = trial()
        bag = self.bag(plate_messages(s, w))
        for more in ([], ["--no-filter"], ["--cutoff", "10"]):
            got = self.analyze("--urdf", self.leg, "--bag", bag, "--wrench",
                               "force_plate/wrench=foot", "--gravity", GRAVITY, *more)
            self.assert_same(got, self.csv_reference(*more))

    def test_plate_frame_on_tf_moving(self):
        # the plate frame on /tf at 200 Hz, still at the same pose: tf2
        # interpolates between its transforms at every wrench stamp
        s, w = trial()
        msgs = [m for m in plate_messages(s, w) if m[0] != "/tf_static"]
        for t in np.arange(0.0, 0.865, 0.005):
            msgs.append(("/tf", TFMessage([transform(stamp(t), "hip", "force_plate", PLATE_Q, PLATE_P)])))
        got = self.analyze("--urdf", self.leg, "--bag", self.bag(msgs), "--wrench",
                           "/force_plate/wrench=foot", "--gravity", GRAVITY)
        self.assert_same(got, self.csv_reference())

    def test_link_frame(self):
        # the wrench in the foot_sole frame (a link welded to the foot), about
        # its origin, placed by the joint positions interpolated at each
        # wrench stamp (forward kinematics computed here)
        s, w = trial()

        def in_sole(k, F, M):
            t = w["time"][k]
            q = {j: np.interp(t, s["time"], s["q:" + j]) for j in JOINTS}
            R, P = link_pose(self.leg, "foot_sole", q)
            return "foot_sole", R.T @ F, R.T @ (M - np.cross(P, F))

        bag = self.bag(wrench_stream(w, in_sole) + state_stream(s))
        for more in ([], ["--no-filter"]):
            got = self.analyze("--urdf", self.leg, "--bag", bag, "--wrench",
                               "force_plate/wrench=foot", "--gravity", GRAVITY, *more)
            self.assert_same(got, self.csv_reference(*more))

    def test_velocities_used_like_qd_columns(self):
        # JointState.velocity = qd: columns of the CSV path (used as given)
        s, _ = trial()
        qd = {j: np.gradient(s["q:" + j], s["time"]) for j in JOINTS}
        msgs = [("/joint_states", joint_state(t, JOINTS, [s["q:" + j][k] for j in JOINTS],
                                              [qd[j][k] for j in JOINTS]))
                for k, t in enumerate(s["time"])]
        states = self.path("states_qd.csv")
        base.write_csv(states, [("time", s["time"])] + [("q:" + j, s["q:" + j]) for j in JOINTS] +
                       [("qd:" + j, qd[j]) for j in JOINTS])
        got = self.analyze("--urdf", self.leg, "--bag", self.bag(msgs), "--gravity", GRAVITY)
        want = self.analyze("--urdf", self.leg, "--states", states, "--gravity", GRAVITY)
        self.assert_same(got, want)

    def test_other_names_and_order_and_bz2(self):
        # extra names (warned, ignored), the name order changing, a
        # compressed bag: the same results
        s, w = trial()
        msgs = [m for m in plate_messages(s, w) if m[0] != "/joint_states"]
        for k, t in enumerate(s["time"]):
            names = JOINTS[::-1] + ["gripper"] if k % 2 else ["gripper"] + JOINTS
            msgs.append(("/joint_states", joint_state(
                t, names, [s["q:" + j][k] if j != "gripper" else 0.5 for j in names])))
        bag = self.bag(msgs, compression="bz2")
        out = self.path("out.csv")
        rc, _, stderr = self.run_tool("--urdf", self.leg, "--bag", bag, "--wrench",
                                      "force_plate/wrench=foot", "--gravity", GRAVITY, "--out", out)
        self.assertEqual(rc, 0, stderr)
        self.assertEqual(stderr, base.WARNING + bag + ": /joint_states: ignoring names that are "
                         "not moving joints of the model: gripper\n")
        self.assert_same(read_csv(out), self.csv_reference())

    def test_relative_topic_names_in_the_bag(self):
        # `rosbag record joint_states force_plate/wrench` (relative names, as
        # launch/demo.launch gives them) stores the names without the slash:
        # still the node's /joint_states and /force_plate/wrench
        s, w = trial()
        msgs = [(t.lstrip("/") if t != "/tf_static" else t, m) for t, m in plate_messages(s, w)]
        bag = self.bag(msgs)
        got = self.analyze("--urdf", self.leg, "--bag", bag, "--wrench", "force_plate/wrench=foot",
                           "--gravity", GRAVITY)
        self.assert_same(got, self.csv_reference())

    def test_two_plates(self):
        # half the wrench on each of two topics (one in the plate frame, one
        # in the foot_sole link frame) acting on the foot: the analysis is
        # linear in the wrenches, so the sum is the whole (rounding: 1e-9)
        s, w = trial()
        R, P = quat_matrix(PLATE_Q), np.array(PLATE_P)

        def half_plate(k, F, M):
            return "force_plate", 0.5 * R.T @ F, 0.5 * R.T @ (M - np.cross(P, F))

        def half_sole(k, F, M):
            q = {j: np.interp(w["time"][k], s["time"], s["q:" + j]) for j in JOINTS}
            Rs, Ps = link_pose(self.leg, "foot_sole", q)
            return "foot_sole", 0.5 * Rs.T @ F, 0.5 * Rs.T @ (M - np.cross(Ps, F))

        msgs = [("/tf_static", TFMessage([transform(T0, "hip", "force_plate", PLATE_Q, PLATE_P)]))]
        msgs += wrench_stream(w, half_plate, "/plate1") + wrench_stream(w, half_sole, "/plate2")
        msgs += state_stream(s)
        got = self.analyze("--urdf", self.leg, "--bag", self.bag(msgs), "--wrench", "plate1=foot",
                           "--wrench", "plate2=foot", "--gravity", GRAVITY)
        self.assert_same(got, self.csv_reference())

    def test_time_is_seconds_since_the_first_joint_state(self):
        s, w = trial()
        names, cols = self.analyze("--urdf", self.leg, "--bag", self.bag(plate_messages(s, w)),
                                   "--gravity", GRAVITY, "--no-filter")
        self.assertEqual(cols["time"][0], 0.0)
        np.testing.assert_array_equal(cols["time"], s["time"] - s["time"][0])


    def test_joint_states_outside_the_wrench_span_are_left_out(self):
        # as a recorder leaves them: 3 joint states before the plate's first
        # sample and 2 after its last; they are left out (warned, counted)
        # and the rest is the CSV analysis of the trial, its time counted from
        # the bag's first joint state
        s, w = trial()
        dt = s["time"][1] - s["time"][0]
        first = [j for j in JOINTS]
        early = [("/joint_states", joint_state(s["time"][0] - (3 - i) * dt, JOINTS,
                                               [s["q:" + j][0] for j in first])) for i in range(3)]
        late = [("/joint_states", joint_state(s["time"][-1] + (i + 1) * dt, JOINTS,
                                              [s["q:" + j][-1] for j in first])) for i in range(2)]
        msgs = plate_messages(s, w)
        bag = self.bag(msgs[:1] + early + msgs[1:] + late)
        out = self.path("o.csv")
        rc, _, err = self.run_tool("--urdf", self.leg, "--bag", bag, "--wrench", "force_plate/wrench=foot",
                                   "--gravity", GRAVITY, "--no-filter", "--out", out)
        self.assertEqual(rc, 0, err)
        lines = err.splitlines()
        self.assertEqual(len(lines), 2, err)
        self.assertIn("the first 3 joint states (before the first sample of", lines[0])
        self.assertIn("/force_plate/wrench", lines[0])
        self.assertIn("the last 2 joint states (after the last sample of", lines[1])
        names, cols = read_csv(out)
        ref_names, ref = self.csv_reference("--no-filter")
        self.assertEqual(names, ref_names)
        np.testing.assert_allclose(cols["time"], ref["time"] + 3 * dt, rtol=0, atol=1e-9)
        cols["time"], ref["time"] = ref["time"], ref["time"]
        self.assert_same((names, cols), (ref_names, ref))


class RepeatTest(BagTest):
    def test_byte_identical_runs(self):
        s, w = trial()
        bag = self.bag(plate_messages(s, w))
        outs = []
        for k in range(2):
            out, out_bag = self.path("o%d.csv" % k), self.path("o%d.bag" % k)
            rc, _, err = self.run_tool("--urdf", self.leg, "--bag", bag, "--wrench",
                                       "force_plate/wrench=foot", "--gravity", GRAVITY,
                                       "--out", out, "--out-bag", out_bag)
            self.assertEqual(rc, 0, err)
            outs.append((out, out_bag))
        for a, b in zip(*outs):
            self.assertEqual(subprocess.run(["cmp", a, b]).returncode, 0, "%s and %s differ" % (a, b))


class OutBagTest(BagTest):
    def test_out_bag_against_out_csv(self):
        s, w = trial()
        bag = self.bag(plate_messages(s, w))
        out, out_bag = self.path("o.csv"), self.path("o.bag")
        rc, _, err = self.run_tool("--urdf", self.leg, "--bag", bag, "--wrench",
                                   "force_plate/wrench=foot", "--gravity", GRAVITY,
                                   "--out", out, "--out-bag", out_bag)
        self.assertEqual(rc, 0, err)
        _, cols = read_csv(out)
        n = len(cols["time"])
        want_stamps = [stamp(t) for t in s["time"]]
        got = {}
        with rosbag.Bag(out_bag) as b:
            topics = b.get_type_and_topic_info().topics
            expected = {"/joint_efforts": "sensor_msgs/JointState",
                        "/joint_powers": "joint_kinetics/JointPowers",
                        "/joint_kinetics": "joint_kinetics/JointKinetics"}
            expected.update({"/reaction_wrenches/" + j: "geometry_msgs/WrenchStamped" for j in JOINTS})
            self.assertEqual({t: v.msg_type for t, v in topics.items()}, expected)
            for topic, m, t in b.read_messages():
                self.assertEqual(t, m.header.stamp)  # recorded at the stamp: replays in step
                got.setdefault(topic, []).append(m)
        for topic in expected:
            self.assertEqual([m.header.stamp for m in got[topic]], want_stamps, topic)
        for k in range(n):
            e, p, kin = got["/joint_efforts"][k], got["/joint_powers"][k], got["/joint_kinetics"][k]
            self.assertEqual(list(e.name), JOINTS)
            self.assertEqual(list(p.name), JOINTS)
            self.assertEqual(list(kin.name), JOINTS)
            for i, j in enumerate(JOINTS):
                # 17 significant digits read back: exactly the same doubles
                self.assertEqual(e.effort[i], cols["tau:" + j][k])
                self.assertEqual(e.position[i], cols["q:" + j][k])
                self.assertEqual(e.velocity[i], cols["qd:" + j][k])
                self.assertEqual(p.power[i], cols["power:" + j][k])
                self.assertEqual(kin.effort[i], cols["tau:" + j][k])
                self.assertEqual(kin.acceleration[i], cols["qdd:" + j][k])
                self.assertEqual(kin.power[i], cols["power:" + j][k])
                # the split sums to the effort (rounding: 1e-9 N m on efforts of ~100)
                parts = (kin.effort_inertial[i] + kin.effort_velocity[i] + kin.effort_gravity[i] +
                         kin.effort_external[i])
                self.assertAlmostEqual(parts, kin.effort[i], delta=1e-9)
                # a joint's effort is the reaction moment about its axis (+z
                # of the child link frame, the frame of the reaction)
                r = got["/reaction_wrenches/" + j][k]
                self.assertEqual(r.header.frame_id, {"hip_joint": "thigh", "knee_joint": "shank",
                                                     "ankle_joint": "foot"}[j])
                self.assertAlmostEqual(r.wrench.torque.z, e.effort[i], delta=1e-9)

    def test_out_bag_read_by_the_rosbag_cpp_api(self):
        # the package's own bag writer read back by rosbag's C++ View: the
        # efforts' positions as joint states give the positions used
        s, w = trial()
        out_bag = self.path("o.bag")
        _, cols = self.analyze("--urdf", self.leg, "--bag", self.bag(plate_messages(s, w)), "--wrench",
                               "force_plate/wrench=foot", "--gravity", GRAVITY, "--out-bag", out_bag)
        _, back = self.analyze("--urdf", self.leg, "--bag", out_bag, "--joint-states", "/joint_efforts",
                               "--no-filter")
        for j in JOINTS:
            np.testing.assert_array_equal(back["q:" + j], cols["q:" + j])
            np.testing.assert_array_equal(back["qd:" + j], cols["qd:" + j])  # JointState.velocity

    def test_out_bag_alone_writes_no_csv(self):
        s, w = trial()
        out_bag = self.path("o.bag")
        rc, stdout, err = self.run_tool("--urdf", self.leg, "--bag", self.bag(plate_messages(s, w)),
                                        "--gravity", GRAVITY, "--out-bag", out_bag)
        self.assertEqual((rc, stdout), (0, ""), err)
        self.assertTrue(os.path.getsize(out_bag) > 0)


class ParamsTest(BagTest):
    def params(self, text, name="p.yaml"):
        path = self.path(name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_params_honoured_and_flags_override(self):
        s, w = trial()
        bag = self.bag(plate_messages(s, w))
        p = self.params("external_wrenches: [{topic: force_plate/wrench, link: foot}]\n"
                        "gravity: [0.0, -9.81, 0.0]\ncutoff_hz: 10.0\nfilter_order: 2\n")
        got = self.analyze("--urdf", self.leg, "--bag", bag, "--params", p)
        self.assert_same(got, self.csv_reference("--cutoff", "10"))
        # flags win: cutoff and gravity
        got = self.analyze("--urdf", self.leg, "--bag", bag, "--params", p, "--cutoff", "6")
        self.assert_same(got, self.csv_reference("--cutoff", "6"))
        got = self.analyze("--urdf", self.leg, "--bag", bag, "--params", p, "--no-filter")
        self.assert_same(got, self.csv_reference("--no-filter"))
        got = self.analyze("--urdf", self.leg, "--bag", bag, "--params", p, "--gravity", "0,0,-9.81")
        want = self.analyze("--urdf", self.leg, "--states", self.states_csv, "--wrenches",
                            self.wrenches_csv, "--gravity", "0,0,-9.81", "--cutoff", "10")
        self.assert_same(got, want)
        # --wrench replaces the file's list: here no wrench at all is not
        # expressible, so a second topic that is not in the bag shows it is read
        p2 = self.params("external_wrenches: [{topic: other/wrench, link: foot}]\n"
                         "gravity: [0.0, -9.81, 0.0]\ncutoff_hz: 10.0\n", "p2.yaml")
        self.expect_bag_error(["--urdf", self.leg, "--bag", bag, "--params", p2], AT_TOPIC,
                              "/other/wrench", words=["no messages on this topic"])
        got = self.analyze("--urdf", self.leg, "--bag", bag, "--params", p2, "--wrench",
                           "/force_plate/wrench=foot")
        self.assert_same(got, self.csv_reference("--cutoff", "10"))

    def test_cutoff_zero_is_no_filter_and_order(self):
        s, w = trial()
        bag = self.bag(plate_messages(s, w))
        p = self.params("external_wrenches: [{topic: force_plate/wrench, link: foot}]\n"
                        "gravity: [0.0, -9.81, 0.0]\ncutoff_hz: 0.0\n")
        self.assert_same(self.analyze("--urdf", self.leg, "--bag", bag, "--params", p),
                         self.csv_reference("--no-filter"))
        p4 = self.params("gravity: [0.0, -9.81, 0.0]\ncutoff_hz: 6.0\nfilter_order: 4\n", "p4.yaml")
        p2 = self.params("gravity: [0.0, -9.81, 0.0]\ncutoff_hz: 6.0\nfilter_order: 2\n", "p2.yaml")
        a = self.analyze("--urdf", self.leg, "--bag", bag, "--params", p4, "--wrench", "force_plate/wrench=foot")
        b = self.analyze("--urdf", self.leg, "--bag", bag, "--params", p2, "--wrench", "force_plate/wrench=foot")
        self.assertGreater(np.max(np.abs(a[1]["tau:knee_joint"] - b[1]["tau:knee_joint"])), 1e-3)
        self.assert_same(b, self.csv_reference())

    def test_bundled_node_files(self):
        # config/kinetics.yaml (all defaults: no warning about its keys; but
        # its z-down gravity is parallel to every axis of the y-up leg3, which
        # is warned about: the one line) and the demo's file (wrench_wait is
        # live-only: one warning)
        s, w = trial()
        bag = self.bag(plate_messages(s, w))
        out = self.path("o.csv")
        rc, _, err = self.run_tool("--urdf", self.leg, "--bag", bag, "--params",
                                   os.path.join(base.SRC, "config", "kinetics.yaml"), "--out", out)
        self.assertEqual(rc, 0, err)
        self.assertEqual(len(err.splitlines()), 1, err)
        self.assertTrue(err.startswith(base.WARNING + "gravity (0, 0, -9.81)") and "parallel" in err, err)
        demo = os.path.join(base.SRC, "config", "demo_leg3.yaml")
        rc, _, err = self.run_tool("--urdf", self.leg, "--bag", bag, "--params", demo, "--out", out)
        self.assertEqual(rc, 0, err)
        self.assertEqual(err, base.WARNING + demo + ": ignored offline (they shape the node's live "
                         "stream): wrench_wait\n")
        self.assert_same(read_csv(out), self.csv_reference("--no-filter"))

    def test_params_with_csv_files(self):
        # gravity and cutoff apply to the CSV path too; external_wrenches do
        # not (WRENCHES.csv names its links): a warning
        p = self.params("external_wrenches: [{topic: force_plate/wrench, link: foot}]\n"
                        "gravity: [0.0, -9.81, 0.0]\ncutoff_hz: 10.0\n")
        out = self.path("o.csv")
        rc, _, err = self.run_tool("--urdf", self.leg, "--states", self.states_csv, "--wrenches",
                                   self.wrenches_csv, "--params", p, "--out", out)
        self.assertEqual(rc, 0, err)
        self.assertEqual(err, base.WARNING + p + ": external_wrenches apply to --bag only "
                         "(WRENCHES.csv names its links): ignored\n")
        self.assert_same(read_csv(out), self.csv_reference("--cutoff", "10"))

    def test_bad_params(self):
        s, w = trial()
        bag = self.bag(plate_messages(s, w))
        where = re.compile(r"^jk_analyze: (?P<file>[^:]+):(?P<line>\d+):(?P<col>\d+): (?P<msg>.+)$")
        for text, line, words in [
                ("gravity: [0, 1]\n", 1, ["gravity: must be [gx, gy, gz]"]),
                ("cutoff_hz: 6\nworld_frame: [map]\n", 2, ["world_frame"]),
                ("cutoff_hz: fast\n", 1, ["cutoff_hz: must be a finite number"]),
                ("filter_order: 2.5\n", 1, ["filter_order"]),
                ("external_wrenches: [{topic: a}]\n", 1, ["external_wrenches[0]"]),
                ("gravity: [0, 0\n", None, []),
        ]:
            p = self.params(text)
            msg = self.expect_bag_error(["--urdf", self.leg, "--bag", bag, "--params", p], None,
                                        words=words)
            m = where.match(msg)
            self.assertIsNotNone(m, msg)
            self.assertEqual(m.group("file"), p)
            if line is not None:
                self.assertEqual(int(m.group("line")), line, msg)
        p = self.params("cutoff_hz: 6\ncuttoff: 3\n")
        rc, _, err = self.run_tool("--urdf", self.leg, "--bag", bag, "--params", p, "--gravity", GRAVITY,
                                   "--out", self.path("o.csv"))
        self.assertEqual(rc, 0, err)
        self.assertEqual(err, base.WARNING + p + ": not parameters of joint_kinetics_node, ignored: cuttoff\n")


class BadBagTest(BagTest):
    def setUp(self):
        super().setUp()
        self.s, self.w = trial()

    def run_bad(self, msgs, pattern, topic, st=None, words=(), wrench=True, **kw):
        bag = self.bag(msgs, **kw)
        args = ["--urdf", self.leg, "--bag", bag, "--gravity", GRAVITY]
        if wrench:
            args += ["--wrench", "force_plate/wrench=foot"]
        return self.expect_bag_error(args, pattern, topic, st, words)

    def good(self):
        return plate_messages(self.s, self.w)

    def edit(self, topic, k, change):
        """The good messages with the k-th message of topic changed (still
        recorded when it was: the stamp may then disagree)."""
        msgs, n = self.good(), 0
        for i, (topic_, m) in enumerate(msgs):
            if topic_ == topic:
                if n == k:
                    msgs[i] = (topic_, m, m.header.stamp)
                    change(m)
                n += 1
        return msgs

    def test_missing_topics(self):
        msgs = [m for m in self.good() if m[0] != "/force_plate/wrench"]
        self.run_bad(msgs, AT_TOPIC, "/force_plate/wrench", words=["no messages on this topic",
                                                                    "/joint_states"])
        bag = self.bag(self.good())
        self.expect_bag_error(["--urdf", self.leg, "--bag", bag, "--joint-states", "js"], AT_TOPIC,
                              "/js", words=["no messages on this topic"])
        self.expect_bag_error(["--urdf", self.leg, "--bag", bag, "--joint-states", "/force_plate/wrench"],
                              AT_TOPIC, "/force_plate/wrench", words=["expected sensor_msgs/JointState"])

    def test_joint_missing_from_every_message(self):
        msgs = [m for m in self.good() if m[0] != "/joint_states"]
        msgs += state_stream(self.s, JOINTS[:2])
        self.run_bad(msgs, AT_TOPIC, "/joint_states", words=["'ankle_joint'", "none of the 87"])

    def test_joint_missing_from_some_messages(self):
        def drop(m):
            m.name, m.position = m.name[:2], m.position[:2]
        msg = self.run_bad(self.edit("/joint_states", 5, drop), AT_STAMP, "/joint_states",
                           stamp(self.s["time"][5]), ["'ankle_joint' is missing from this message"])
        self.assertIn("it is in others", msg)

    def test_unknown_frame(self):
        def rename(m):
            m.header.frame_id = "plate_typo"
        self.run_bad(self.edit("/force_plate/wrench", 3, rename), AT_STAMP, "/force_plate/wrench",
                     stamp(self.w["time"][3]), ["'plate_typo'", "neither a link", "tf"])

    def test_frame_not_in_tf_at_the_stamp(self):
        # a plate on /tf only from 0.2 s on: earlier wrenches cannot be placed
        msgs = [m for m in self.good() if m[0] != "/tf_static"]
        for t in np.arange(0.2, 0.9, 0.01):
            msgs.append(("/tf", TFMessage([transform(stamp(t), "hip", "force_plate", PLATE_Q, PLATE_P)])))
        self.run_bad(msgs, AT_STAMP, "/force_plate/wrench", stamp(0.0), ["'force_plate'", "extrapolation"])

    def test_empty_frame(self):
        def empty(m):
            m.header.frame_id = ""
        self.run_bad(self.edit("/force_plate/wrench", 0, empty), AT_STAMP, "/force_plate/wrench",
                     stamp(0.0), ["frame_id is empty"])

    def test_time_backwards_and_duplicate(self):
        for topic, times in (("/joint_states", self.s["time"]), ("/force_plate/wrench", self.w["time"])):
            def back(m):
                m.header.stamp = stamp(times[9] - 0.5 * (times[1] - times[0]))
            self.run_bad(self.edit(topic, 10, back), AT_STAMP, topic,
                         stamp(times[9] - 0.5 * (times[1] - times[0])), ["time goes backwards"])

            def dup(m):
                m.header.stamp = stamp(times[9])
            self.run_bad(self.edit(topic, 10, dup), AT_STAMP, topic, stamp(times[9]), ["duplicate stamp"])

    def test_zero_stamp(self):
        def zero(m):
            m.header.stamp = rospy.Time(0)
        self.run_bad(self.edit("/joint_states", 0, zero), AT_STAMP, "/joint_states", rospy.Time(0),
                     ["header.stamp is 0"])

    def test_non_finite(self):
        def nan_q(m):
            m.position = [m.position[0], float("nan"), m.position[2]]
        self.run_bad(self.edit("/joint_states", 7, nan_q), AT_STAMP, "/joint_states",
                     stamp(self.s["time"][7]), ["position of joint 'knee_joint' is nan"])

        def inf_f(m):
            m.wrench.force.y = float("inf")
        self.run_bad(self.edit("/force_plate/wrench", 7, inf_f), AT_STAMP, "/force_plate/wrench",
                     stamp(self.w["time"][7]), ["wrench.force.y is inf"])

        def nan_v(m):
            m.velocity = [0.0, 0.0, float("-inf")]
        self.run_bad(self.edit("/joint_states", 2, nan_v), AT_STAMP, "/joint_states",
                     stamp(self.s["time"][2]), ["velocity of joint 'ankle_joint' is -inf"])

    def test_length_mismatch(self):
        def short(m):
            m.position = m.position[:2]
        self.run_bad(self.edit("/joint_states", 4, short), AT_STAMP, "/joint_states",
                     stamp(self.s["time"][4]), ["3 names but 2 positions"])

    def test_non_uniform_sampling_located_by_stamp(self):
        # found by the shared analysis, located by the bag's stamps
        msgs = [m for m in self.good() if not (m[0] == "/joint_states" and
                                               m[1].header.stamp == stamp(self.s["time"][40]))]
        self.run_bad(msgs, AT_STAMP, "/joint_states", stamp(self.s["time"][41]), ["uniform sampling"])

    def test_truncated_bag(self):
        good = self.bag(self.good(), "good.bag")
        with open(good, "rb") as f:
            data = f.read()
        os.remove(good)
        bad = self.path("cut.bag")
        with open(bad, "wb") as f:
            f.write(data[:len(data) // 2])
        msg = self.expect_bag_error(["--urdf", self.leg, "--bag", bad], None,
                                    words=["cannot read the bag", "rosbag reindex " + bad])
        self.assertTrue(msg.startswith("jk_analyze: " + bad + ": "), msg)

    def test_corrupt_record_header(self):
        # a field length past its record header: ros::Header::parse would
        # read past the buffer (fuzz_bag, regressions/bag/); checked first
        good = self.bag(self.good(), "good.bag")
        with open(good, "rb") as f:
            data = bytearray(f.read())
        at = data.find(b"\x04\x00\x00\x00op=\x02")  # a message record's op field
        self.assertGreater(at, 0)
        data[at:at + 4] = (900000).to_bytes(4, "little")
        bad = self.path("corrupt.bag")
        with open(bad, "wb") as f:
            f.write(data)
        os.remove(good)
        self.expect_bag_error(["--urdf", self.leg, "--bag", bad], None,
                              words=[bad + ": cannot read the bag: not a valid bag", "at byte"])

    def test_corrupt_length_field_in_a_message(self):
        # a JointState whose name count asks for 2^31 strings: refused before
        # roscpp's deserializer would size a vector by it
        good = self.bag(self.good(), "good.bag")
        with open(good, "rb") as f:
            data = bytearray(f.read())
        names = b"".join(len(j).to_bytes(4, "little") + j.encode() for j in JOINTS)
        at = data.find((3).to_bytes(4, "little") + names)
        self.assertGreater(at, 0)
        data[at:at + 4] = (2 ** 31).to_bytes(4, "little")
        bad = self.path("corrupt.bag")
        with open(bad, "wb") as f:
            f.write(data)
        os.remove(good)
        self.expect_bag_error(["--urdf", self.leg, "--bag", bad], AT_TOPIC, "/joint_states",
                              words=["is corrupt: its length fields exceed"])

    def test_unindexed_bag(self):
        # a recording killed before it closed: chunks on disk, no index
        path = self.path("active.bag")
        b = write_bag(path, self.good(), close=False)
        b._file.flush()
        copy = self.path("killed.bag")
        with open(path, "rb") as f, open(copy, "wb") as g:
            g.write(f.read())
        b.close()
        os.remove(path)
        self.expect_bag_error(["--urdf", self.leg, "--bag", copy], None,
                              words=[copy + ": the bag has no index", "rosbag reindex " + copy])
        # and what it says works
        subprocess.run(["rosbag", "reindex", "-q", copy], check=True, capture_output=True)
        os.remove(self.path("killed.orig.bag"))
        rc, _, err = self.run_tool("--urdf", self.leg, "--bag", copy, "--gravity", GRAVITY, "--out",
                                   self.path("o.csv"))
        self.assertEqual(rc, 0, err)

    def test_not_a_bag(self):
        for content in (b"", b"time,q:hip_joint\n0,0\n", b"#ROSBAG V2.0\n" + b"\x00" * 3):
            path = self.path("not.bag")
            with open(path, "wb") as f:
                f.write(content)
            self.expect_bag_error(["--urdf", self.leg, "--bag", path], None,
                                  words=[path + ": "])
            os.remove(path)
        self.expect_bag_error(["--urdf", self.leg, "--bag", self.path("absent.bag")], None,
                              words=["cannot open: No such file"])

    def test_existing_outputs_kept_on_error(self):
        out, out_bag = self.path("keep.csv"), self.path("keep.bag")
        for p in (out, out_bag):
            with open(p, "w") as f:
                f.write("old\n")
        msgs = [m for m in self.good() if m[0] != "/force_plate/wrench"]
        bag = self.bag(msgs)
        rc, _, _ = self.run_tool("--urdf", self.leg, "--bag", bag, "--wrench", "force_plate/wrench=foot",
                                 "--out", out, "--out-bag", out_bag)
        self.assertEqual(rc, 1)
        for p in (out, out_bag):
            with open(p) as f:
                self.assertEqual(f.read(), "old\n")
        self.assertEqual(sorted(os.listdir(self.dir)), ["keep.bag", "keep.csv", "trial.bag"])

    def test_bad_command_lines(self):
        bag = self.bag(self.good())
        for args, words in [
                (["--bag", bag, "--states", self.states_csv], "--bag replaces"),
                (["--states", self.states_csv, "--wrench", "a=foot"], "--wrench needs --bag"),
                (["--states", self.states_csv, "--out-bag", "x.bag"], "--out-bag needs --bag"),
                (["--bag", bag, "--wrench", "a"], "TOPIC=LINK"),
                (["--bag", bag, "--wrench", "a=foot", "--wrench", "/a=shank"], "given twice"),
                (["--bag", bag, "--out-bag", bag], "overwrite the input"),
        ]:
            rc, _, err = self.run_tool("--urdf", self.leg, *args)
            self.assertEqual(rc, 2, err)
            self.assertIn(words, err)


class SimulatorBagTest(BagTest):
    def error_against_truth(self, name, *args):
        """jk_analyze on data/NAME (node yaml config/demo_leg3.yaml, ARGS
        added) against the bag's /true_efforts: the RMS error per joint in
        N m, and each joint's peak true effort."""
        sim = os.path.join(base.SRC, "data", name)
        out = self.path(name + ".csv")
        rc, _, err = self.run_tool("--urdf", self.leg, "--bag", sim, "--params",
                                   os.path.join(base.SRC, "config", "demo_leg3.yaml"), *args, "--out", out)
        self.assertEqual(rc, 0, err)
        _, cols = read_csv(out)
        truth, t0 = {}, None
        with rosbag.Bag(sim) as b:
            for topic, m, _ in b.read_messages(topics=["/joint_states", "/true_efforts"]):
                if topic == "/joint_states" and t0 is None:
                    t0 = m.header.stamp
                if topic == "/true_efforts":
                    truth[m.header.stamp.to_nsec()] = dict(zip(m.name, m.effort))
        rms, peak = {}, {}
        for j in JOINTS:
            true = np.array([truth[t0.to_nsec() + int(round(t * 1e9))][j] for t in cols["time"]])
            rms[j] = np.sqrt(np.mean((cols["tau:" + j] - true) ** 2))
            peak[j] = np.max(np.abs(true))
        return rms, peak

    def test_against_the_simulators_true_efforts(self):
        """data/leg3_sim.bag: the simulator's walk (1 kHz joint states with
        velocities, a force plate on /tf_static) and the efforts it applied.
        Unfiltered, positions differentiated twice by central differences:
        the error is the O(h^2) difference error, except around heel strikes,
        where the contact force steps within 1 ms and a central difference
        spreads the step in acceleration over 2 ms (the largest errors, tens
        of N m for a sample or two). Bound: RMS below 3 % of each joint's
        peak effort (measured: 1.9 / 1.4 / 0.8 %)."""
        rms, peak = self.error_against_truth("leg3_sim.bag")
        for j in JOINTS:
            self.assertLess(rms[j], 0.03 * peak[j], j)

    def test_moving_hip_against_the_simulators_true_efforts(self):
        """data/leg3_sim_moving_hip.bag: the same walk with the hip rising and
        falling 4.7 cm twice a stride (config/sim_leg3_moving_hip.yaml), world
        -> hip on /tf at every sample. With --world-frame world the hip's
        motion from the bag's tf enters the dynamics: the same bound as the
        fixed hip's, 3 % of each joint's peak (measured: 1.5 / 1.4 / 0.7 %).
        Without it the hip's acceleration (up to 3 m/s^2) is missed and the
        hip's error doubles (measured 3.0 %, 2.0x): asserted > 1.5x, so that
        a base motion read but not used fails."""
        rms, peak = self.error_against_truth("leg3_sim_moving_hip.bag", "--world-frame", "world")
        for j in JOINTS:
            self.assertLess(rms[j], 0.03 * peak[j], j)
        fixed, _ = self.error_against_truth("leg3_sim_moving_hip.bag")
        self.assertGreater(fixed["hip_joint"], 1.5 * rms["hip_joint"])
        # --cutoff auto with the moving base: the root's coordinates that do
        # not move (x, z, the quaternion) are left out of the residual
        # analysis, which otherwise chose its floor, 0.4 Hz (37 % at the
        # hip); on this noise-free trial the cutoff is then high (measured
        # 164.5 Hz) and the error as unfiltered (measured 1.0 / 1.0 / 0.5 %)
        auto, _ = self.error_against_truth("leg3_sim_moving_hip.bag", "--world-frame", "world",
                                           "--cutoff", "auto")
        for j in JOINTS:
            self.assertLess(auto[j], 0.03 * peak[j], j)


if __name__ == "__main__":
    sys.exit(base.main(__name__))
