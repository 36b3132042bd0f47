#!/usr/bin/env bash
# Faults a live system meets (issue 10 section 5), against the built
# joint_kinetics_node on a private master (robot_description urdf/arm7.urdf),
# each with its expected behaviour:
#   joint_state_publisher  the joint-state publisher (jk_latency, 2 s at
#                          1 kHz) ends and a new one starts 1 s later: the
#                          node trips its watchdog meanwhile (ERROR "stopped
#                          publishing") and answers the new one with 0 lost
#                          ("valid again").
#   wrench_publisher       with one wrench input (stale_wrench skip), its
#                          publisher (test/faults/wrench_publisher.py, 200 Hz)
#                          is killed (SIGKILL) and a new one starts 1 s later:
#                          the node warns of stale wrenches meanwhile and then
#                          answers joint states with 0 lost.
#   master_exit            the master is killed and a new one started: the node
#                          (~master_restart exit, the default) ends within 5 s
#                          with exit status 1 and a FATAL naming the restart.
#   master_keep            the same with ~master_restart keep while jk_latency
#                          streams through it for 8 s: 0 lost (connections
#                          made before the restart go on), the node logs the
#                          ERROR and still runs.
#   loop_playback          `rosbag play --loop --clock` (launch/playback.launch)
#                          of the first 0.5 s of data/leg3_sim.bag for at
#                          least 20 loops: exactly one reset (clock jump back)
#                          per loop, and each loop's first output within one
#                          joint-state period of the bag's first joint state
#                          (test/faults/loop_bag.py).
# "0 lost" above: none but the 2 outputs the node withholds after each of
# jk_latency's own hold-ups of more than 10 periods (a timing break to it).
#   test/faults/restarts.sh DEVEL RESULTS_DIR [CHECK...]
# One JUnit XML test case per check in RESULTS_DIR/faults_<check>.xml (a
# check not reached stays failed); logs in RESULTS_DIR/faults/. With CHECKs
# (names above), only those run (to reproduce one), the others stay failed. Last line
# "restarts: N passed, M failed"; exit status 1 if any failed.
set -uo pipefail
# shellcheck source=test/faults/fault_env.sh
source "$(dirname "$0")/fault_env.sh"
fault_env faults "$1" "$2"
bin=$devel/lib/joint_kinetics
checks=(joint_state_publisher wrench_publisher master_exit master_keep loop_playback)
selected=("${@:3}")
[ ${#selected[@]} -gt 0 ] || selected=("${checks[@]}")
for c in "${checks[@]}"; do junit "$results/faults_$c.xml" faults "$c" fail "not reached"; done
passed=0 failed=0
report() {  # CHECK STATUS MESSAGE
  if [ "$2" = 0 ]; then
    junit "$results/faults_$1.xml" faults "$1" pass "$3"
    passed=$((passed + 1))
    echo "restarts $1: ok: $3"
  else
    junit "$results/faults_$1.xml" faults "$1" fail "$3"
    failed=$((failed + 1))
    echo "restarts $1: FAILED: $3"
  fi
}

# run_check CHECK: runs check() in this shell (it starts and stops the
# master and the node, which must stay this shell's children), its one line
# of output the message; a check not selected is skipped
run_check() {
  [[ " ${selected[*]} " == *" $1 "* ]] || return 0
  check >"$logs/$1.msg" 2>&1
  local status=$?
  report "$1" $status "$(tail -1 "$logs/$1.msg")"
}

node="" pubw=""
cleanup() {
  for p in "$pubw" "$node"; do [ -z "$p" ] || jk_stop "$p"; done
  jk_stop_master
}
trap cleanup EXIT

start_master() {
  jk_start_master "$port" "$logs"
  rosparam set -t "$src/urdf/arm7.urdf" /robot_description || fail "could not set robot_description"
}
# start_node NAME ARGS...: the node as /NAME (a name of its own per check:
# private parameters stay on the master), up when its start line is in
# $logs/NAME.log
start_node() {
  local log=$logs/$1.log
  "$bin/joint_kinetics_node" __name:="$@" >"$log" 2>&1 &
  node=$!
  for _ in $(seq 100); do grep -q 'joint_kinetics_node: [0-9]* joints' "$log" && return 0; sleep 0.1; done
  return 1
}
# latency TAG SECONDS [ARGS...]: jk_latency's line in $logs/TAG.txt; prints
# "sent received lost breaks"
latency() {
  local tag=$1 seconds=$2
  shift 2
  "$bin/jk_latency" --target "$tag" --rate 1000 --duration "$seconds" --warmup 1 "$@" \
    >"$logs/$tag.txt" 2>"$logs/$tag.err" || { cat "$logs/$tag.err" >&2; echo "- - - -"; return; }
  awk '{ print $6, $7, $8, $9 }' "$logs/$tag.txt"
}
# nothing_lost SENT RECEIVED LOST BREAKS: something came back, and nothing
# was lost but the 2 outputs the node withholds after each of jk_latency's
# own hold-ups (a timing break to it: latency_probe.h)
nothing_lost() { [ "$2" -gt 0 ] 2>/dev/null && [ "$3" -le $((2 * $4)) ]; }

start_master

# 1. the joint-state publisher ends and another starts
check() {
  local log=$logs/node_js.log a b
  start_node node_js _watchdog_timeout:=0.2 || { echo "node did not start"; return 1; }
  a=$(latency js1 2)
  sleep 1
  b=$(latency js2 2)
  jk_stop "$node"; node=""
  read -r s1 r1 l1 _ <<<"$a"
  read -r s2 r2 l2 _ <<<"$b"
  # shellcheck disable=SC2086  # the four numbers, split on purpose
  nothing_lost $a || { echo "first publisher: sent received lost breaks = $a"; return 1; }
  grep -q 'stopped publishing' "$log" || { echo "no watchdog ERROR between the publishers"; return 1; }
  grep -q 'valid again' "$log" || { echo "no 'valid again' after the new publisher"; return 1; }
  # shellcheck disable=SC2086
  nothing_lost $b || { echo "second publisher: sent received lost breaks = $b"; return 1; }
  echo "first $r1/$s1 back, watchdog tripped in between, second $r2/$s2 back, $l1 + $l2 lost: withheld after hold-ups"
}
run_check joint_state_publisher

# 2. the wrench publisher is killed and another starts
check() {
  local log=$logs/node_wrench.log a b
  # a list of maps: not possible as a command-line parameter
  rosparam set /node_wrench/external_wrenches '[{topic: wrench_0, link: hand}]'
  start_node node_wrench _watchdog_timeout:=30 _stale_wrench:=skip || { echo "node did not start"; return 1; }
  "$src/test/faults/wrench_publisher.py" hand >"$logs/wrench1.log" 2>&1 &
  pubw=$!
  a=$(latency w1 2)
  kill -KILL "$pubw"; wait "$pubw" 2>/dev/null; pubw=""
  # joint states meanwhile: each one stale (skipped, warned)
  timeout 3 "$bin/jk_latency" --target dead --rate 1000 --duration 1 --warmup 0 >/dev/null 2>&1
  "$src/test/faults/wrench_publisher.py" hand >"$logs/wrench2.log" 2>&1 &
  pubw=$!
  sleep 1
  b=$(latency w2 2)
  jk_stop "$pubw"; pubw=""
  jk_stop "$node"; node=""
  read -r s1 r1 l1 _ <<<"$a"
  read -r s2 r2 l2 _ <<<"$b"
  # shellcheck disable=SC2086
  nothing_lost $a || { echo "first wrench publisher: sent received lost breaks = $a"; return 1; }
  grep -q "wrench 'wrench_0': no sample within max_age" "$log" ||
    { echo "no stale-wrench warning while the wrench publisher was dead"; return 1; }
  # shellcheck disable=SC2086
  nothing_lost $b || { echo "after the new wrench publisher: sent received lost breaks = $b"; return 1; }
  echo "before $r1/$s1 back, stale warned while dead, after $r2/$s2 back, $l1 + $l2 lost: withheld after hold-ups"
}
run_check wrench_publisher

# 3. the master restarts; the node exits (default)
check() {
  local log=$logs/node_exit.log status
  start_node node_exit || { echo "node did not start"; return 1; }
  jk_stop_master
  start_master
  for _ in $(seq 50); do kill -0 "$node" 2>/dev/null || break; sleep 0.1; done
  if kill -0 "$node" 2>/dev/null; then echo "the node still runs 5 s after the master restarted"; return 1; fi
  wait "$node"; status=$?; node=""
  [ "$status" = 1 ] || { echo "exit status $status, not 1"; return 1; }
  grep -q 'FATAL.*the ROS master restarted' "$log" || { echo "no FATAL naming the restart"; return 1; }
  echo "exit status 1: $(grep -o 'the ROS master restarted ([^)]*)' "$log" | head -1)"
}
run_check master_exit

# 4. the master restarts; the node keeps serving the connections it has
check() {
  local log=$logs/node_keep.log a meas
  start_node node_keep _master_restart:=keep _watchdog_timeout:=30 || { echo "node did not start"; return 1; }
  "$bin/jk_latency" --target keep --rate 1000 --duration 8 --warmup 1 >"$logs/keep.txt" 2>"$logs/keep.err" &
  meas=$!
  sleep 4
  jk_stop_master
  start_master
  wait "$meas" || { echo "jk_latency: $(cat "$logs/keep.err")"; return 1; }
  a=$(awk '{ print $6, $7, $8, $9 }' "$logs/keep.txt")
  read -r s r l _ <<<"$a"
  kill -0 "$node" 2>/dev/null || { echo "the node exited"; return 1; }
  jk_stop "$node"; node=""
  grep -q 'ERROR.*the ROS master restarted' "$log" || { echo "no ERROR naming the restart"; return 1; }
  # shellcheck disable=SC2086
  nothing_lost $a || { echo "through the restart: sent received lost breaks = $a"; return 1; }
  echo "$r/$s back through the restart, $l lost (withheld after hold-ups), ERROR logged, node still up"
}
run_check master_keep

# 5. looping playback
check() {
  local launch log=$logs/loop_launch.log jumps
  /usr/bin/python3 "$src/test/faults/loop_bag.py" cut "$src/data/leg3_sim.bag" "$logs/short.bag" 0.5 ||
    { echo "could not cut the bag"; return 1; }
  roslaunch joint_kinetics playback.launch bag:="$logs/short.bag" loop:=true required:=false rviz:=false \
    record:="$logs/loop_out.bag" >"$log" 2>&1 &
  launch=$!
  # each loop restarts the node once: its warning, logged at every jump
  for _ in $(seq 600); do
    [ "$(grep -c 'jumped back' "$log")" -ge 21 ] && break
    kill -0 "$launch" 2>/dev/null || break
    sleep 0.1
  done
  # the player first (no more input), then the rest: the recorder closes its bag
  rosnode kill /player >/dev/null 2>&1
  sleep 1
  jumps=$(grep -c 'jumped back' "$log")
  jk_stop "$launch"
  rosparam set /use_sim_time false
  /usr/bin/python3 "$src/test/faults/loop_bag.py" check "$logs/short.bag" "$logs/loop_out.bag" "$jumps"
}
run_check loop_playback

echo "restarts: $passed passed, $failed failed"
[ "$failed" = 0 ]
