#!/usr/bin/env bash
# The main job: installs the Debian packages, builds, then
#  1. runs launch/demo.launch headless for 10 s of simulated walking:
#     jk_simulator drives urdf/leg3.urdf (a Winter leg whose hip rises and
#     falls as a walking pelvis, moving_hip:=true) over a treadmill force
#     plate at 1 kHz, joint_kinetics_node computes the joint moments and
#     powers live from joint_states, force_plate/wrench and the hip's motion
#     on tf (~world_frame world); the
#     run is recorded in out/demo.bag, scripts/compare_truth.py plots each
#     joint's moment and power against the efforts the simulator applied
#     (out/demo_kinetics.png) and prints the error;
#  2. runs jk_analyze (offline) on the bundled example trial, a stance phase
#     with a 1 kHz force plate, prints a table of moments, powers and work
#     and writes out/leg3_kinetics.csv and out/leg3_kinetics.png;
#  3. runs jk_analyze --bag on the recording of step 1 (read directly, not
#     played back: the same result on every run of that bag; the hip's
#     motion from the bag's tf, --world-frame world) with --gait:
#     foot strikes and offs from the plate, strides normalised to the gait
#     cycle, mean +- SD in N m/kg and W/kg, the figure (out/gait/).
# Everything runs through rosrun / roslaunch, as a user would. The ROS master
# is private, on port $JK_PORT (default 11411).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
# what the demo runs, not the test suite (scripts/test.sh builds that)
JK_BUILD_TARGETS="jk_simulator joint_kinetics_node jk_analyze joint_kinetics_generate_messages" \
  scripts/build.sh build
# shellcheck source=scripts/ros_env.sh
source scripts/ros_env.sh
mkdir -p out
rm -f out/demo.bag

echo "== 1. live: simulator (moving hip) -> joint_kinetics_node, 10 s (launch/demo.launch) =="
roslaunch -p "${JK_PORT:-11411}" joint_kinetics demo.launch duration:=10 rviz:=false moving_hip:=true \
  record:="$PWD/out/demo.bag" \
  >out/demo_launch.log 2>&1 || { tail -20 out/demo_launch.log >&2; echo "demo: roslaunch failed (out/demo_launch.log)" >&2; exit 1; }
echo "node vs simulator truth (moment on the distal segment, counter-clockwise positive; power + = generation):"
/usr/bin/python3 scripts/compare_truth.py out/demo.bag out/demo_kinetics.png \
  --title "leg3 on the simulator's treadmill, moving hip: joint_kinetics_node (live) vs applied efforts"
echo "plot: out/demo_kinetics.png   recording: out/demo.bag   log: out/demo_launch.log"

echo
echo "== 2. offline: jk_analyze on the example trial =="
rosrun joint_kinetics jk_analyze --urdf urdf/leg3.urdf \
  --states data/leg3_trial_states.csv --wrenches data/leg3_trial_wrenches.csv \
  --gravity 0,-9.81,0 --out out/leg3_kinetics.csv
echo "jk_analyze: $(($(wc -l <out/leg3_kinetics.csv) - 1)) samples -> out/leg3_kinetics.csv"
echo "Per joint, normalised by the subject's 70 kg (moment on the distal segment, counter-clockwise positive):"
/usr/bin/python3 scripts/plot_kinetics.py out/leg3_kinetics.csv out/leg3_kinetics.png --mass 70 \
  --title "leg3 example trial: joint moments and powers (jk_analyze, 6 Hz zero-lag)"
echo "plot: out/leg3_kinetics.png"

echo
echo "== 3. offline: gait cycles of the live recording (jk_analyze --bag out/demo.bag --gait foot) =="
rm -rf out/gait
rosrun joint_kinetics jk_analyze --urdf urdf/leg3.urdf --bag out/demo.bag \
  --wrench /force_plate/wrench=foot --gravity 0,-9.81,0 --world-frame world --gait foot --mass 70 \
  --conventions config/conventions_leg3.yaml --report out/gait --out out/demo_offline.csv
/usr/bin/python3 - out/gait <<'PY'
import csv, sys
d = sys.argv[1]
s = next(csv.DictReader(open(d + "/summary.csv")))
print("foot: %s strides accepted, %s rejected, %s incomplete at the ends; stance %.1f %% of the cycle; stride %.3f +- %.3f s"
      % (s["accepted"], s["rejected"], s["incomplete"], float(s["stance_percent_mean"]),
         float(s["duration_mean"]), float(s["duration_sd"])))
PY
echo "report: out/gait/ (events.csv strides.csv cycle.csv units.csv gait.png)   per sample: out/demo_offline.csv"
