#!/usr/bin/env bash
# The main job on bundled data: installs the Debian packages, builds, then
# runs jk_analyze (through rosrun, as a user would) on the example trial --
# a hip-fixed stance phase of walking on urdf/leg3.urdf with a 1 kHz force
# plate under the foot -- prints a table of joint moments, powers and work
# and writes out/leg3_kinetics.csv and out/leg3_kinetics.png.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh build
export PATH=/usr/bin:$PATH
# catkin's setup scripts read unset variables
set +u
source devel/setup.bash
set -u
mkdir -p out
rosrun joint_kinetics jk_analyze --urdf urdf/leg3.urdf \
  --states data/leg3_trial_states.csv --wrenches data/leg3_trial_wrenches.csv \
  --gravity 0,-9.81,0 --out out/leg3_kinetics.csv
echo "jk_analyze: $(($(wc -l <out/leg3_kinetics.csv) - 1)) samples -> out/leg3_kinetics.csv"
echo "Per joint, normalised by the subject's 70 kg (moment on the distal segment, counter-clockwise positive):"
/usr/bin/python3 scripts/plot_kinetics.py out/leg3_kinetics.csv out/leg3_kinetics.png --mass 70 \
  --title "leg3 example trial: joint moments and powers (jk_analyze, 6 Hz zero-lag)"
echo "plot: out/leg3_kinetics.png"
