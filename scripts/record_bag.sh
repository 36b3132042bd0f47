#!/usr/bin/env bash
# Records the bundled trial data/leg3_sim.bag from the live simulator:
#
#   scripts/record_bag.sh [SECONDS] [OUT.bag] [HIP]   (default 6 s, data/leg3_sim.bag, fixed)
#   scripts/record_bag.sh 6 data/leg3_sim_moving_hip.bag moving
#
# HIP "moving" moves the hip as a walking pelvis (demo.launch moving_hip:=true)
# and also keeps the simulator's /tf (world -> hip at every step).
#
# Runs launch/demo.launch without rviz (jk_simulator walking urdf/leg3.urdf
# on its treadmill force plate, config/sim_leg3.yaml) and records what a
# real trial would hold -- /joint_states (1 kHz, with velocities),
# /force_plate/wrench (1 kHz) and /tf_static (the force-plate frame) -- plus
# the simulator's /true_efforts, for checking. Not the node's outputs:
# playback recomputes them. Then rewrites the bag: only the simulator's
# /tf_static (the plate's calibration; robot_state_publisher's transforms
# come from the model at playback, and rosbag play latches one /tf_static
# message, the last); each sample at its header stamp, in the simulator's
# publish order (wrench, joint state, truth), so that playback has the
# sampling's timing, not the live transport's jitter, and the node never
# waits for a wrench; bz2. Fails unless every 1 kHz topic holds one message
# per step, stamped exactly 1 ms apart (a gap = a recording loss). Needs a build
# (scripts/build.sh); JK_DEVEL picks another build's devel space.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-6}
out=${2:-data/leg3_sim.bag}
hip=${3:-fixed}
[[ $seconds =~ ^[0-9]+([.][0-9]+)?$ && $hip =~ ^(fixed|moving)$ ]] || { echo "usage: $0 [SECONDS] [OUT.bag] [fixed|moving]" >&2; exit 2; }
topics="/joint_states /force_plate/wrench /tf_static /true_efforts"
moving=false
[ "$hip" = fixed ] || { moving=true; topics="$topics /tf"; }
# shellcheck source=scripts/ros_env.sh
source scripts/ros_env.sh
out=$(realpath -m "$out")
raw=$out.raw.bag
rm -f "$out" "$raw"
roslaunch -p "${JK_PORT:-11411}" joint_kinetics demo.launch duration:="$seconds" rviz:=false \
  moving_hip:="$moving" record:="$raw" record_topics:="$topics"
/usr/bin/python3 - "$raw" "$out" "$seconds" "$hip" <<'EOF'
import sys

import rosbag

raw, out, seconds, hip = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4]
# the simulator's publish order
order = {"/tf_static": 0, "/force_plate/wrench": 1, "/tf": 2, "/joint_states": 3, "/true_efforts": 4}
stamps, rows = {}, []
with rosbag.Bag(raw) as src:
    for topic, msg, t, conn in src.read_messages(raw=True, return_connection_header=True):
        caller = conn["callerid"]  # bytes or str, by rosbag version
        if topic in ("/tf_static", "/tf"):
            # the simulator's only (robot_state_publisher's come from the model)
            if (caller.decode() if isinstance(caller, bytes) else caller) != "/jk_simulator":
                continue
            if topic == "/tf_static":
                rows.append((t, order[topic], topic, msg, conn))
                continue
        m = msg[4]()
        m.deserialize(msg[1])
        stamp = m.transforms[0].header.stamp if topic == "/tf" else m.header.stamp
        stamps.setdefault(topic, []).append(stamp.to_nsec())
        rows.append((stamp, order[topic], topic, msg, conn))
steps = round(seconds * 1000)
for topic in ("/joint_states", "/force_plate/wrench", "/true_efforts") + (("/tf",) if hip == "moving" else ()):
    s = stamps.get(topic, [])
    gaps = sum(1 for a, b in zip(s, s[1:]) if b - a != 1000000)
    if len(s) != steps or gaps:
        sys.exit("record_bag: %s: %d messages (want %d), %d steps not 1 ms apart: a recording loss"
                 % (topic, len(s), steps, gaps))
# small chunks: rosbag play decompresses a chunk at a time, and a stall longer
# than the node's wrench_wait (ROS time, which runs fast while the player
# catches up) makes it take a stale wrench (768 KB of bz2: ~20 ms; 64 KB: ~1.5)
with rosbag.Bag(out, "w", compression="bz2", chunk_threshold=64 * 1024) as dst:
    for t, _, topic, msg, conn in sorted(rows, key=lambda r: (r[0], r[1])):
        dst.write(topic, msg, t, raw=True, connection_header=conn)
EOF
rm -f "$raw"
rosbag info "$out"
