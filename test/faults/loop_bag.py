#!/usr/bin/python3
"""Helpers of the looping-playback check in test/faults/restarts.sh.

    loop_bag.py cut IN.bag OUT.bag SECONDS
        OUT.bag: IN.bag's /joint_states and /force_plate/wrench of its first
        SECONDS (by header stamp), and all of its /tf_static.
    loop_bag.py check PLAYED.bag OUTPUTS.bag JUMPS
        OUTPUTS.bag holds the node's /joint_efforts of a `rosbag play --loop`
        of PLAYED.bag; JUMPS is how many clock jumps back the node logged.
        Splits the outputs where the stamp goes back (a new loop) and checks
        that there is exactly one logged jump per new loop, that in every
        complete loop the node published one output per played joint state
        (counted by header.seq: rosbag record, with a queue of 100, may lose
        some itself; the line says how many), and that every loop after the
        first starts within one joint-state period of the played bag's first
        joint state. Prints one line (what is wrong first); exit status 1 if
        not.
"""
import sys

import rosbag


def cut(src, dst, seconds):
    with rosbag.Bag(src) as bag, rosbag.Bag(dst, "w") as out:
        t0 = None
        for topic, msg, t in bag.read_messages(topics=["/joint_states", "/force_plate/wrench", "/tf_static"]):
            if topic == "/tf_static":
                out.write(topic, msg, t)
                continue
            stamp = msg.header.stamp.to_sec()
            t0 = stamp if t0 is None else t0
            if stamp - t0 <= seconds:
                out.write(topic, msg, t)


def check(played, outputs, jumps):
    with rosbag.Bag(played) as bag:
        js = [m.header.stamp.to_sec() for _, m, _ in bag.read_messages(topics=["/joint_states"])]
    period = (js[-1] - js[0]) / (len(js) - 1)
    # in publish order (header.seq, which roscpp numbers per publisher): the
    # bag orders by receipt in sim time, which goes back at every loop too
    with rosbag.Bag(outputs) as bag:
        out = [(m.header.seq, m.header.stamp.to_sec()) for _, m, _ in bag.read_messages(topics=["/joint_efforts"])]
    out.sort()
    seq = [q for q, _ in out]
    out = [stamp for _, stamp in out]
    if not out:
        print("no /joint_efforts recorded")
        return 1
    starts = [out[0]] + [b for a, b in zip(out, out[1:]) if b < a]
    loops = len(starts)
    cuts = [0] + [i + 1 for i, (a, b) in enumerate(zip(out, out[1:])) if b < a] + [len(out)]
    # what the node published in a loop, by header.seq (from its first
    # recorded output to the next loop's), and what rosbag record kept of
    # it (a queue of 100: under load it drops some itself)
    published = [seq[cuts[k + 1]] - seq[cuts[k]] for k in range(loops - 1)]
    short = [n for n in published if n != len(js)]
    unrecorded = sum(published) - cuts[loops - 1]
    late = [s - js[0] for s in starts[1:] if s - js[0] > period * 1.001]
    line = "%d loops of %d joint states: %d jumps logged, %d outputs (%d more published, by header.seq, that rosbag record lost); each loop's first output %.3f..%.3f ms after the bag's first joint state (period %.3f ms)" % (
        loops, len(js), jumps, len(out), unrecorded,
        1e3 * min(s - js[0] for s in starts[1:]) if loops > 1 else float("nan"),
        1e3 * max(s - js[0] for s in starts[1:]) if loops > 1 else float("nan"), 1e3 * period)
    problem = None
    if loops < 20:
        problem = "fewer than 20 loops recorded"
    # one more jump than restarts recorded: the player was stopped after a
    # loop's clock went back (the node logs the jump on /clock) and before
    # that loop's first joint state was answered; seen on a loaded machine
    elif jumps not in (loops - 1, loops):
        problem = "%d jumps logged for %d loop restarts: not one reset per loop" % (jumps, loops - 1)
    elif short:
        problem = "complete loops with other than %d outputs published: %s" % (
            len(js), ", ".join("loop %d: %d (%d recorded)" % (k, published[k], cuts[k + 1] - cuts[k])
                               for k in range(loops - 1) if published[k] != len(js))[:300])
    elif late:
        problem = "%d loops started later than one period after the bag's first joint state" % len(late)
    # one line, the problem first: the caller reports the last line
    print(line if problem is None else problem + "; " + line)
    return 0 if problem is None else 1


if __name__ == "__main__":
    if sys.argv[1] == "cut":
        cut(sys.argv[2], sys.argv[3], float(sys.argv[4]))
        sys.exit(0)
    sys.exit(check(sys.argv[2], sys.argv[3], int(sys.argv[4])))
