#!/usr/bin/env bash
# End-to-end latency of joint_kinetics_node and of its nodelet against a pure
# relay, side by side in one run (a benchmark, not a test):
#
#   scripts/bench_latency.sh [DURATION_S]      (default 60 s per case)
#
# On a private roscore (port $JK_BENCH_PORT, default 11511) with
# robot_description = urdf/arm7.urdf (7 DOF), for each rate in 1000 and
# 5000 Hz, three targets are measured, each sample joint_states ->
# target -> joint_efforts:
#   relay    `topic_tools relay joint_states joint_efforts`, a process, with
#            jk_latency in another process: the loopback floor;
#   node     joint_kinetics_node (cutoff_hz 0, so its output stamp is the
#            input stamp; no wrenches), a process, with jk_latency;
#   nodelet  joint_kinetics/KineticsNodelet with the same parameters and the
#            joint_kinetics/LatencyProbe nodelet (jk_latency's measurement)
#            in ONE nodelet manager: messages pass as shared pointers.
# They run in alternating blocks: $JK_BENCH_BLOCKS (default 6) blocks of
# DURATION_S/BLOCKS each per target, in the order relay node nodelet,
# nodelet node relay, relay node nodelet, ... (a drift of the shared machine
# that is linear over two blocks hits all three alike), each block after a
# 2 s warm-up of its own. Only one target runs (and publishes joint_efforts)
# at a time; it is started afresh for each block. The samples of a target's
# blocks are pooled: the table "target rate_hz median_us p99_us max_us sent
# received lost" is over all of them, followed by the node/relay ratios
# against the targets (1.2x median, 1.5x p99, 0 lost) and the nodelet's
# ratios to the relay and the node. Before it, every block's own line and
# the spread over blocks show how much the machine moved.
#
# JK_BENCH_CPUS="T M" pins the target to CPU list T and jk_latency to M
# (taskset; the same for relay and node; the nodelet manager, which holds
# both, is pinned to T); unset, nothing is pinned.
#
# Executables come from the devel space $JK_DEVEL (default devel/, the one
# scripts/build.sh makes). Exit status 1 on a setup error (nothing built, port
# taken, a process that does not start); the benchmark result itself does not
# change the status. Logs (every process's output, each block's samples): a
# temporary directory, kept, its path printed last.
#
# The relay is topic_tools' own, as it is: it subscribes without tcpNoDelay
# and with queues of 10 (so at 5 kHz a hold-up of 2 ms makes it drop
# messages); the node asks for tcpNoDelay and queues 1000.
set -euo pipefail
cd "$(dirname "$0")/.."
duration=${1:-60}
[[ $duration =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "usage: $0 [DURATION_S]" >&2; exit 2; }
blocks=${JK_BENCH_BLOCKS:-6}
[[ $blocks =~ ^[1-9][0-9]*$ ]] || { echo "bench_latency: JK_BENCH_BLOCKS must be a positive integer" >&2; exit 2; }
block_s=$(awk -v d="$duration" -v b="$blocks" 'BEGIN { printf "%.3f", d / b }')
awk -v s="$block_s" 'BEGIN { exit !(s > 0) }' ||
  { echo "bench_latency: DURATION_S/JK_BENCH_BLOCKS must be > 0" >&2; exit 2; }
pin_target=() pin_meas=()
if [ -n "${JK_BENCH_CPUS:-}" ]; then
  read -r cpu_t cpu_m extra <<<"$JK_BENCH_CPUS"
  if [ -z "${cpu_m:-}" ] || [ -n "${extra:-}" ]; then
    echo "bench_latency: JK_BENCH_CPUS must be \"T M\" (two CPU lists)" >&2
    exit 2
  fi
  pin_target=(taskset -c "$cpu_t") pin_meas=(taskset -c "$cpu_m")
  if ! "${pin_target[@]}" true || ! "${pin_meas[@]}" true; then
    echo "bench_latency: JK_BENCH_CPUS='$JK_BENCH_CPUS': not CPUs taskset can use" >&2
    exit 2
  fi
fi
devel=${JK_DEVEL:-$PWD/devel}
port=${JK_BENCH_PORT:-11511}
bin=$devel/lib/joint_kinetics
for exe in $bin/jk_latency $bin/joint_kinetics_node $devel/lib/libjk_nodelet.so $devel/lib/libjk_latency_nodelet.so; do
  [ -e "$exe" ] || { echo "bench_latency: $exe is missing: build first (scripts/build.sh)" >&2; exit 1; }
done
export PATH=/usr/bin:$PATH
set +u  # catkin's setup scripts read unset variables
# shellcheck disable=SC1091
source "$devel/setup.bash"
set -u
command -v roscore >/dev/null || { echo "bench_latency: roscore not found" >&2; exit 1; }
[ -x /usr/lib/topic_tools/relay ] || command -v rosrun >/dev/null ||
  { echo "bench_latency: topic_tools is not installed" >&2; exit 1; }
[ -x /usr/lib/nodelet/nodelet ] || { echo "bench_latency: the nodelet manager is not installed" >&2; exit 1; }

export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1
unset ROS_HOSTNAME
logs=$(mktemp -d /tmp/bench_latency.XXXXXX)
export ROS_LOG_DIR=$logs ROS_HOME=$logs
# shellcheck source=scripts/private_master.sh
source scripts/private_master.sh
fail() { echo "bench_latency: $*; logs in $logs" >&2; exit 1; }

target="" meas="" loaders=""
cleanup() {
  [ -z "$meas" ] || jk_stop "$meas"
  [ -z "$target" ] || jk_stop "$target"
  jk_stop_master
}
trap cleanup EXIT
trap 'exit 1' INT TERM

jk_start_master "$port" "$logs"
rosparam set -t urdf/arm7.urdf /robot_description || fail "could not set robot_description"

blocks_txt=$logs/blocks.txt  # per block: block target rate_hz median p99 max sent received lost breaks
: >"$blocks_txt"
relay=(/usr/lib/topic_tools/relay)
[ -x "${relay[0]}" ] || relay=(rosrun topic_tools relay)  # rosrun execs: $! is the relay
targets=(relay node nodelet)
node_params=(_cutoff_hz:=0 _watchdog_timeout:=30)
for rate in 1000 5000; do
  for ((b = 1; b <= blocks; b++)); do
    order=("${targets[@]}")
    ((b % 2)) || order=(nodelet node relay)
    for name in "${order[@]}"; do
      tag=$name-$rate-$b
      echo "bench_latency: $name at $rate Hz, block $b of $blocks, $block_s s" >&2
      if [ "$name" = nodelet ]; then
        # the manager with both nodelets; the probe writes its result file
        rm -f "$logs/result-$tag.txt"
        "${pin_target[@]}" /usr/lib/nodelet/nodelet manager __name:=jk_manager >"$logs/$tag.log" 2>&1 &
        target=$!
        /usr/lib/nodelet/nodelet load joint_kinetics/KineticsNodelet jk_manager __name:=joint_kinetics \
          "${node_params[@]}" _sample_rate_hz:="$rate" >"$logs/load-kinetics-$tag.log" 2>&1 &
        loaders=$!
        /usr/lib/nodelet/nodelet load joint_kinetics/LatencyProbe jk_manager __name:=probe _rate:="$rate" \
          _duration:="$block_s" _samples:="$logs/samples-$tag.txt" _result:="$logs/result-$tag.txt" \
          >"$logs/load-probe-$tag.log" 2>&1 &
        loaders="$loaders $!"
        for _ in $(seq $((${block_s%.*} * 10 + 300))); do
          [ -e "$logs/result-$tag.txt" ] && break
          kill -0 "$target" 2>/dev/null || break
          sleep 0.1
        done
        # shellcheck disable=SC2086  # two pids
        for pid in $loaders; do jk_stop "$pid"; done
        [ -e "$logs/result-$tag.txt" ] || { tail -5 "$logs/$tag.log" >&2; fail "the nodelet probe gave no result at $rate Hz"; }
        if grep -q '^error:' "$logs/result-$tag.txt"; then
          tail -5 "$logs/$tag.log" >&2
          fail "nodelet at $rate Hz: $(cat "$logs/result-$tag.txt")"
        fi
        cp "$logs/$tag.log" "$logs/jk_latency-$tag.log"  # the probe's notes are the manager's output
      else
        if [ "$name" = relay ]; then
          "${pin_target[@]}" "${relay[@]}" joint_states joint_efforts >"$logs/$tag.log" 2>&1 &
        else
          "${pin_target[@]}" "$bin/joint_kinetics_node" "${node_params[@]}" _sample_rate_hz:="$rate" \
            >"$logs/$tag.log" 2>&1 &
        fi
        target=$!
        # in the background: a signal interrupts `wait` (not a foreground command)
        "${pin_meas[@]}" "$bin/jk_latency" --target "$name" --rate "$rate" --duration "$block_s" \
          --samples "$logs/samples-$tag.txt" >"$logs/result-$tag.txt" 2>"$logs/jk_latency-$tag.log" &
        meas=$!
        status=0
        wait "$meas" || status=$?
        meas=""
        cat "$logs/jk_latency-$tag.log" >&2
        [ "$status" = 0 ] || { tail -5 "$logs/$tag.log" >&2; fail "jk_latency failed against $name at $rate Hz"; }
      fi
      kill -0 "$target" 2>/dev/null || fail "$name exited during the run"
      # a stamp that comes back twice or was never sent: something else
      # publishes joint_states or joint_efforts (a stray relay), and latencies
      # would be the faster of two paths
      if grep -q "duplicate and" "$logs/jk_latency-$tag.log"; then
        fail "$name at $rate Hz: duplicate or unknown stamps: another publisher on joint_states or joint_efforts?"
      fi
      jk_stop "$target"
      target=""
      echo "$b $(cat "$logs/result-$tag.txt")" >>"$blocks_txt"
    done
  done
done

# pooled over a target's blocks: nearest-rank percentiles of all samples,
# counts summed
results=$logs/results.txt
: >"$results"
for rate in 1000 5000; do
  for name in "${targets[@]}"; do
    read -r sent received lost < <(awk -v n="$name" -v r="$rate" '$2 == n && $3 == r { s += $7; v += $8; l += $9 }
      END { print s, v, l }' "$blocks_txt")
    cat "$logs/samples-$name-$rate-"*.txt | sort -g | awk -v n="$name" -v r="$rate" -v s="$sent" -v v="$received" -v l="$lost" '
      { x[NR] = $1 }
      END {
        if (NR == 0) { printf "%s %d nan nan nan %d %d %d\n", n, r, s, v, l; exit }
        m = int(0.5 * NR); if (m < 0.5 * NR) m++
        p = int(0.99 * NR); if (p < 0.99 * NR) p++
        printf "%s %d %.1f %.1f %.1f %d %d %d\n", n, r, x[m < 1 ? 1 : m], x[p < 1 ? 1 : p], x[NR], s, v, l
      }' >>"$results"
  done
done

echo
echo "per block (in the order run):"
{
  echo "block target rate_hz median_us p99_us max_us sent received lost breaks"
  cat "$blocks_txt"
} | column -t
echo
awk '
  { key = $2 " " $3; n[key]++
    if (n[key] == 1 || $4 < mlo[key]) mlo[key] = $4; if (n[key] == 1 || $4 > mhi[key]) mhi[key] = $4
    if (n[key] == 1 || $5 < plo[key]) plo[key] = $5; if (n[key] == 1 || $5 > phi[key]) phi[key] = $5 }
  END {
    for (rate = 1000; rate <= 5000; rate += 4000)
      for (t = 0; t < 3; t++) { name = t == 0 ? "relay" : t == 1 ? "node" : "nodelet"; key = name " " rate
        printf "spread over %d blocks: %-7s %d Hz: median %.1f..%.1f us, p99 %.1f..%.1f us\n",
          n[key], name, rate, mlo[key], mhi[key], plo[key], phi[key] }
  }' "$blocks_txt"

echo
echo "pooled over all blocks ($duration s per target and rate):"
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
      printf "%d Hz: nodelet/relay median %.2f, p99 %.2f; nodelet/node median %.2f, p99 %.2f; nodelet lost %d\n",
        r, med["nodelet " r] / med["relay " r], p99["nodelet " r] / p99["relay " r],
        med["nodelet " r] / med["node " r], p99["nodelet " r] / p99["node " r], lost["nodelet " r]
    }
  }' "$results"
echo "logs: $logs"
