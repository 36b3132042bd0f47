#!/usr/bin/python3
"""Helpers of the fast-playback check (test/faults/fast_playback.sh).

    fast_bag.py make IN.bag OUT.bag
        OUT.bag: one stance phase of IN.bag (data/leg3_sim.bag, jk_simulator
        walking urdf/leg3.urdf) with a force plate ten times faster: from 50 ms
        before the first foot strike after 1 s to 50 ms after that foot's
        take-off (vertical plate force above 20 N), the 1 kHz /joint_states
        and /true_efforts as recorded, /force_plate/wrench at 10 kHz (each 1 ms
        step split into ten, linearly interpolated: the node interpolates
        linearly at the joint-state stamps, so it sees the same wrench as from
        the 1 kHz plate, and the simulator's truth stays the truth), and
        /tf_static. Ordered by stamp, wrench before joint state (the player
        publishes in this order); uncompressed (no chunk decompression stalls).
    fast_bag.py wait PLAYED.bag TIMEOUT
        Waits (at most TIMEOUT s) until the node's /diagnostics say it has
        received every joint state of PLAYED.bag, or its count has stood
        still for 3 s; prints "the node received J of N joint states".
    fast_bag.py score PLAYED.bag OUTPUTS.bag [REFERENCE.bag]
        OUTPUTS.bag holds the node's /joint_efforts and /diagnostics of a
        playback of PLAYED.bag (REFERENCE.bag: those of another playback, at
        -r 1). Prints one line: "answered A of N (received J); lost L
        flagged, ERROR yes|no; recorded R of S in stance: hip RMS error E %
        of peak, off the reference D % of peak at C stamps". A is the node's
        own count of outputs ("outputs (total)" in /diagnostics; rosbag
        record, at 100 messages of queue, may lose some of them itself) of
        the N joint states played, J of which reached it ("joint_states
        received (total)"); L its "lost joint states (total)", and whether a
        report said ERROR "... got no output". Of the S joint states of the
        stance (plate force above 20 N), R were recorded with an output; E is
        their hip effort's RMS error against the simulator's truth, in % of
        the truth's peak |hip effort| (dominated by the heel-strike
        transient, which a causal differentiator answers late:
        docs/simulator.md); D the largest hip difference from the
        reference's output at the same stamps (C of them).
"""
import math
import sys
import time

import rosbag
import rospy

THRESHOLD = 20.0  # N, vertical plate force of a stance (jk_analyze's default)
SPLIT = 10  # plate samples per joint-state step


def stance(bag_path, after):
    """(strike, off) stamps in s of the first stance starting `after` s into the bag."""
    t0, strike = None, None
    with rosbag.Bag(bag_path) as bag:
        for _, m, _ in bag.read_messages(topics=["/force_plate/wrench"]):
            s = m.header.stamp.to_sec()
            t0 = s if t0 is None else t0
            on = m.wrench.force.z > THRESHOLD
            if strike is None and on and s - t0 >= after:
                strike = s
            elif strike is not None and not on:
                return strike, s
    sys.exit("fast_bag: %s: no complete stance after %g s" % (bag_path, after))


def make(src, dst):
    strike, off = stance(src, 1.0)
    lo, hi = strike - 0.05, off + 0.05
    with rosbag.Bag(src) as bag:
        rows = list(bag.read_messages())
    plate = [m for topic, m, _ in rows if topic == "/force_plate/wrench"]
    out = []
    for topic, m, t in rows:
        if topic == "/tf_static":
            out.append((0.0, 0, topic, m))
        elif topic in ("/joint_states", "/true_efforts") and lo <= m.header.stamp.to_sec() <= hi:
            out.append((m.header.stamp.to_sec(), 2, topic, m))
    for a, b in zip(plate, plate[1:]):
        ta, tb = a.header.stamp, b.header.stamp
        if not lo <= ta.to_sec() <= hi:
            continue
        for k in range(SPLIT):
            w = type(a)()
            w.header.frame_id = a.header.frame_id
            w.header.stamp = ta + (tb - ta) * (k / SPLIT)
            for part in ("force", "torque"):
                for c in "xyz":
                    va, vb = getattr(getattr(a.wrench, part), c), getattr(getattr(b.wrench, part), c)
                    setattr(getattr(w.wrench, part), c, va + (vb - va) * k / SPLIT)
            out.append((w.header.stamp.to_sec(), 1, "/force_plate/wrench", w))
    start = min(r[0] for r in out if r[0] > 0)
    with rosbag.Bag(dst, "w") as bag:
        for s, _, topic, m in sorted(out, key=lambda r: (r[0], r[1])):
            bag.write(topic, m, rospy.Time.from_sec(max(s, start)))


