#!/usr/bin/python3
"""End-to-end tests of jk_analyze's gait reports (--gait, --report,
--conventions, --sto), scripts/plot_gait.py and scripts/pool_cycles.py.

Usage: /usr/bin/python3 test/test_gait.py PATH/TO/jk_analyze SOURCE_DIR [--junit OUT.xml]

Oracles, never the tool itself: force signals drawn as polylines whose
threshold crossings are solved here in closed form; the true events that
scripts/make_walking_trial.py computes from its noise-free force; numpy's
interpolation, means and SDs on jk_analyze's own --out columns; work and
peaks on a fine grid; signs from static poses held against gravity (which
way a muscle moment must act); an independent reader of the .sto format.
"""
import csv
import os
import shutil
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import test_jk_analyze as base  # noqa: E402  (runner, CSV helpers)

Y_UP = "0,-9.81,0"  # leg3.urdf is drawn in x-y with y up
PLATE_HZ = 1000.0


def read_csv(path):
    """(header, list of row dicts), cells as text."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], [dict(zip(rows[0], r)) for r in rows[1:]]


def numeric(path):
    header, rows = read_csv(path)
    return {h: np.array([float(r[h]) for r in rows]) for h in header}


def polyline_crossings(bt, bf, level):
    """Times where the polyline through (bt, bf) crosses level: rising
    (strike) and falling (off), solved segment by segment."""
    out = []
    for k in range(1, len(bt)):
        f0, f1 = bf[k - 1], bf[k]
        if (f0 < level) != (f1 < level):
            out.append((bt[k - 1] + (level - f0) / (f1 - f0) * (bt[k] - bt[k - 1]),
                        "strike" if f1 > f0 else "off"))
    return out


class GaitTest(base.AnalyzeTest):
    def leg3(self):
        return self.urdf("leg3.urdf")

    def still_states(self, end, joints=("hip_joint", "knee_joint", "ankle_joint"), q=None,
                     name="states.csv"):
        """100 Hz states of a still model (q given per joint, default 0)."""
        t = np.arange(round(end * 100) + 1) / 100.0
        cols = [("time", t)]
        for j in joints:
            cols.append(("q:" + j, np.full_like(t, (q or {}).get(j, 0.0))))
            cols.append(("qd:" + j, np.zeros_like(t)))
            cols.append(("qdd:" + j, np.zeros_like(t)))
        path = self.path(name)
        base.write_csv(path, cols)
        return path

    def plate(self, end, forces, axis="fy", name="plate.csv"):
        """1 kHz plate: forces {link: (breakpoint times, values)} along axis;
        breakpoints on sample times, so the samples' linear interpolant is
        the polyline itself."""
        t = np.arange(round(end * PLATE_HZ) + 1) / PLATE_HZ
        cols = [("time", t)]
        for link, (bt, bf) in forces.items():
            for a in ("fx", "fy", "fz"):
                cols.append(("%s:%s" % (a, link),
                             np.interp(t, bt, bf) if a == axis else np.zeros_like(t)))
        path = self.path(name)
        base.write_csv(path, cols)
        return path

    def gait(self, states, plate, *more, urdf=None, report="report", plot=False, env=None,
             gravity=Y_UP, filtered=False):
        """Runs a --gait analysis; expects success; returns the report dir."""
        d = self.path(report)
        args = ["--urdf", urdf or self.leg3(), "--states", states, "--wrenches", plate,
                "--gravity", gravity, "--report", d, "--out", self.path("out.csv")] + list(more)
        if not filtered:
            args.append("--no-filter")
        if not plot:
            args.append("--no-plot")
        rc, stdout, stderr = self.run_tool(*args, env=env)
        self.assertEqual(rc, 0, stderr)
        self.assertEqual(stdout, "")
        return d

    def events(self, d, link=None):
        _, rows = read_csv(os.path.join(d, "events.csv"))
        return [(float(r["time"]), r["event"]) for r in rows if link in (None, r["link"])]

    def walking(self, *more, report="walk", filtered=True, plot=False, states=None, plate=None):
        data = os.path.join(base.SRC, "data")
        d = self.path(report)
        args = ["--urdf", self.leg3(), "--gravity", Y_UP,
                "--states", states or os.path.join(data, "leg3_walk_states.csv"),
                "--wrenches", plate or os.path.join(data, "leg3_walk_wrenches.csv"),
                "--gait", "foot", "--report", d, "--out", self.path(report + "_out.csv")]
        args += list(more) + ([] if filtered else ["--no-filter"]) + ([] if plot else ["--no-plot"])
        rc, stdout, stderr = self.run_tool(*args)
        self.assertEqual(rc, 0, stderr)
        return d, base.parse_csv(open(self.path(report + "_out.csv")).read())[1]

    def assert_no_report(self, d):
        """Neither DIR nor a temporary beside it exists."""
        self.assertFalse(os.path.exists(d), d)
        parent, name = os.path.split(d)
        self.assertEqual([n for n in os.listdir(parent) if n.startswith(name)], [])


# three trapezoid stances, 600 N, on samples; strides from 0.21 s
STANCES = [(0.210, 0.260, 0.800, 0.850), (1.205, 1.255, 1.810, 1.862),
           (2.230, 2.290, 2.790, 2.850), (3.200, 3.250, 3.700, 3.760)]


def trapezoids(stances, peak=600.0):
    bt, bf = [0.0], [0.0]
    for a, b, c, d in stances:
        bt += [a, b, c, d]
        bf += [0.0, peak, peak, 0.0]
    return bt + [4.0], bf + [0.0]


class EventTest(GaitTest):
    def test_events_at_known_crossings(self):
        """Strike and off at the polyline's 20 N crossings, to rounding:
        interpolated between plate samples, far inside one sample (1 ms)."""
        bt, bf = trapezoids(STANCES)
        d = self.gait(self.still_states(4.0), self.plate(4.0, {"foot": (bt, bf)}), "--gait", "foot")
        got = self.events(d)
        want = polyline_crossings(bt, bf, 20.0)
        self.assertEqual([e for _, e in got], [e for _, e in want])
        np.testing.assert_allclose([t for t, _ in got], [t for t, _ in want], rtol=0, atol=1e-12)
        # the crossings are between samples, not on them
        self.assertTrue(any(abs(t * PLATE_HZ - round(t * PLATE_HZ)) > 0.1 for t, _ in got))

    def test_threshold_option_and_up_axis(self):
        bt, bf = trapezoids(STANCES)
        d = self.gait(self.still_states(4.0), self.plate(4.0, {"foot": (bt, bf)}), "--gait", "foot",
                      "--threshold", "100", "--hysteresis", "10")
        want = polyline_crossings(bt, bf, 100.0)
        np.testing.assert_allclose([t for t, _ in self.events(d)], [t for t, _ in want], atol=1e-12)
        # up is opposite to gravity: with gravity along -z the same force on y is no contact
        rc, _, stderr = self.run_tool(
            "--urdf", self.leg3(), "--states", self.still_states(4.0), "--wrenches",
            self.plate(4.0, {"foot": (bt, bf)}), "--no-filter", "--gait", "foot", "--report",
            self.path("r"), "--no-plot")
        self.assertEqual(rc, 1, stderr)
        self.assertIn("no stride to report (0 foot strike(s)", stderr)

    def test_walking_trial_events_vs_truth(self):
        """The bundled walking trial (noisy, filtered analysis): every event
        within one plate sample of the true crossing of the noise-free
        force; 6 complete strides, the partial ones at both ends counted."""
        d, _ = self.walking()
        _, truth = read_csv(os.path.join(base.SRC, "data", "leg3_walk_events.csv"))
        got = self.events(d)
        self.assertEqual([e for _, e in got], [r["event"] for r in truth])
        err = np.abs(np.array([t for t, _ in got]) - [float(r["time"]) for r in truth])
        self.assertLess(err.max(), 1 / PLATE_HZ, err)
        _, summary = read_csv(os.path.join(d, "summary.csv"))
        self.assertEqual((summary[0]["accepted"], summary[0]["rejected"], summary[0]["incomplete"]),
                         ("6", "0", "2"))

    def test_hysteresis_against_chatter(self):
        """A strike whose force chatters around 20 N (22, 17, 23, 18 N on
        consecutive samples) is one strike with the 5 N hysteresis, at the
        last rise through 20 N before 25 N; without hysteresis (and no
        minimum durations) the chatter is four events more."""
        bt = [0, 0.299, 0.300, 0.301, 0.302, 0.303, 0.350, 0.8, 0.85, 1.3, 1.35, 1.8, 1.85, 2.5]
        bf = [0, 0, 22, 17, 23, 18, 600, 600, 0, 0, 600, 600, 0, 0]
        states, plate = self.still_states(2.5), self.plate(2.5, {"foot": (bt, bf)})
        d = self.gait(states, plate, "--gait", "foot", "--min-stance", "0", "--min-swing", "0")
        crossings = polyline_crossings(bt, bf, 20.0)
        want = [crossings[4]] + crossings[5:]  # the first four are chatter
        np.testing.assert_allclose([t for t, _ in self.events(d)], [t for t, _ in want], atol=1e-12)
        raw = self.gait(states, plate, "--gait", "foot", "--hysteresis", "0", "--min-stance", "0",
                        "--min-swing", "0", report="raw")
        np.testing.assert_allclose([t for t, _ in self.events(raw)], [t for t, _ in crossings],
                                   atol=1e-12)

    def test_min_stance_and_min_swing(self):
        """A 30 ms spike in swing (a kick of the plate) and a 40 ms unloading
        in stance: gone with the 0.1 s defaults, events with 0 s."""
        bt = [0, 0.3, 0.35, 0.8, 0.85, 1.0, 1.01, 1.03, 1.04, 1.3, 1.35, 1.55, 1.56, 1.6, 1.61,
              1.8, 1.85, 2.3, 2.35, 2.8, 2.85, 3.0]
        bf = [0, 0, 600, 600, 0, 0, 100, 100, 0, 0, 600, 600, 0, 0, 600, 600, 0, 0, 600, 600, 0, 0]
        states, plate = self.still_states(3.0), self.plate(3.0, {"foot": (bt, bf)})
        crossings = polyline_crossings(bt, bf, 20.0)
        d = self.gait(states, plate, "--gait", "foot")
        keep = [0, 1, 4, 7, 8, 9]  # not the spike (2, 3), not the unloading (5, 6)
        np.testing.assert_allclose([t for t, _ in self.events(d)],
                                   [crossings[k][0] for k in keep], atol=1e-12)
        d0 = self.gait(states, plate, "--gait", "foot", "--min-stance", "0", "--min-swing", "0",
                       report="r0")
        self.assertEqual(len(self.events(d0)), len(crossings))


def quat_matrix(x, y, z, w):
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


class SimulatorTrialTest(GaitTest):
    def bag_to_csv(self):
        """data/leg3_sim.bag (jk_simulator, 1 kHz, a plate on tf_static) as
        the CSV pair: positions, and the plate's wrench in the world (its
        force, its moment about the plate origin, that origin as the point).
        Header stamps are the time base."""
        import rosbag
        states, plate = [], []
        with rosbag.Bag(os.path.join(base.SRC, "data", "leg3_sim.bag")) as bag:
            for topic, msg, _ in bag.read_messages(topics=["/tf_static"]):
                (tr,) = [x for x in msg.transforms if x.child_frame_id == "force_plate"]
                self.assertEqual(tr.header.frame_id, "hip")  # leg3's root: the world
                r = tr.transform.rotation
                R = quat_matrix(r.x, r.y, r.z, r.w)
                o = tr.transform.translation
                origin = [o.x, o.y, o.z]
            for topic, msg, _ in bag.read_messages(topics=["/joint_states", "/force_plate/wrench"]):
                t = msg.header.stamp.to_sec()
                if topic == "/joint_states":
                    q = dict(zip(msg.name, msg.position))
                    states.append([t] + [q[j] for j in ("hip_joint", "knee_joint", "ankle_joint")])
                else:
                    self.assertEqual(msg.header.frame_id, "force_plate")
                    f = R @ [msg.wrench.force.x, msg.wrench.force.y, msg.wrench.force.z]
                    m = R @ [msg.wrench.torque.x, msg.wrench.torque.y, msg.wrench.torque.z]
                    plate.append([t] + list(f) + origin + list(m))
        t0 = states[0][0]  # seconds since the start keep every digit of a 1 kHz stamp
        paths = []
        for name, head, rows in (("sim_states.csv", ["time", "q:hip_joint", "q:knee_joint",
                                                     "q:ankle_joint"], states),
                                 ("sim_plate.csv", ["time"] + [a + ":foot" for a in (
                                     "fx", "fy", "fz", "px", "py", "pz", "mx", "my", "mz")], plate)):
            a = np.array(rows)
            a[:, 0] -= t0
            base.write_csv(self.path(name), [(h, a[:, k]) for k, h in enumerate(head)])
            paths.append(self.path(name))
        return paths

    def test_strikes_at_the_simulated_contact_onsets(self):
        """The simulator's contact force is exactly 0 out of contact: every
        foot strike lies within one plate sample before the first loaded
        sample (the impact's damping takes the force past 20 N within that
        sample); every foot off precedes the first unloaded sample by the
        time the force takes from 20 N to 0 (about 4 ms at this unloading)."""
        states, plate = self.bag_to_csv()
        d = self.gait(states, plate, "--gait", "foot", filtered=True)
        p = numeric(plate)
        loaded = p["fy:foot"] > 0
        edges = np.nonzero(np.diff(loaded.astype(int)))[0] + 1
        onsets = [p["time"][k] for k in edges if loaded[k]]
        ends = [p["time"][k] for k in edges if not loaded[k]]
        ev = self.events(d)
        strikes = [t for t, e in ev if e == "strike"]
        offs = [t for t, e in ev if e == "off"]
        self.assertEqual(len(strikes), len(onsets))
        self.assertEqual(len(offs), len(ends))
        lead = np.array(onsets) - strikes
        self.assertTrue(((lead > 0) & (lead < 1 / PLATE_HZ)).all(), lead)
        lead_off = np.array(ends) - offs
        self.assertTrue(((lead_off > 0) & (lead_off < 0.01)).all(), lead_off)
        _, summary = read_csv(os.path.join(d, "summary.csv"))
        self.assertEqual((summary[0]["accepted"], summary[0]["incomplete"]), ("5", "2"))

    def test_strikes_at_the_moving_hip_contact_onsets(self):
        """The same on data/leg3_sim_moving_hip.bag read directly (--bag,
        the hip's motion from its tf): the plate is fixed in the world while
        the hip rises and falls, and the events still lie within one plate
        sample before the first loaded sample and within 10 ms before the
        first unloaded one."""
        import rosbag
        bag = os.path.join(base.SRC, "data", "leg3_sim_moving_hip.bag")
        t0, stamps, fz = None, [], []
        with rosbag.Bag(bag) as b:
            for topic, msg, _ in b.read_messages(topics=["/joint_states", "/force_plate/wrench"]):
                if topic == "/joint_states":
                    t0 = t0 or msg.header.stamp
                else:
                    stamps.append(msg.header.stamp)
                    fz.append(msg.wrench.force.z)  # along the plate's normal
        t = np.array([(s - t0).to_sec() for s in stamps])
        loaded = np.array(fz) > 0
        edges = np.nonzero(np.diff(loaded.astype(int)))[0] + 1
        onsets = [t[k] for k in edges if loaded[k]]
        ends = [t[k] for k in edges if not loaded[k]]
        d = self.path("moving")
        rc, _, err = self.run_tool("--urdf", self.leg3(), "--bag", bag, "--wrench",
                                   "/force_plate/wrench=foot", "--gravity", Y_UP, "--world-frame",
                                   "world", "--gait", "foot", "--report", d, "--no-plot", "--out",
                                   self.path("moving.csv"))
        self.assertEqual(rc, 0, err)
        ev = self.events(d)
        strikes = [x for x, e in ev if e == "strike"]
        offs = [x for x, e in ev if e == "off"]
        self.assertEqual((len(strikes), len(offs)), (len(onsets), len(ends)))
        lead = np.array(onsets) - strikes
        self.assertTrue(((lead > 0) & (lead < 1 / PLATE_HZ)).all(), lead)
        lead_off = np.array(ends) - offs
        self.assertTrue(((lead_off > 0) & (lead_off < 0.01)).all(), lead_off)


class NormaliseTest(GaitTest):
    def one_stride(self):
        """Smooth motion (every joint q = a + b t + c t^2, derivatives given)
        with one complete stride between 1 s and 2.3 s, partial ones around."""
        t = np.arange(301) / 100.0
        cols = [("time", t)]
        for k, j in enumerate(("hip_joint", "knee_joint", "ankle_joint")):
            a, b, c = 0.1 * k, 0.3 - 0.2 * k, 0.05 + 0.1 * k
            cols += [("q:" + j, a + b * t + c * t * t), ("qd:" + j, b + 2 * c * t),
                     ("qdd:" + j, np.full_like(t, 2 * c))]
        states = self.path("states.csv")
        base.write_csv(states, cols)
        # loaded at the start: the trial begins in the stance before
        bt = [0, 0.35, 0.4, 1.0, 1.04, 1.6, 1.65, 2.3, 2.34, 2.9, 2.95, 3.0]
        bf = [600, 600, 0, 0, 600, 600, 0, 0, 600, 600, 0, 0]
        return states, self.plate(3.0, {"foot": (bt, bf)})

    def test_resampled_by_linear_interpolation(self):
        states, plate = self.one_stride()
        d = self.gait(states, plate, "--gait", "foot", "--points", "51")
        out = numeric(self.path("out.csv"))
        cyc = numeric(os.path.join(d, "cycle.csv"))
        _, strides = read_csv(os.path.join(d, "strides.csv"))
        self.assertEqual(len(strides), 1)
        s, e = float(strides[0]["start"]), float(strides[0]["end"])
        np.testing.assert_allclose(cyc["percent"], np.linspace(0, 100, 51), atol=1e-12)
        u = s + (e - s) * cyc["percent"] / 100.0
        for name in out:
            if name.split(":")[0] in ("tau", "power", "q", "qd"):
                np.testing.assert_allclose(cyc["mean:" + name], np.interp(u, out["time"], out[name]),
                                           rtol=1e-12, atol=1e-12, err_msg=name)
                np.testing.assert_array_equal(cyc["sd:" + name], 0.0)  # one stride
        # linear in time, not the exact curve (which differs by up to h^2 q''/8)
        exact = 0.0 + 0.3 * u + 0.05 * u * u
        self.assertGreater(np.abs(cyc["mean:q:hip_joint"] - exact).max(), 1e-7)
        _, summary = read_csv(os.path.join(d, "summary.csv"))
        self.assertEqual((summary[0]["accepted"], summary[0]["incomplete"]), ("1", "2"))

    def test_peaks_and_work_of_the_stride(self):
        """Peaks (value and % of cycle) and positive and negative work
        against a 200 000-point grid of the linearly interpolated curve."""
        states, plate = self.one_stride()
        d = self.gait(states, plate, "--gait", "foot", "--mass", "70")
        out = numeric(self.path("out.csv"))
        _, rows = read_csv(os.path.join(d, "strides.csv"))
        r = rows[0]
        s, off, e = float(r["start"]), float(r["off"]), float(r["end"])
        self.assertAlmostEqual(float(r["duration"]), e - s, places=12)
        self.assertAlmostEqual(float(r["stance_percent"]), 100 * (off - s) / (e - s), places=10)
        grid = np.linspace(s, e, 200001)
        for j in ("hip_joint", "knee_joint", "ankle_joint"):
            for q in ("tau", "power"):
                y = np.interp(grid, out["time"], out[q + ":" + j]) / 70.0
                # grid step 6.5e-6 s: value within slope * step, place within a step
                for x, k in (("max", np.argmax(y)), ("min", np.argmin(y))):
                    self.assertAlmostEqual(float(r["%s_%s:%s" % (q, x, j)]), y[k], delta=1e-4)
                    self.assertAlmostEqual(float(r["%s_%s_percent:%s" % (q, x, j)]),
                                           100 * (grid[k] - s) / (e - s), delta=0.01)
            p = np.interp(grid, out["time"], out["power:" + j]) / 70.0
            pos, neg = np.trapz(np.maximum(p, 0), grid), np.trapz(np.minimum(p, 0), grid)
            self.assertAlmostEqual(float(r["work_positive:" + j]), pos, delta=1e-6 + 1e-6 * abs(pos))
            self.assertAlmostEqual(float(r["work_negative:" + j]), neg, delta=1e-6 + 1e-6 * abs(neg))

    def test_cycle_mean_sd_against_numpy(self):
        """cycle.csv against numpy on the per-stride curves resampled from
        --out (101 points, sample SD), on the walking trial."""
        d, out = self.walking()
        cyc = numeric(os.path.join(d, "cycle.csv"))
        _, strides = read_csv(os.path.join(d, "strides.csv"))
        for name in out:
            if name.split(":")[0] not in ("tau", "power", "q", "qd"):
                continue
            curves = np.array([np.interp(float(r["start"]) + (float(r["end"]) - float(r["start"]))
                                         * np.linspace(0, 1, 101), out["time"], out[name])
                               for r in strides])
            scale = max(1.0, np.abs(curves).max())
            np.testing.assert_allclose(cyc["mean:" + name], curves.mean(axis=0), rtol=0,
                                       atol=1e-12 * scale, err_msg=name)
            np.testing.assert_allclose(cyc["sd:" + name], curves.std(axis=0, ddof=1), rtol=0,
                                       atol=1e-12 * scale, err_msg=name)
            self.assertGreater(cyc["sd:" + name].max(), 0, name)
        self.assertNotIn("mean:qdd:hip_joint", cyc)

    def test_mass_and_units(self):
        d1, _ = self.walking(report="si")
        d2, _ = self.walking("--mass", "70", report="kg")
        a, b = numeric(os.path.join(d1, "cycle.csv")), numeric(os.path.join(d2, "cycle.csv"))
        for name in a:
            k = 70.0 if name.split(":")[1:2] in (["tau"], ["power"]) else 1.0
            np.testing.assert_allclose(b[name] * k, a[name], rtol=1e-13, atol=1e-13, err_msg=name)
        units = {}
        for d in (d1, d2):
            _, rows = read_csv(os.path.join(d, "units.csv"))
            units[d] = {(r["file"], r["column"]): r["unit"] for r in rows}
        self.assertEqual(units[d1][("cycle.csv", "mean:tau:knee_joint")], "N m")
        self.assertEqual(units[d2][("cycle.csv", "mean:tau:knee_joint")], "N m/kg")
        self.assertEqual(units[d2][("cycle.csv", "sd:power:knee_joint")], "W/kg")
        self.assertEqual(units[d2][("cycle.csv", "mean:q:knee_joint")], "rad")
        self.assertEqual(units[d2][("strides.csv", "work_positive:ankle_joint")], "J/kg")
        self.assertEqual(units[d2][("strides.csv", "tau_max_percent:ankle_joint")], "%")
        # every column of every report file has its unit (or is text)
        for f in ("cycle.csv", "strides.csv", "events.csv", "summary.csv"):
            header, _ = read_csv(os.path.join(d2, f))
            text = {"link", "event", "status", "reason", "accepted", "rejected", "incomplete"}
            self.assertEqual([h for h in header if h not in text and (f, h) not in units[d2]], [])

    def test_prismatic_units(self):
        urdf = self.path("slider.urdf")
        with open(urdf, "w") as f:
            f.write("""<robot name="slider"><link name="base"/>
  <link name="foot"><inertial><mass value="2"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="foot"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="100" velocity="1"/></joint></robot>""")
        bt, bf = trapezoids(STANCES)
        d = self.gait(self.still_states(4.0, joints=("slide",)),
                      self.plate(4.0, {"foot": (bt, bf)}, axis="fz"), "--gait", "foot",
                      "--mass", "2", urdf=urdf, gravity="0,0,-9.81")
        _, rows = read_csv(os.path.join(d, "units.csv"))
        units = {(r["file"], r["column"]): r["unit"] for r in rows}
        self.assertEqual(units[("cycle.csv", "mean:tau:slide")], "N/kg")
        self.assertEqual(units[("cycle.csv", "mean:q:slide")], "m")
        # still, in swing at 90 % of every stride: the joint holds the weight alone
        cyc = numeric(os.path.join(d, "cycle.csv"))
        self.assertAlmostEqual(cyc["mean:tau:slide"][90], 9.81, places=9)


class RejectTest(GaitTest):
    def test_gap_rejected_with_reason_never_averaged(self):
        data = os.path.join(base.SRC, "data")
        with open(os.path.join(data, "leg3_walk_states.csv")) as f:
            lines = f.read().split("\n")
        # drop 2.80 s and 2.81 s (lines 282, 283): a 0.03 s step in stride 3
        with open(self.path("gap.csv"), "w") as f:
            f.write("\n".join(l for k, l in enumerate(lines) if k not in (281, 282)))
        d, out = self.walking(filtered=False, states=self.path("gap.csv"))
        _, rows = read_csv(os.path.join(d, "strides.csv"))
        self.assertEqual([r["status"] for r in rows], ["accepted"] * 2 + ["rejected"] + ["accepted"] * 3)
        self.assertEqual(rows[2]["reason"], "states gap of 0.03 s after 2.79 s (median step 0.01 s)")
        cyc = numeric(os.path.join(d, "cycle.csv"))
        curves = [np.interp(float(r["start"]) + (float(r["end"]) - float(r["start"]))
                            * np.linspace(0, 1, 101), out["time"], out["tau:knee_joint"])
                  for r in rows if r["status"] == "accepted"]
        np.testing.assert_allclose(cyc["mean:tau:knee_joint"], np.mean(curves, axis=0), atol=1e-10)
        _, summary = read_csv(os.path.join(d, "summary.csv"))
        self.assertEqual((summary[0]["accepted"], summary[0]["rejected"]), ("5", "1"))

    def test_overload_rejected(self):
        """--overload N: a stride with a plate force magnitude >= N inside."""
        d, _ = self.walking("--overload", "780")
        plate = numeric(os.path.join(base.SRC, "data", "leg3_walk_wrenches.csv"))
        mag = np.sqrt(plate["fx:foot"] ** 2 + plate["fy:foot"] ** 2 + plate["fz:foot"] ** 2)
        _, rows = read_csv(os.path.join(d, "strides.csv"))
        want = []
        for r in rows:
            inside = (plate["time"] >= float(r["start"])) & (plate["time"] <= float(r["end"]))
            want.append("rejected" if mag[inside].max() >= 780 else "accepted")
        self.assertEqual([r["status"] for r in rows], want)
        self.assertIn("rejected", want)
        self.assertIn("accepted", want)
        for r in rows:
            if r["status"] == "rejected":
                self.assertRegex(r["reason"], r"^plate overload: force [0-9.]+ N at [0-9.]+ s "
                                              r"\(--overload 780 N\)$")

    def test_all_rejected_is_an_error(self):
        rc, _, stderr = self.run_tool(
            "--urdf", self.leg3(), "--gravity", Y_UP,
            "--states", os.path.join(base.SRC, "data", "leg3_walk_states.csv"),
            "--wrenches", os.path.join(base.SRC, "data", "leg3_walk_wrenches.csv"),
            "--gait", "foot", "--overload", "100", "--report", self.path("r"),
            "--out", self.path("o.csv"))
        self.assertEqual(rc, 1, stderr)
        self.assertIn("6 complete stride(s), all rejected: plate overload", stderr)
        self.assert_no_report(self.path("r"))
        self.assertFalse(os.path.exists(self.path("o.csv")))


def held_pose_moments(test, urdf, q, conventions, gravity):
    """Efforts (through --sto, conventions applied) holding a still pose."""
    states = test.still_states(0.05, joints=list(q), q=q, name="pose.csv")
    sto = test.path("pose.sto")
    rc, _, stderr = test.run_tool("--urdf", urdf, "--states", states, "--no-filter",
                                  "--gravity", gravity, "--conventions", conventions,
                                  "--sto", sto, "--out", test.path("pose_out.csv"))
    test.assertEqual(rc, 0, stderr)
    return read_sto(sto)[2]


def read_sto(path):
    """Independent reader: (header dict, labels, {label: values})."""
    with open(path) as f:
        lines = f.read().split("\n")
    k = lines.index("endheader")
    head = dict(l.split("=", 1) for l in lines[1:k])
    head["name"] = lines[0]
    labels = lines[k + 1].split("\t")
    rows = [[float(x) for x in l.split("\t")] for l in lines[k + 2:] if l]
    return head, labels, {lab: np.array([r[c] for r in rows]) for c, lab in enumerate(labels)}


class ConventionsTest(GaitTest):
    def conventions(self, name):
        return os.path.join(base.SRC, "config", name)

    def test_leg3_signs_from_held_poses(self):
        """Holding a flexed hip, a flexed knee and a dorsiflexed ankle against
        gravity takes a flexor (dorsiflexor) muscle moment: positive in
        "hip flexion +, knee flexion +, ankle dorsiflexion +", internal."""
        conv = self.conventions("conventions_leg3.yaml")
        urdf = self.leg3()
        joints = ("hip_joint", "knee_joint", "ankle_joint")
        for joint, flexed, label in (("hip_joint", 0.3, "hip"), ("knee_joint", -0.5, "knee"),
                                     ("ankle_joint", 0.3, "ankle")):
            q = dict.fromkeys(joints, 0.0)
            q[joint] = flexed  # leg3: knee flexion is -q (see the yaml)
            tau = held_pose_moments(self, urdf, q, conv, Y_UP)
            self.assertGreater(tau[joint + "_moment"].min(), 1.0, label)

    def test_lower_limb_signs_from_held_poses(self):
        conv = self.conventions("conventions_lower_limb.yaml")
        urdf = self.urdf("lower_limb.urdf")
        import xml.etree.ElementTree as ET
        every = [j.get("name") for j in ET.parse(urdf).getroot().iter("joint")
                 if j.get("type") != "fixed"]
        for side in ("r", "l"):
            for joint in ("hip_flexion_" + side, "knee_angle_" + side, "ankle_angle_" + side):
                q = dict.fromkeys(every, 0.0)
                q[joint] = 0.4  # flexion, flexion, dorsiflexion by the yaml
                tau = held_pose_moments(self, urdf, q, conv, "0,0,-9.81")
                self.assertGreater(tau[joint + "_moment"].min(), 0.05, joint)

    def test_sign_flips_in_report_only(self):
        raw, out_raw = self.walking(report="raw")
        clin, out_clin = self.walking("--conventions", self.conventions("conventions_leg3.yaml"),
                                      report="clin")
        ext_yaml = self.path("external.yaml")
        with open(ext_yaml, "w") as f:
            f.write("joints:\n  knee_joint: {label: knee flexion, sign: -1, moment: external}\n"
                    "  ankle_joint: {moment: external}\n")
        ext, _ = self.walking("--conventions", ext_yaml, report="ext")
        for k in out_raw:  # --out stays in the URDF convention
            np.testing.assert_array_equal(out_raw[k], out_clin[k])
        a, b, c = (numeric(os.path.join(d, "cycle.csv")) for d in (raw, clin, ext))
        for name in a:
            stat, kind, joint = name.split(":") if ":" in name else (None, None, None)
            if stat is None:
                continue
            flip_clin = -1 if joint == "knee_joint" and kind in ("q", "qd", "tau") and stat == "mean" else 1
            np.testing.assert_allclose(b[name], flip_clin * a[name], rtol=0, atol=1e-12, err_msg=name)
            # external: the knee's angle flipped, its moment doubly (sign, sense);
            # the ankle's moment once; powers never
            if stat == "mean":
                flip_ext = {("knee_joint", "q"): -1, ("knee_joint", "qd"): -1,
                            ("ankle_joint", "tau"): -1}.get((joint, kind), 1)
                np.testing.assert_allclose(c[name], flip_ext * a[name], rtol=0, atol=1e-12,
                                           err_msg=name)
        _, joints = read_csv(os.path.join(clin, "joints.csv"))
        self.assertEqual([(r["joint"], r["label"], r["panel"], r["sign"]) for r in joints],
                         [("hip_joint", "hip flexion", "hip", "1"),
                          ("knee_joint", "knee flexion", "knee", "-1"),
                          ("ankle_joint", "ankle dorsiflexion", "ankle", "1")])
        # the walking trial's knee flexes in swing: positive once the sign is applied
        self.assertGreater(b["mean:q:knee_joint"][70], 0.9)

    def test_bad_yaml(self):
        cases = [("joints: [1, 2", ":1:", "end of sequence"),
                 ("joints:\n  nosuch: {sign: 1}\n", ":2:", "'nosuch' is not a moving joint"),
                 ("joints:\n  knee_joint: {sign: 2}\n", ":2:", "sign must be 1 or -1"),
                 ("joints:\n  knee_joint: {moment: sideways}\n", ":2:", "internal or external"),
                 ("joints:\n  knee_joint: {colour: red}\n", ":2:", "unknown key \"colour\""),
                 ("units: SI\n", ":1:", "unknown key \"units\""),
                 ("joints:\n  [a, b]: {sign: 1}\n", ":2:", "bad conversion"),
                 ("- a\n", ":1:", "expected a map")]
        for text, line, words in cases:
            path = self.path("bad.yaml")
            with open(path, "w") as f:
                f.write(text)
            rc, _, stderr = self.run_tool(
                "--urdf", self.leg3(), "--gravity", Y_UP,
                "--states", os.path.join(base.SRC, "data", "leg3_walk_states.csv"),
                "--wrenches", os.path.join(base.SRC, "data", "leg3_walk_wrenches.csv"),
                "--gait", "foot", "--report", self.path("r"), "--conventions", path,
                "--sto", self.path("o.sto"), "--out", self.path("o.csv"))
            self.assertEqual(rc, 1, text)
            self.assertEqual(stderr.count("\n"), 1, stderr)
            self.assertIn(path + line, stderr)
            self.assertIn(words, stderr)
            self.assert_no_report(self.path("r"))
            for f in ("o.sto", "o.csv"):
                self.assertFalse(os.path.exists(self.path(f)), f)


class StoTest(GaitTest):
    def test_sto_read_back(self):
        """Header counts, labels and every value against --out (17 digits:
        exact), in the URDF convention and with conventions."""
        data = os.path.join(base.SRC, "data")
        for conv, knee in ((None, 1), (os.path.join(base.SRC, "config", "conventions_leg3.yaml"), -1)):
            args = ["--urdf", self.leg3(), "--gravity", Y_UP,
                    "--states", os.path.join(data, "leg3_walk_states.csv"),
                    "--wrenches", os.path.join(data, "leg3_walk_wrenches.csv"),
                    "--sto", self.path("t.sto")] + (["--conventions", conv] if conv else [])
            _, out = self.analyze(*args)
            head, labels, cols = read_sto(self.path("t.sto"))
            self.assertEqual(head["name"], "Inverse Dynamics Generalized Forces")
            self.assertEqual((head["version"], head["inDegrees"]), ("1", "no"))
            self.assertEqual(labels, ["time", "hip_joint_moment", "knee_joint_moment",
                                      "ankle_joint_moment"])
            self.assertEqual(int(head["nColumns"]), len(labels))
            self.assertEqual(int(head["nRows"]), len(out["time"]))
            np.testing.assert_array_equal(cols["time"], out["time"])
            for j, s in (("hip_joint", 1), ("knee_joint", knee), ("ankle_joint", 1)):
                np.testing.assert_array_equal(cols[j + "_moment"], s * out["tau:" + j])

    def test_prismatic_is_force(self):
        _, labels, _ = read_sto(self.sto_of_gripper())
        self.assertTrue(any(l.endswith("_force") for l in labels), labels)

    def sto_of_gripper(self):
        urdf = os.path.join(base.SRC, "test", "urdf", "gripper_mimic.urdf")
        import xml.etree.ElementTree as ET
        joints = [j.get("name") for j in ET.parse(urdf).getroot().iter("joint")
                  if j.get("type") != "fixed" and j.find("mimic") is None]
        states = self.still_states(0.05, joints=joints, name="g.csv")
        rc, _, stderr = self.run_tool("--urdf", urdf, "--states", states, "--no-filter",
                                      "--sto", self.path("g.sto"), "--out", self.path("g.csv.out"))
        self.assertEqual(rc, 0, stderr)
        return self.path("g.sto")


class ReportTest(GaitTest):
    def test_figure_determinism_and_rerun_into_existing_dir(self):
        d, _ = self.walking("--mass", "70", "--conventions",
                            os.path.join(base.SRC, "config", "conventions_leg3.yaml"), plot=True)
        with open(os.path.join(d, "gait.png"), "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        self.assertEqual(sorted(os.listdir(d)), ["cycle.csv", "events.csv", "gait.png", "joints.csv",
                                                 "strides.csv", "summary.csv", "units.csv"])
        # the same on every run, the figure included
        again, _ = self.walking("--mass", "70", "--conventions",
                                os.path.join(base.SRC, "config", "conventions_leg3.yaml"),
                                plot=True, report="again")
        for name in os.listdir(d):
            with open(os.path.join(d, name), "rb") as f, open(os.path.join(again, name), "rb") as g:
                self.assertEqual(f.read(), g.read(), name)
        # again into the same directory, without the figure: no stale gait.png
        self.walking("--points", "11")
        self.assertNotIn("gait.png", os.listdir(d))
        self.assertEqual(len(numeric(os.path.join(d, "cycle.csv"))["percent"]), 11)
        self.assertEqual([n for n in os.listdir(self.dir) if ".tmp" in n], [])

    def test_plot_script_failures(self):
        """A missing or failing plot script: exit 1, no report, no --out."""
        fail = self.path("fail.py")
        with open(fail, "w") as f:
            f.write("import sys\nsys.exit('plot_gait.py: broken on purpose')\n")
        for script, words in ((self.path("missing.py"), "JK_PLOT_GAIT="), (fail, "failed (exit status 1)")):
            env = dict(os.environ, JK_PLOT_GAIT=script)
            rc, _, stderr = self.run_tool(
                "--urdf", self.leg3(), "--gravity", Y_UP,
                "--states", os.path.join(base.SRC, "data", "leg3_walk_states.csv"),
                "--wrenches", os.path.join(base.SRC, "data", "leg3_walk_wrenches.csv"),
                "--gait", "foot", "--report", self.path("r"), "--out", self.path("o.csv"), env=env)
            self.assertEqual(rc, 1, stderr)
            self.assertIn(words, stderr)
            self.assert_no_report(self.path("r"))
            self.assertFalse(os.path.exists(self.path("o.csv")))

    def test_plot_script_beside_the_executable_first(self):
        """The install space's layout (plot_gait.py beside jk_analyze) wins
        over the source tree's scripts/; JK_PLOT_GAIT over both."""
        bindir = self.path("bin")
        os.makedirs(bindir)
        exe = os.path.join(bindir, "jk_analyze")
        shutil.copy(base.EXE, exe)
        for where, script in ((bindir, os.path.join(bindir, "plot_gait.py")),
                              ("env", self.path("env_plot.py"))):
            with open(script, "w") as f:
                f.write("import sys\nopen(sys.argv[1] + '/gait.png', 'w').write(%r)\n" % where)
        env = dict(os.environ)
        env.pop("JK_PLOT_GAIT", None)
        for env_script, want in ((None, bindir), (self.path("env_plot.py"), "env")):
            if env_script:
                env["JK_PLOT_GAIT"] = env_script
            d = self.path("r_" + os.path.basename(want))
            p = subprocess.run([exe, "--urdf", self.leg3(), "--gravity", Y_UP,
                                "--states", os.path.join(base.SRC, "data", "leg3_walk_states.csv"),
                                "--wrenches", os.path.join(base.SRC, "data", "leg3_walk_wrenches.csv"),
                                "--gait", "foot", "--report", d, "--out", self.path("o.csv")],
                               capture_output=True, text=True, env=env, timeout=60)
            self.assertEqual(p.returncode, 0, p.stderr)
            with open(os.path.join(d, "gait.png")) as f:
                self.assertEqual(f.read(), want)

    def test_two_feet(self):
        """lower_limb.urdf with a plate under each foot: events per link,
        cycle columns named ...@<link>, each leg's sagittal panels, a figure."""
        urdf = self.urdf("lower_limb.urdf")
        import xml.etree.ElementTree as ET
        joints = [j.get("name") for j in ET.parse(urdf).getroot().iter("joint")
                  if j.get("type") != "fixed"]
        right = trapezoids(STANCES)
        left = trapezoids([(a + 0.55, b + 0.55, c + 0.55, d + 0.55) for a, b, c, d in STANCES[:3]])
        d = self.gait(self.still_states(4.0, joints=joints),
                      self.plate(4.0, {"foot_r": right, "foot_l": left}, axis="fz"),
                      "--gait", "foot_r", "--gait", "foot_l", urdf=urdf, gravity="0,0,-9.81",
                      plot=True)
        for link, (bt, bf) in (("foot_r", right), ("foot_l", left)):
            np.testing.assert_allclose([t for t, _ in self.events(d, link)],
                                       [t for t, _ in polyline_crossings(bt, bf, 20.0)], atol=1e-12)
        header, _ = read_csv(os.path.join(d, "cycle.csv"))
        self.assertIn("mean:tau:knee_angle_r@foot_l", header)
        self.assertIn("sd:q:hip_flexion_l@foot_r", header)
        self.assertEqual(len(header), 1 + 2 * 2 * 4 * len(joints))
        _, rows = read_csv(os.path.join(d, "joints.csv"))
        panels = {(r["link"], r["panel"]): r["joint"] for r in rows if r["panel"]}
        self.assertEqual(panels, {("foot_r", "hip"): "hip_flexion_r", ("foot_r", "knee"): "knee_angle_r",
                                  ("foot_r", "ankle"): "ankle_angle_r",
                                  ("foot_l", "hip"): "hip_flexion_l", ("foot_l", "knee"): "knee_angle_l",
                                  ("foot_l", "ankle"): "ankle_angle_l"})
        self.assertTrue(os.path.exists(os.path.join(d, "gait.png")))


class PoolTest(GaitTest):
    def pool(self, *args):
        p = subprocess.run(["/usr/bin/python3", os.path.join(base.SRC, "scripts", "pool_cycles.py")]
                           + list(args), capture_output=True, text=True, timeout=120)
        return p.returncode, p.stderr

    def test_pool_against_hand_computation(self):
        """Two "subjects" (the same trial at 60 and 80 kg): the group mean is
        the mean of the two report means, the SD |a - b| / sqrt(2)."""
        d1, _ = self.walking("--mass", "60", report="s1")
        d2, _ = self.walking("--mass", "80", report="s2")
        group = self.path("group")
        rc, stderr = self.pool(d1, d2, "--out", group)
        self.assertEqual(rc, 0, stderr)
        a, b, g = (numeric(os.path.join(d, "cycle.csv")) for d in (d1, d2, group))
        for name in a:
            if name.startswith("mean:"):
                np.testing.assert_allclose(g[name], (a[name] + b[name]) / 2, rtol=1e-14, atol=1e-14)
                np.testing.assert_allclose(g["sd:" + name[5:]], np.abs(a[name] - b[name]) / np.sqrt(2),
                                           rtol=1e-12, atol=1e-14)
        _, summary = read_csv(os.path.join(group, "summary.csv"))
        self.assertEqual((summary[0]["reports"], summary[0]["strides"]), ("2", "12"))
        with open(os.path.join(group, "gait.png"), "rb") as f:
            self.assertEqual(f.read(4), b"\x89PNG")

    def test_pool_mismatch_is_an_error(self):
        d1, _ = self.walking(report="s1")
        d2, _ = self.walking("--points", "51", report="s2")
        rc, stderr = self.pool(d1, d2, "--out", self.path("group"))
        self.assertEqual(rc, 1)
        self.assertIn("pool_cycles.py: ", stderr)
        self.assert_no_report(self.path("group"))


class GravityWarningTest(GaitTest):
    def test_warns_for_y_up_model_with_default_gravity(self):
        states = self.still_states(0.05)
        for gravity, warns in ((None, True), ("0,0,-9.81", True), (Y_UP, False)):
            args = ["--urdf", self.leg3(), "--states", states, "--no-filter",
                    "--out", self.path("o.csv")] + (["--gravity", gravity] if gravity else [])
            rc, _, stderr = self.run_tool(*args)
            self.assertEqual(rc, 0, stderr)
            if warns:
                self.assertEqual(stderr.count("\n"), 1, stderr)
                self.assertIn("jk_analyze: warning: gravity (0, 0, -9.81) m/s^2 is parallel to "
                              "every revolute joint axis", stderr)
                self.assertIn("--gravity 0,-9.81,0", stderr)
            else:
                self.assertEqual(stderr, "")

    def test_no_warning_on_3d_model(self):
        urdf = self.urdf("lower_limb.urdf")
        import xml.etree.ElementTree as ET
        joints = [j.get("name") for j in ET.parse(urdf).getroot().iter("joint")
                  if j.get("type") != "fixed"]
        rc, _, stderr = self.run_tool("--urdf", urdf, "--states", self.still_states(0.05, joints=joints),
                                      "--no-filter", "--out", self.path("o.csv"))
        self.assertEqual((rc, stderr), (0, ""))


class BadGaitInputTest(GaitTest):
    def run_bad(self, rc, words, *args):
        bt, bf = trapezoids(STANCES)
        states, plate = self.still_states(4.0), self.plate(4.0, {"foot": (bt, bf)})
        d = self.path("r")
        code, stdout, stderr = self.run_tool("--urdf", self.leg3(), "--states", states,
                                             "--wrenches", plate, "--gravity", Y_UP,
                                             "--no-filter", "--out", self.path("o.csv"), *args)
        self.assertEqual(code, rc, stderr)
        self.assertEqual(stderr.count("\n"), 1, stderr)
        self.assertIn(words, stderr)
        self.assert_no_report(d)
        self.assertFalse(os.path.exists(self.path("o.csv")))

    def test_bad_links_and_no_strides(self):
        r = self.path("r")
        self.run_bad(1, "--gait nosuch: no such link in the model", "--gait", "nosuch", "--report", r)
        self.run_bad(1, "has no column fx:thigh (the gait link needs its wrench)",
                     "--gait", "thigh", "--report", r)
        self.run_bad(1, "--gait foot: no stride to report (0 foot strike(s) above --threshold "
                        "700 N", "--gait", "foot", "--threshold", "700", "--report", r)
        # the bundled one-stance trial: one strike, no complete stride
        data = os.path.join(base.SRC, "data")
        code, _, stderr = self.run_tool("--urdf", self.leg3(), "--gravity", Y_UP,
                                        "--states", os.path.join(data, "leg3_trial_states.csv"),
                                        "--wrenches", os.path.join(data, "leg3_trial_wrenches.csv"),
                                        "--gait", "foot", "--report", r)
        self.assertEqual(code, 1)
        self.assertIn("1 foot strike(s) above --threshold 20 N; 0 complete stride(s)", stderr)
        self.assert_no_report(r)

    def test_bad_options(self):
        r = self.path("r")
        for args, words in ((["--gait", "foot"], "--gait needs --report DIR"),
                            (["--report", r], "--report needs --gait LINK"),
                            (["--mass", "70"], "--mass needs --gait LINK"),
                            (["--gait", "foot", "--report", r, "--mass", "0"], "--mass: \"0\""),
                            (["--gait", "foot", "--report", r, "--points", "1"], "--points"),
                            (["--gait", "foot", "--gait", "foot", "--report", r], "given twice"),
                            (["--gait", "foot", "--report", r, "--hysteresis", "30"],
                             "--hysteresis must be below --threshold"),
                            (["--conventions", "x.yaml"], "--conventions applies to --report and --sto"),
                            (["--no-plot=1"], "--no-plot takes no value")):
            self.run_bad(2, words, *args)
        code, _, stderr = self.run_tool("--urdf", self.leg3(), "--states", self.still_states(1.0),
                                        "--gait", "foot", "--report", r)
        self.assertEqual(code, 2)
        self.assertIn("--gait needs the wrenches (--wrenches)", stderr)

    def test_help_documents_gait_options(self):
        rc, stdout, _ = self.run_tool("--help")
        self.assertEqual(rc, 0)
        for words in ("--gait LINK", "default 20 N", "--min-stance", "--conventions FILE.yaml",
                      "--sto OUT.sto", "1.5 times the"):
            self.assertIn(words, stdout)


if __name__ == "__main__":
    sys.exit(base.main(__name__))
