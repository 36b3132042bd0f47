#!/usr/bin/python3
"""The assist loop's figures from two recordings of launch/assist_demo.launch.

Usage: /usr/bin/python3 scripts/assist_figures.py BASELINE.bag ASSIST.bag
           [--joint ankle_joint] [--skip 1.1] [--trajectory CSV] [--gain 0.3]
           [--check TOL]

Each bag holds jk_simulator's joint_states, true_efforts, true_human_efforts
and true_device_efforts and jk_assist's device_command and
biological_efforts (the launch's default record_topics). BASELINE is a run
at gain 0, ASSIST one at the gain to judge. Over the whole strides after
the first --skip seconds (default 1.1, one stride of the simulator's walk)
it prints, per run, at --joint:
- the human's own moment (true_human_efforts): rms, peak, and positive work
  per stride (the integral of max(0, effort x velocity): its mean over the
  samples recorded times the stride's period);
- the total (true_efforts) and the device's part (true_device_efforts), rms,
  and the fraction f of samples with the device on (its part not exactly 0:
  a stopped assist commands exactly 0);
- tracking: rms and largest deviation of the joint angle from the commanded
  stride (--trajectory, default data/leg3_walk_fourier.csv);
- jk_assist's biological estimate (biological_efforts) against the human's
  true part at equal stamps (rms);
- the loop's added delay: for each device_command, the time the recorder
  received it less the time it received the joint state of the same stamp
  (median, 99th percentile; the recorder is a third node, so this is
  jk_assist's hold for the device sample, its computing and one hop);
then the ASSIST / BASELINE ratios and the human's expected share of an
unchanged total: 1 / (1 + gain) with the device always on, and
sqrt(f / (1 + gain)^2 + 1 - f) for the rms when it was on for a fraction f
of the samples only (a loaded machine that delays the estimates past the
watchdog stops the assist; the stops fall anywhere in the stride). With
--check, exit status 1 unless the human's rms ratio is within TOL of the
latter (and every run has commands).
"""
import argparse
import math
import os
import sys

import numpy as np
import rosbag

STRIDE = 1.1  # s, data/leg3_walk_fourier.csv


