#!/usr/bin/python3
"""Plots joint efforts and powers from a jk_analyze output CSV into a PNG.

Usage: /usr/bin/python3 scripts/plot_kinetics.py OUT.csv PLOT.png [--mass KG] [--title TEXT]

One column of panels per joint (the `tau:<joint>` columns, in file order):
effort on top (N m, or N for a prismatic joint), power below (W; shaded
above zero = generation, below = absorption). --mass divides both by the
body mass (N m/kg, W/kg), as gait data are usually reported. Also prints a
table per joint: effort range, peak generation and absorption, and the work
done (the time integral of power, trapezoidal) -- positive = net generation.
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402  (after the backend is chosen)
import numpy as np  # noqa: E402


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if len(rows) < 2:
        sys.exit("plot_kinetics: %s: no data rows" % path)
    names = rows[0]
    try:
        data = np.array([[float(x) for x in r] for r in rows[1:]])
    except ValueError as e:
        sys.exit("plot_kinetics: %s: %s" % (path, e))
    return {n: data[:, k] for k, n in enumerate(names)}, names


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv", help="jk_analyze output")
    ap.add_argument("png", help="image to write")
    ap.add_argument("--mass", type=float, help="body mass (kg) to normalise by")
    ap.add_argument("--title", default=None)
    a = ap.parse_args()
    if a.mass is not None and not a.mass > 0:
        ap.error("--mass must be > 0")
    cols, names = read(a.csv)
    joints = [n[len("tau:"):] for n in names if n.startswith("tau:")]
    missing = [c for c in ["time"] + ["power:" + j for j in joints] if c not in cols]
    if not joints or missing:
        sys.exit("plot_kinetics: %s: not a jk_analyze output (missing %s)"
                 % (a.csv, ", ".join(missing) or "tau: columns"))
    scale = 1.0 / a.mass if a.mass else 1.0
    unit = "/kg" if a.mass else ""
    t = cols["time"]

    print("%-14s %9s %9s %9s %9s %9s" % ("joint", "tau min", "tau max", "P gen",
                                         "P abs", "work"))
    print("%-14s %9s %9s %9s %9s %9s" % ("", "N m" + unit, "N m" + unit, "W" + unit,
                                         "W" + unit, "J" + unit))
    for j in joints:
        tau, power = cols["tau:" + j] * scale, cols["power:" + j] * scale
        work = float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(t)))
        print("%-14s %9.3f %9.3f %9.3f %9.3f %9.3f" % (j, tau.min(), tau.max(),
                                                       max(power.max(), 0.0),
                                                       min(power.min(), 0.0), work))

    fig, axes = plt.subplots(2, len(joints), figsize=(4 * len(joints), 6), sharex=True,
                             squeeze=False)
    for k, j in enumerate(joints):
        tau, power = cols["tau:" + j] * scale, cols["power:" + j] * scale
        ax = axes[0][k]
        ax.plot(t, tau, color="C0")
        ax.axhline(0, color="0.6", lw=0.8)
        ax.set_title(j)
        ax.set_ylabel("effort (N m%s)" % unit if k == 0 else "")
        ax = axes[1][k]
        ax.plot(t, power, color="C3")
        ax.fill_between(t, power, 0, where=power > 0, color="C3", alpha=0.25,
                        label="generation")
        ax.fill_between(t, power, 0, where=power < 0, color="C0", alpha=0.25,
                        label="absorption")
        ax.axhline(0, color="0.6", lw=0.8)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("power (W%s)" % unit if k == 0 else "")
    axes[1][0].legend(loc="best", fontsize="small")
    if a.title:
        fig.suptitle(a.title)
    fig.tight_layout()
    fig.savefig(a.png, dpi=100)
    return 0


if __name__ == "__main__":
    sys.exit(main())
