#!/usr/bin/env bash
# Soak and load of joint_kinetics_node (issue 10 section 4; a measurement,
# not part of the test command):
#
#   scripts/soak.sh [MIN_1KHZ] [MIN_5KHZ] [MIN_STRESSED]     (default 10 2 2)
#
# One node (robot_description urdf/arm7.urdf, two wrench inputs in link
# frames, wrench_wait 5 ms, no low-pass) runs through three phases, each
# driven by jk_latency (joint states with a wrench on each input before each
# one, all with the same stamp):
#   1. 1 kHz for MIN_1KHZ minutes;
#   2. 5 kHz for MIN_5KHZ minutes;
#   3. 1 kHz for MIN_STRESSED minutes with stress-ng loading both cores.
# It reports per phase the joint states sent, the outputs received and lost
# (matched by stamp: each joint state must come back once) with the latency
# median and p99, and for the node: RSS and page faults (minor, major) 30 s
# into phase 1 (after warm-up) and at the end of every phase, and its
# compute-time histogram (/diagnostics, since the start). Needs a build
# (scripts/build.sh) and installs stress-ng (and, for JK_SOAK_PERF=1,
# linux-perf) if missing. The ROS master is private, port $JK_SOAK_PORT
# (default 11611); logs in a temporary
# directory, printed last. JK_SOAK_PERF=1: perf records every page fault of
# the node after warm-up with its call stack (perf script output in the
# logs, faults.txt; each fault's innermost frames printed).
set -euo pipefail
cd "$(dirname "$0")/.."
m1=${1:-10} m2=${2:-2} m3=${3:-2}
for m in "$m1" "$m2" "$m3"; do
  [[ $m =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "usage: $0 [MIN_1KHZ] [MIN_5KHZ] [MIN_STRESSED]" >&2; exit 2; }
done
devel=${JK_DEVEL:-$PWD/devel}
bin=$devel/lib/joint_kinetics
for exe in jk_latency joint_kinetics_node; do
  [ -x "$bin/$exe" ] || { echo "soak: $bin/$exe is missing: build first (scripts/build.sh)" >&2; exit 1; }
done
missing=()
command -v stress-ng >/dev/null || missing+=(stress-ng)
[ "${JK_SOAK_PERF:-0}" != 1 ] || command -v perf >/dev/null || missing+=(linux-perf)
if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get install -y -q "${missing[@]}" >/dev/null
fi
export PATH=/usr/bin:$PATH
set +u
# shellcheck disable=SC1091
source "$devel/setup.bash"
set -u
port=${JK_SOAK_PORT:-11611}
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1
unset ROS_HOSTNAME
logs=$(mktemp -d /tmp/soak.XXXXXX)
export ROS_LOG_DIR=$logs ROS_HOME=$logs
# shellcheck source=scripts/private_master.sh
source scripts/private_master.sh
fail() { echo "soak: $*; logs in $logs" >&2; exit 1; }

node="" meas="" sampler="" stress="" perf_rec=""
cleanup() {
  for p in "$stress" "$sampler" "$meas" "$perf_rec" "$node"; do [ -z "$p" ] || jk_stop "$p"; done
  jk_stop_master
}
trap cleanup EXIT
trap 'exit 1' INT TERM

jk_start_master "$port" "$logs"
rosparam set -t urdf/arm7.urdf /robot_description || fail "could not set robot_description"
cat >"$logs/node.yaml" <<'EOF'
external_wrenches: [{topic: wrench_0, link: hand}, {topic: wrench_1, link: forearm}]
wrench_wait: 0.005
cutoff_hz: 0
watchdog_timeout: 30.0
EOF
rosparam load "$logs/node.yaml" /joint_kinetics_node || fail "could not load the node's parameters"
"$bin/joint_kinetics_node" __name:=joint_kinetics_node >"$logs/node.log" 2>&1 &
node=$!
sleep 2
kill -0 "$node" 2>/dev/null || fail "joint_kinetics_node did not start (log: $logs/node.log)"

# the node's RSS (kB) and page faults, every 5 s: "seconds rss_kb minflt majflt"
t_start=$(date +%s)
( while kill -0 "$node" 2>/dev/null; do
    rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$node/status" 2>/dev/null || echo 0)
    read -r minflt majflt < <(awk '{print $10, $12}' "/proc/$node/stat" 2>/dev/null || echo "0 0")
    echo "$(( $(date +%s) - t_start )) $rss $minflt $majflt"
    sleep 5
  done ) >"$logs/mem.txt" &
sampler=$!
snap() {  # "rss_kb minflt majflt" of the node now
  echo "$(awk '/^VmRSS:/ {print $2}' "/proc/$node/status") $(awk '{print $10, $12}' "/proc/$node/stat")"
}

results=$logs/results.txt
: >"$results"
phase() {  # name rate minutes [stress]
  local name=$1 rate=$2 minutes=$3 secs
  secs=$(awk -v m="$minutes" 'BEGIN { printf "%.0f", 60 * m }')
  echo "soak: $name: $rate Hz for $secs s${4:+, stress-ng on both cores}" >&2
  if [ -n "${4:-}" ]; then
    stress-ng --cpu 2 --timeout "$((secs + 10))s" >"$logs/stress.log" 2>&1 &
    stress=$!
  fi
  "$bin/jk_latency" --target "$name" --rate "$rate" --duration "$secs" --warmup 2 --drain 1 \
    --wrench hand --wrench forearm >"$logs/result-$name.txt" 2>"$logs/jk_latency-$name.log" &
  meas=$!
  if [ "$name" = 1khz ]; then
    sleep 30
    echo "warm $(snap)" >>"$results"
    if [ "${JK_SOAK_PERF:-0}" = 1 ]; then
      perf record -q -e page-faults -c 1 -g -p "$node" -o "$logs/faults.data" 2>"$logs/perf.log" &
      perf_rec=$!
    fi
  fi
  wait "$meas" || fail "jk_latency failed in phase $name (log: $logs/jk_latency-$name.log)"
  meas=""
  if [ -n "$stress" ]; then jk_stop "$stress"; stress=""; fi
  echo "end-$name $(snap)" >>"$results"
}
phase 1khz 1000 "$m1"
phase 5khz 5000 "$m2"
phase stressed 1000 "$m3" stress
timeout 10 rostopic echo -n 1 /diagnostics >"$logs/diagnostics.txt" 2>&1 || true
if [ -n "$perf_rec" ]; then
  kill -INT "$perf_rec"
  wait "$perf_rec" || true
  perf_rec=""
  perf script -i "$logs/faults.data" >"$logs/faults.txt" 2>>"$logs/perf.log" || true
fi

echo
echo "phase     rate_hz  sent     received  lost   breaks  median_us  p99_us   (breaks: jk_latency's own hold-ups, 2 outputs withheld at each)"
for name in 1khz 5khz stressed; do
  read -r _ rate med p99 _ sent recv lost breaks <"$logs/result-$name.txt"
  printf '%-9s %-8s %-8s %-9s %-6s %-7s %-10s %s\n' "$name" "$rate" "$sent" "$recv" "$lost" "$breaks" "$med" "$p99"
done
echo
echo "node     RSS kB   minor faults  major faults   (after warm-up, 30 s into phase 1; then each phase's end)"
while read -r tag rss minflt majflt; do
  printf '%-14s %-8s %-13s %s\n' "$tag" "$rss" "$minflt" "$majflt"
done <"$results"
read -r _ rss0 min0 maj0 < <(grep '^warm' "$results")
read -r _ rss1 min1 maj1 < <(tail -1 "$results")
echo "RSS growth after warm-up: $((rss1 - rss0)) kB; page faults after warm-up: $((min1 - min0)) minor, $((maj1 - maj0)) major"
echo
if [ -s "$logs/faults.txt" ]; then
  echo "page faults perf recorded after warm-up, innermost frames of each ($logs/faults.txt):"
  awk '/page-faults/ { n = 0; print ""; print; next } NF && n < 8 { print "   " $2; n++ }' "$logs/faults.txt"
  echo
fi
echo "compute time histogram (us, since the start; /diagnostics):"
/usr/bin/python3 - "$logs/diagnostics.txt" <<'EOF'
import sys
import yaml
doc = yaml.safe_load(open(sys.argv[1]).read().split("\n---")[0])
for status in doc.get("status", []):
    for kv in status.get("values", []):
        if kv["key"].startswith("compute time histogram"):
            print(kv["value"])
EOF
echo "logs: $logs"
