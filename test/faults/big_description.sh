#!/usr/bin/env bash
# Large robot descriptions through the parameter server (issue 10 section 5):
# a tree of 1000 revolute joints (test/faults/big_description.py), once as
# it is (~0.3 MB) and once padded with visuals to 50 MB, each set with
# `rosparam set -t` on a private master, then joint_kinetics_node started
# on it. Expected: the node starts (its start line names 1000 joints) and
# answers a joint state of all 1000 joints with 1000 finite efforts.
# Reports per model the time of rosparam set, the node's start time
# (launch to start line) and its peak RSS (VmHWM).
#   test/faults/big_description.sh DEVEL RESULTS_DIR [MEGABYTES ...]   (default 0 50)
# One line per model "big_description N joints, M MB: ..."; a JUnit XML
# test case per model in RESULTS_DIR/big_description_<M>mb.xml; logs in
# RESULTS_DIR/big_description/; exit status 1 if any failed.
set -uo pipefail
# shellcheck source=test/faults/fault_env.sh
source "$(dirname "$0")/fault_env.sh"
fault_env big_description "$1" "$2"
shift 2
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(0 50)
joints=1000

seconds_since() { /usr/bin/python3 -c "import sys, time; print('%.1f' % (time.time() - float(sys.argv[1])))" "$1"; }

# check MEGABYTES: its line last, status 0 when the node answered; runs in
# this shell (the node must stay its child)
check() {
  local urdf=$logs/big_$1mb.urdf log=$logs/node_$1mb.log t0 set_s start_s hwm answer
  /usr/bin/python3 test/faults/big_description.py urdf "$urdf" "$joints" "$1" || { echo "no URDF"; return 1; }
  t0=$(date +%s.%N)
  rosparam set -t "$urdf" /robot_description || { echo "rosparam set failed"; return 1; }
  set_s=$(seconds_since "$t0")
  t0=$(date +%s.%N)
  "$devel/lib/joint_kinetics/joint_kinetics_node" __name:=big_"$1"mb >"$log" 2>&1 &
  fault_child=$!
  for _ in $(seq 1200); do
    grep -q "joint_kinetics_node: $joints joints" "$log" && break
    kill -0 "$fault_child" 2>/dev/null || break
    sleep 0.1
  done
  if ! grep -q "joint_kinetics_node: $joints joints" "$log"; then
    echo "the node did not start: $(tail -1 "$log")"
    return 1  # cleanup stops it
  fi
  start_s=$(seconds_since "$t0")
  hwm=$(awk '/^VmHWM:/ {printf "%.0f", $2 / 1024}' "/proc/$fault_child/status")
  answer=$(/usr/bin/python3 test/faults/big_description.py probe "$joints" 30 2>&1 | tail -1)
  jk_stop "$fault_child"
  fault_child=""
  echo "$(stat -c %s "$urdf" | awk '{printf "%.1f", $1 / 1e6}') MB: rosparam set ${set_s} s, node start ${start_s} s, peak RSS ${hwm} MB, $answer"
  [[ $answer == "answered $joints joints" ]]
}

jk_start_master "$port" "$logs"
failed=0
for mb in "${sizes[@]}"; do
  check "$mb" >"$logs/$mb.msg" 2>&1
  status=$?
  line=$(tail -1 "$logs/$mb.msg")
  [ -z "$fault_child" ] || { jk_stop "$fault_child"; fault_child=""; }
  if [ "$status" = 0 ]; then
    junit "$results/big_description_${mb}mb.xml" big_description "big_description_${mb}mb" pass "$line"
  else
    junit "$results/big_description_${mb}mb.xml" big_description "big_description_${mb}mb" fail "$line"
    failed=1
  fi
  echo "big_description $joints joints, $mb MB padding: $line"
done
exit $failed