def fourier(path, joint):
    """The commanded angle of joint as a function of t (s since the start)."""
    for line in open(path):
        if line.startswith(joint + ","):
            cells = line.strip().split(",")
            period, coef = float(cells[1]), [float(c) for c in cells[2:]]

            def angle(t):
                w = 2 * math.pi * t / period
                q = coef[0] + 0 * t
                for k in range(1, (len(coef) - 1) // 2 + 1):
                    q = q + coef[2 * k - 1] * np.cos(k * w) + coef[2 * k] * np.sin(k * w)
                return q

            return angle
    sys.exit(f"assist_figures.py: {path}: no row for joint {joint}")


def read(path, joint):
    """Per topic: {stamp (ns): (received (s), position, velocity, effort)} at joint."""
    want = ("joint_states", "true_efforts", "true_human_efforts", "true_device_efforts",
            "device_command", "biological_efforts")
    out = {t: {} for t in want}
    with rosbag.Bag(path) as bag:
        for topic, msg, t in bag.read_messages(topics=list(want) + ["/" + w for w in want]):
            topic = topic.lstrip("/")
            if joint not in msg.name:
                continue
            i = msg.name.index(joint)
            val = lambda field: field[i] if len(field) > i else math.nan  # noqa: E731
            out[topic][msg.header.stamp.to_nsec()] = (t.to_sec(), val(msg.position), val(msg.velocity),
                                                     val(msg.effort))
    for topic, samples in out.items():
        if not samples:
            sys.exit(f"assist_figures.py: {path}: no {topic} messages naming {joint}")
    return out


def figures(path, joint, skip, trajectory):
    d = read(path, joint)
    t0 = min(d["joint_states"])
    strides = int((max(d["joint_states"]) - t0) * 1e-9 / STRIDE - skip / STRIDE)
    lo, hi = t0 + round(skip * 1e9), t0 + round((skip + strides * STRIDE) * 1e9)
    stamps = sorted(s for s in d["true_human_efforts"] if lo <= s < hi)
    h = np.array([d["true_human_efforts"][s][3] for s in stamps])
    qd = np.array([d["true_human_efforts"][s][2] for s in stamps])
    q = np.array([d["true_human_efforts"][s][1] for s in stamps])
    total = np.array([d["true_efforts"][s][3] for s in stamps if s in d["true_efforts"]])
    dev = np.array([d["true_device_efforts"][s][3] for s in stamps if s in d["true_device_efforts"]])
    on = float(np.mean(dev != 0.0)) if len(dev) else math.nan
    e = q - trajectory(1e-9 * (np.array(stamps) - t0))
    bio = [d["biological_efforts"][s][3] - d["true_human_efforts"][s][3] for s in stamps
           if s in d["biological_efforts"]]
    lag = [d["device_command"][s][0] - d["joint_states"][s][0] for s in d["device_command"]
           if s in d["joint_states"] and lo <= s < hi]
    return {
        "strides": strides,
        "human_rms": float(np.sqrt(np.mean(h * h))),
        "human_peak": float(np.max(np.abs(h))),
        # mean positive power x the stride's period: right also when the
        # recorder lost samples (a loaded machine), which a sum would not be
        "pos_work": float(np.mean(np.maximum(0.0, h * qd)) * STRIDE),
        "total_rms": float(np.sqrt(np.mean(total * total))),
        "device_rms": float(np.sqrt(np.mean(dev * dev))),
        "device_on": on,
        "track_rms": float(np.sqrt(np.mean(e * e))),
        "track_max": float(np.max(np.abs(e))),
        "bio_err_rms": float(np.sqrt(np.mean(np.square(bio)))) if bio else math.nan,
        "bio_n": len(bio),
        "commands": len(lag),
        "lag_median_ms": 1e3 * float(np.median(lag)) if lag else math.nan,
        "lag_p99_ms": 1e3 * float(np.percentile(lag, 99)) if lag else math.nan,
        "samples": len(stamps),
    }


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("baseline")
    ap.add_argument("assist")
    ap.add_argument("--joint", default="ankle_joint")
    ap.add_argument("--skip", type=float, default=STRIDE)
    ap.add_argument("--trajectory", default=os.path.join(here, "..", "data", "leg3_walk_fourier.csv"))
    ap.add_argument("--gain", type=float, default=0.3, help="the assist run's gain (for 1 / (1 + gain))")
    ap.add_argument("--check", type=float, metavar="TOL")
    a = ap.parse_args()
    traj = fourier(a.trajectory, a.joint)
    runs = [(name, figures(path, a.joint, a.skip, traj)) for name, path in
            (("baseline", a.baseline), ("assist", a.assist))]
    keys = [("human_rms", "human rms (N m)"), ("human_peak", "human peak (N m)"),
            ("pos_work", "human positive work (J/stride)"), ("total_rms", "total rms (N m)"),
            ("device_rms", "device rms (N m)"), ("device_on", "device on (fraction of samples)"),
            ("track_rms", "tracking rms (rad)"),
            ("track_max", "tracking max (rad)"), ("bio_err_rms", "biological - true human rms (N m)"),
            ("lag_median_ms", "added delay median (ms)"), ("lag_p99_ms", "added delay p99 (ms)"),
            ("commands", "commands compared"), ("samples", "samples recorded"), ("strides", "strides")]
    print(f"{a.joint}{'':24s}{'baseline':>12s}{'assist':>12s}{'ratio':>10s}")
    base, assist = runs[0][1], runs[1][1]
    for key, label in keys:
        ratio = assist[key] / base[key] if base[key] else math.nan
        print(f"{label:36s}{base[key]:12.4f}{assist[key]:12.4f}{ratio:10.3f}")
    f = assist["device_on"]
    expect = math.sqrt(f / (1 + a.gain) ** 2 + 1 - f)
    print(f"expected human share of an unchanged total: 1 / (1 + {a.gain:g}) = {1 / (1 + a.gain):.3f}; "
          f"rms with the device on for {f:.4f} of the samples: {expect:.3f}")
    if a.check is not None:
        ratio = assist["human_rms"] / base["human_rms"]
        ok = abs(ratio - expect) <= a.check and base["commands"] > 0 and assist["commands"] > 0
        print(f"human rms ratio {ratio:.3f}: {'within' if ok else 'NOT within'} {a.check:g} of {expect:.3f}")
        return 0 if ok else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
