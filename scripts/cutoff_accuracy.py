#!/usr/bin/python3
"""How the cutoff choice bears on jk_analyze's moments, against known truth.

Usage: /usr/bin/python3 scripts/cutoff_accuracy.py [JK_ANALYZE] [--bag BAG]
           [--world-frame FRAME] [--seeds N]
       (after scripts/build.sh; default devel/lib/joint_kinetics/jk_analyze
       and data/leg3_sim.bag; for data/leg3_sim_moving_hip.bag pass
       --world-frame world, so that the hip's motion on its /tf is used; a
       single stance with a 10 kHz plate is made by
       test/faults/fast_bag.py make data/leg3_sim.bag STANCE.bag)

The bag is jk_simulator's recording of leg3 walking on its force plate (hip
fixed, or moving with data/leg3_sim_moving_hip.bag) (1 kHz joint states and
plate, and /true_efforts: the efforts the simulator applied). For each noise
level it writes copies whose joint positions carry Gaussian noise (the 0.2 deg
level also 2 N on each force component), one per seed (N of them, default 5,
seeds 20261218, 20261219, ...: one realisation says little, the auto cutoff
moves with it), runs `jk_analyze --bag` with each cutoff, and prints per joint
the RMS difference of tau from the truth as a percentage of the truth's peak
|tau|, over every joint state: the mean over the seeds and, in brackets, the
worst one, as a markdown table. With --cutoff auto the range of the chosen
cutoffs is shown too.
"""
import argparse
import math
import os
import random
import re
import subprocess
import sys
import tempfile

import rosbag

HERE = os.path.dirname(os.path.abspath(__file__))
NOISE = [(0.0, 0.0), (0.05, 0.0), (0.2, 2.0)]  # deg on each angle, N on each force
CUTOFFS = ["6", "10", "20", "auto"]
JOINTS = ("hip_joint", "knee_joint", "ankle_joint")
FIRST_SEED = 20261218


def noisy_copy(src, dst, deg, newton, seed):
    rng = random.Random(seed)
    with rosbag.Bag(dst, "w") as out:
        for topic, m, t in rosbag.Bag(src).read_messages():
            if topic == "/joint_states":
                m.position = [p + rng.gauss(0.0, math.radians(deg)) for p in m.position]
            elif topic == "/force_plate/wrench" and newton > 0:
                for axis in "xyz":
                    f = m.wrench.force
                    setattr(f, axis, getattr(f, axis) + rng.gauss(0.0, newton))
            out.write(topic, m, t)


def truth(bag):
    first = next(m.header.stamp.to_nsec()
                 for _, m, _ in rosbag.Bag(bag).read_messages(topics=["/joint_states"]))
    return {m.header.stamp.to_nsec() - first: dict(zip(m.name, m.effort))
            for _, m, _ in rosbag.Bag(bag).read_messages(topics=["/true_efforts"])}


def errors(out_csv, true):
    with open(out_csv) as f:
        names = f.readline().strip().split(",")
        rows = [[float(x) for x in line.split(",")] for line in f]
    res = {}
    joints = next(iter(true.values())).keys()
    for c, name in enumerate(names):
        if not name.startswith("tau:") or name[4:] not in joints:
            continue  # a moving base's residual columns have no truth
        joint, e2, peak, n = name[4:], 0.0, 0.0, 0
        for r in rows:
            t = true.get(round(r[0] * 1e6) * 1000)  # stamps are whole microseconds
            if t is None:
                continue
            e2 += (r[c] - t[joint]) ** 2
            peak = max(peak, abs(t[joint]))
            n += 1
        if n == 0:
            sys.exit("cutoff_accuracy: no output row matches a /true_efforts stamp")
        res[joint] = 100.0 * math.sqrt(e2 / n) / peak
    return res


def main():
    p = argparse.ArgumentParser()
    p.add_argument("jk_analyze", nargs="?",
                   default=os.path.join(HERE, "..", "devel", "lib", "joint_kinetics", "jk_analyze"))
    p.add_argument("--bag", default=os.path.join(HERE, "..", "data", "leg3_sim.bag"))
    p.add_argument("--world-frame", default="", help="jk_analyze --world-frame (a moving base)")
    p.add_argument("--seeds", type=int, default=5, help="noise realisations per level")
    a = p.parse_args()
    if a.seeds < 1:
        sys.exit("cutoff_accuracy: --seeds must be at least 1")
    true = truth(a.bag)
    urdf = os.path.join(HERE, "..", "urdf", "leg3.urdf")
    print("| noise | cutoff | hip | knee | ankle |\n|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for deg, newton in NOISE:
            results = {c: ([], []) for c in CUTOFFS}  # errors and chosen cutoffs per seed
            for seed in range(FIRST_SEED, FIRST_SEED + (a.seeds if deg > 0 else 1)):
                bag = os.path.join(tmp, "noisy.bag")
                noisy_copy(a.bag, bag, deg, newton, seed)
                for cutoff in CUTOFFS:
                    out = os.path.join(tmp, "out.csv")
                    run = subprocess.run([a.jk_analyze, "--urdf", urdf, "--bag", bag,
                                          "--wrench", "/force_plate/wrench=foot",
                                          "--gravity", "0,-9.81,0", "--cutoff", cutoff, "--out", out]
                                         + (["--world-frame", a.world_frame] if a.world_frame else []),
                                         capture_output=True, text=True)
                    if run.returncode != 0:
                        sys.exit(run.stderr.strip())
                    m = re.search(r"--cutoff auto: (\S+) Hz", run.stderr)
                    if m:
                        results[cutoff][1].append(float(m.group(1)))
                    results[cutoff][0].append(errors(out, true))
            for cutoff in CUTOFFS:
                errs, chosen = results[cutoff]
                label = cutoff + " Hz"
                if chosen:
                    label = "auto (%.1f Hz)" % chosen[0] if len(chosen) == 1 else \
                        "auto (%.1f..%.1f Hz)" % (min(chosen), max(chosen))
                cells = []
                for j in JOINTS:
                    v = [e[j] for e in errs]
                    cells.append("%.2f %%" % v[0] if len(v) == 1 else
                                 "%.2f (%.2f) %%" % (sum(v) / len(v), max(v)))
                print("| %s deg%s | %s | %s |" % (deg, ", %g N" % newton if newton else "",
                                                 label, " | ".join(cells)))


if __name__ == "__main__":
    main()
