#!/usr/bin/env bash
# End-to-end latency of joint_kinetics_node against a pure relay, side by side
# in one run (issue 3's performance check; a benchmark, not a test):
#
#   scripts/bench_latency.sh [DURATION_S]      (default 60 s per case)
#
# On a private roscore (port $JK_BENCH_PORT, default 11511) with
# robot_description = urdf/arm7.urdf (7 DOF), for each rate in 1000 and
# 5000 Hz: first `topic_tools relay joint_states joint_efforts`, then
# joint_kinetics_node (cutoff_hz 0, so its output stamp is the input stamp; no
# wrenches), each measured by jk_latency for DURATION_S after a 2 s warm-up.
# Only one of them runs (and publishes joint_efforts) at a time. Prints the
# table "target rate_hz median_us p99_us max_us sent received lost" and the
# node/relay ratios against the targets (1.2x median, 1.5x p99, 0 lost).
#
# Executables come from the devel space $JK_DEVEL (default devel/, the one
# scripts/build.sh makes). Exit status 1 on a setup error (nothing built, port
# taken, a process that does not start); the benchmark result itself does not
# change the status. Logs (every process's output): a temporary directory,
# kept, its path printed last.
#
# The relay is topic_tools' own, as it is: it subscribes without tcpNoDelay
# and with queues of 10 (so at 5 kHz a hold-up of 2 ms makes it drop
# messages); the node asks for tcpNoDelay and queues 1000.
set -euo pipefail
cd "$(dirname "$0")/.."
duration=${1:-60}
[[ $duration =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "usage: $0 [DURATION_S]" >&2; exit 2; }
devel=${JK_DEVEL:-$PWD/devel}
port=${JK_BENCH_PORT:-11511}
bin=$devel/lib/joint_kinetics
for exe in jk_latency joint_kinetics_node; do
  [ -x "$bin/$exe" ] || { echo "bench_latency: $bin/$exe is missing: build first (scripts/build.sh)" >&2; exit 1; }
done
export PATH=/usr/bin:$PATH
set +u  # catkin's setup scripts read unset variables
# shellcheck disable=SC1091
source "$devel/setup.bash"
set -u
command -v roscore >/dev/null || { echo "bench_latency: roscore not found" >&2; exit 1; }
[ -x /usr/lib/topic_tools/relay ] || command -v rosrun >/dev/null ||
  { echo "bench_latency: topic_tools is not installed" >&2; exit 1; }

export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1
unset ROS_HOSTNAME
logs=$(mktemp -d /tmp/bench_latency.XXXXXX)
export ROS_LOG_DIR=$logs ROS_HOME=$logs
fail() { echo "bench_latency: $*; logs in $logs" >&2; exit 1; }

core="" target="" meas=""
stop() {  # stop PID politely (roscpp unregisters on SIGINT), then for sure
  local pid=$1
  kill -INT "$pid" 2>/dev/null || return 0
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  kill -KILL "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
}
cleanup() {
  [ -z "$meas" ] || stop "$meas"
  [ -z "$target" ] || stop "$target"
  # roscore runs in its own process group (setsid): rosmaster and rosout too
  if [ -n "$core" ]; then
    kill -INT -- "-$core" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$core" 2>/dev/null || break; sleep 0.1; done
    kill -KILL -- "-$core" 2>/dev/null || true
    wait "$core" 2>/dev/null || true
  fi
}
trap cleanup EXIT
trap 'exit 1' INT TERM

if timeout 5 rosparam list >/dev/null 2>&1; then fail "a ROS master already runs on port $port"; fi
setsid roscore -p "$port" >"$logs/roscore.log" 2>&1 &
core=$!
for _ in $(seq 100); do timeout 5 rosparam list >/dev/null 2>&1 && break; sleep 0.2; done
timeout 5 rosparam list >/dev/null 2>&1 || fail "roscore on port $port did not start"
rosparam set -t urdf/arm7.urdf /robot_description || fail "could not set robot_description"

results=$logs/results.txt
: >"$results"
for rate in 1000 5000; do
  for name in relay node; do
    if [ "$name" = relay ]; then
      rosrun topic_tools relay joint_states joint_efforts >"$logs/$name-$rate.log" 2>&1 &
    else
      "$bin/joint_kinetics_node" _cutoff_hz:=0 _sample_rate_hz:="$rate" _watchdog_timeout:=30 \
        >"$logs/$name-$rate.log" 2>&1 &
    fi
    target=$!
    echo "bench_latency: $name at $rate Hz for $duration s" >&2
    # in the background: a signal interrupts `wait` (not a foreground command)
    "$bin/jk_latency" --target "$name" --rate "$rate" --duration "$duration" >>"$results" \
      2> >(tee -a "$logs/jk_latency-$name-$rate.log" >&2) &
    meas=$!
    wait "$meas" || { tail -5 "$logs/$name-$rate.log" >&2; fail "jk_latency failed against $name at $rate Hz"; }
    meas=""
    kill -0 "$target" 2>/dev/null || fail "$name exited during the run"
    stop "$target"
    target=""
  done
done

echo
{
  echo "target rate_hz median_us p99_us max_us sent received lost"
  cat "$results"
} | column -t
echo
awk '
  { med[$1 " " $2] = $3; p99[$1 " " $2] = $4; lost[$1 " " $2] = $8 }
  END {
    for (r = 1000; r <= 5000; r += 4000) {
      m = med["node " r] / med["relay " r]; p = p99["node " r] / p99["relay " r]
      printf "%d Hz: node/relay median %.2f (target <= 1.2: %s), p99 %.2f (<= 1.5: %s), node lost %d (%s)\n",
        r, m, m <= 1.2 ? "met" : "MISSED", p, p <= 1.5 ? "met" : "MISSED", lost["node " r],
        lost["node " r] == 0 ? "met" : "MISSED"
    }
  }' "$results"
echo "logs: $logs"
