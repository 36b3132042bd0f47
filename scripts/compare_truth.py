#!/usr/bin/python3
"""Compares joint_kinetics_node's outputs with the simulator's truth, from a bag.

Usage: /usr/bin/python3 scripts/compare_truth.py BAG PLOT.png [--title TEXT] [--skip S] [--span S]

BAG holds the node's `joint_efforts` (sensor_msgs/JointState: effort) and
`joint_powers` (joint_kinetics/JointPowers) and the simulator's
`true_efforts` (sensor_msgs/JointState: the efforts it applied, with the
joint positions and velocities). Truth power is true effort x true velocity.
The node's outputs are stamped with the time their values refer to (input
stamp minus the low-pass delay), so the truth is interpolated linearly at
each output stamp; outputs outside the truth's time span, and those in the
first --skip seconds (default 0.1: the node's derivative warm-up), are left
out.

Writes PLOT.png (one column per joint: moment on top, power below, node
solid, truth dashed; the last --span seconds, default 2.2 = two strides of
the simulator's walk, 0 = all) and prints over all compared samples per joint the RMS, 99th percentile and
largest absolute error of effort and power, and the RMS as a percentage of
the truth's range. The largest errors sit at heel strikes: the damper of
the contact model switches on within one 1 ms step, and a causal
differentiator of the sampled velocities answers a step in acceleration one
to two samples late. Exit
status 1 if the bag lacks a topic or the two never overlap.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402
import rosbag  # noqa: E402


def read(path):
    """Per topic: stamps (s) and the named joint values, columns in name order."""
    series = {"joint_efforts": [], "joint_powers": [], "true_efforts": []}
    names = {}
    with rosbag.Bag(path) as bag:
        for topic, msg, _ in bag.read_messages(topics=[t for t in series] + ["/" + t for t in series]):
            key = topic.lstrip("/")
            if key in names and list(msg.name) != names[key]:
                sys.exit("compare_truth: %s: %s changes its joint names" % (path, key))
            names[key] = list(msg.name)
            t = msg.header.stamp.to_sec()
            if key == "joint_powers":
                series[key].append([t] + list(msg.power))
            elif key == "joint_efforts":
                series[key].append([t] + list(msg.effort))
            else:
                series[key].append([t] + list(msg.effort) + list(msg.velocity))
    for key, rows in series.items():
        if not rows:
            sys.exit("compare_truth: %s has no %s messages" % (path, key))
    if names["joint_efforts"] != names["true_efforts"]:
        # both list the moving joints; reorder the truth if the order differs
        if sorted(names["joint_efforts"]) != sorted(names["true_efforts"]):
            sys.exit("compare_truth: node and truth name different joints: %s vs %s"
                     % (names["joint_efforts"], names["true_efforts"]))
    return names, {k: np.array(v) for k, v in series.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bag")
    ap.add_argument("plot")
    ap.add_argument("--title", default="joint_kinetics_node vs simulator truth")
    ap.add_argument("--skip", type=float, default=0.1)
    ap.add_argument("--span", type=float, default=2.2)
    a = ap.parse_args()
    names, s = read(a.bag)
    joints = names["joint_efforts"]
    n = len(joints)
    truth = s["true_efforts"]
    truth = truth[np.argsort(truth[:, 0], kind="stable")]
    tn = names["true_efforts"]
    col = [tn.index(j) for j in joints]
    t0 = truth[0, 0]

    def overlap(rows):
        t = rows[:, 0]
        keep = (t >= t0 + a.skip) & (t <= truth[-1, 0])
        return rows[keep]

    eff, pw = overlap(s["joint_efforts"]), overlap(s["joint_powers"])
    if len(eff) < 2 or len(pw) < 2:
        sys.exit("compare_truth: %s: node outputs and truth do not overlap in time" % a.bag)

    fig, ax = plt.subplots(2, n, figsize=(4.2 * n, 6.4), sharex=True, squeeze=False)
    head = "%-12s %7s %8s %8s %8s %9s %8s %8s %8s %8s"
    print(head % ("joint", "samples", "tau rms", "tau p99", "tau max", "tau rms%", "P rms", "P p99", "P max", "P rms%"))
    print(head % ("", "", "N m", "N m", "N m", "of range", "W", "W", "W", "of range"))
    for j, name in enumerate(joints):
        c = col[j]
        tau_true = np.interp(eff[:, 0], truth[:, 0], truth[:, 1 + c])
        p_truth_all = truth[:, 1 + c] * truth[:, 1 + len(tn) + c]
        p_true = np.interp(pw[:, 0], truth[:, 0], p_truth_all)
        e_tau = eff[:, 1 + j] - tau_true
        e_p = pw[:, 1 + j] - p_true
        rng_tau = np.ptp(truth[:, 1 + c]) or 1.0
        rng_p = np.ptp(p_truth_all) or 1.0
        rms_tau, rms_p = np.sqrt(np.mean(e_tau ** 2)), np.sqrt(np.mean(e_p ** 2))
        print("%-12s %7d %8.3f %8.3f %8.2f %9.2f %8.3f %8.3f %8.2f %8.2f" % (
            name, len(eff), rms_tau, np.percentile(np.abs(e_tau), 99), np.max(np.abs(e_tau)),
            100 * rms_tau / rng_tau, rms_p, np.percentile(np.abs(e_p), 99), np.max(np.abs(e_p)),
            100 * rms_p / rng_p))
        top, bottom = ax[0][j], ax[1][j]
        t_end = truth[-1, 0]
        since = t_end - a.span if a.span > 0 else -np.inf
        kt, ke, kp = truth[:, 0] >= since, eff[:, 0] >= since, pw[:, 0] >= since
        top.plot(truth[kt, 0] - t0, truth[kt, 1 + c], "k--", lw=1.2, label="truth (applied)")
        top.plot(eff[ke, 0] - t0, eff[ke, 1 + j], "C0", lw=1, label="node")
        top.set_title(name)
        top.set_ylabel("moment (N m)")
        bottom.plot(truth[kt, 0] - t0, p_truth_all[kt], "k--", lw=1.2, label="truth")
        bottom.plot(pw[kp, 0] - t0, pw[kp, 1 + j], "C3", lw=1, label="node")
        bottom.axhline(0, color="0.6", lw=0.6)
        bottom.set_ylabel("power (W, + generation)")
        bottom.set_xlabel("time (s)")
    ax[0][0].legend(loc="best", fontsize=8)
    fig.suptitle(a.title)
    fig.tight_layout()
    fig.savefig(a.plot, dpi=110)


if __name__ == "__main__":
    main()