def efforts(outputs):
    """{stamp ns: hip effort} of OUTPUTS.bag's /joint_efforts."""
    with rosbag.Bag(outputs) as bag:
        return {m.header.stamp.to_nsec(): m.effort[m.name.index("hip_joint")]
                for _, m, _ in bag.read_messages(topics=["/joint_efforts"])}


def score(played, outputs, reference=None):
    strike, off = stance(played, 0.0)
    with rosbag.Bag(played) as bag:
        js = [m.header.stamp.to_nsec() for _, m, _ in bag.read_messages(topics=["/joint_states"])]
        truth = {m.header.stamp.to_nsec(): m.effort[m.name.index("hip_joint")]
                 for _, m, _ in bag.read_messages(topics=["/true_efforts"])}
    est, answered, received, lost, error = efforts(outputs), 0, 0, 0, False
    with rosbag.Bag(outputs) as bag:
        for _, m, _ in bag.read_messages(topics=["/diagnostics"]):
            for st in m.status:
                if not st.name.endswith(": kinetics"):
                    continue
                kv = {v.key: v.value for v in st.values}
                answered = max(answered, int(kv.get("outputs (total)", 0)))
                received = max(received, int(kv.get("joint_states received (total)", 0)))
                lost = max(lost, int(kv.get("lost joint states (total)", 0)))
                level = ord(st.level) if isinstance(st.level, bytes) else st.level
                error = error or (level == 2 and "got no output" in st.message)
    in_stance = [s for s in js if strike * 1e9 <= s < off * 1e9]
    recorded = [s for s in in_stance if s in est]
    peak = max(abs(truth[s]) for s in in_stance)
    rms = math.sqrt(sum((est[s] - truth[s]) ** 2 for s in recorded) / len(recorded)) if recorded else float("nan")
    ref = efforts(reference) if reference else est
    common = [s for s in recorded if s in ref]
    dev = max((abs(est[s] - ref[s]) for s in common), default=0.0)
    print("answered %d of %d (received %d); lost %d flagged, ERROR %s; recorded %d of %d in stance: hip RMS "
          "error %.2f %% of peak, off the reference %.3f %% of peak at %d stamps"
          % (answered, len(js), received, lost, "yes" if error else "no", len(recorded), len(in_stance), 100 * rms / peak,
             100 * dev / peak, len(common)))


def wait(played, timeout):
    """Returns once the node has received every joint state of PLAYED.bag, or
    its count has stood still for 3 s (steady clock: ROS time stands still
    once the bag is over), or after TIMEOUT s."""
    import rospy
    from diagnostic_msgs.msg import DiagnosticArray

    with rosbag.Bag(played) as bag:
        n = bag.get_message_count(topic_filters=["/joint_states"])
    seen = {"count": -1, "since": time.monotonic()}

    def on_diag(m):
        for st in m.status:
            if st.name.endswith(": kinetics"):
                c = int({v.key: v.value for v in st.values}.get("joint_states received (total)", 0))
                if c != seen["count"]:
                    seen["count"], seen["since"] = c, time.monotonic()

    rospy.init_node("fast_bag_wait", anonymous=True, disable_signals=True)
    rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag)
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if seen["count"] == n or (seen["count"] > 0 and time.monotonic() - seen["since"] > 3.0):
            break
        time.sleep(0.1)
    print("the node received %d of %d joint states" % (max(seen["count"], 0), n))


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "make":
        make(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 4 and sys.argv[1] == "wait":
        wait(sys.argv[2], float(sys.argv[3]))
    elif len(sys.argv) in (4, 5) and sys.argv[1] == "score":
        score(*sys.argv[2:])
    else:
        sys.exit(__doc__)
