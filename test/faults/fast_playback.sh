#!/usr/bin/env bash
# Fast playback (issue 10 section 4): one stance of data/leg3_sim.bag with
# its force plate at 10 kHz (test/faults/fast_bag.py make) played through
# launch/playback.launch at each RATE (default 1 5 20: up to 20 kHz joint
# states and 200 kHz wrenches), the node's /joint_efforts and /diagnostics
# recorded, and scored against the simulator's truth and the first rate's
# outputs (fast_bag.py score).
# Expected, of every joint state that reached the node ("joint_states
# received (total)"): answered, or its loss flagged (/diagnostics ERROR "...
# got no output" and "lost joint states (total)" covering it). What is
# answered is right: at the first rate the hip RMS error against the truth
# at most MAX_ERROR % of its peak (default 8; 5.4 % measured at -r 1, nearly
# all of it the heel-strike transient a causal differentiator answers late),
# and at every rate every recorded output within MAX_OFF % of the peak
# (default 5) of the first rate's at the same stamp (a wrench held or
# interpolated over lost samples was off by tens of %; lost neighbouring
# joint states, in either run, change the differentiator's stencil: up to
# 0.95 % seen). playback.launch with required:=false keeps the player alive
# until everything it queued has arrived; joint states it never delivered
# (a node that subscribed after playback began) are reported, not failed:
# nothing can flag them.
#   test/faults/fast_playback.sh DEVEL RESULTS_DIR [RATE ...]
# One line per run "fast_playback -r RATE: <fast_bag.py score's line>: ok|
# what failed"; logs in RESULTS_DIR/fast_playback/; a JUnit XML test case per
# run in RESULTS_DIR/fast_playback_<K>_r<RATE>.xml (K: 1, 2, ... in the order
# of the rates); exit status 1 if any failed.
set -uo pipefail
# shellcheck source=test/faults/fault_env.sh
source "$(dirname "$0")/fault_env.sh"
fault_env fast_playback "$1" "$2"
shift 2
rates=("$@")
[ ${#rates[@]} -gt 0 ] || rates=(1 5 20)
max_error=${MAX_ERROR:-8}
max_off=${MAX_OFF:-5}
reference=""

rm -f "$results"/fast_playback_*.xml  # a run with other rates leaves none behind
bag=$logs/stance.bag
/usr/bin/python3 test/faults/fast_bag.py make data/leg3_sim.bag "$bag" || fail "could not make the bag"
jk_start_master "$port" "$logs"
failed=0 k=0
for rate in "${rates[@]}"; do
  k=$((k + 1))
  out=$logs/out_${k}_r$rate.bag log=$logs/launch_${k}_r$rate.log
  roslaunch joint_kinetics playback.launch bag:="$bag" rate:="$rate" required:=false rviz:=false \
    truth:=false record:="$out" >"$log" 2>&1 &
  fault_child=$!
  # required:=false keeps the player alive after the bag (--keep-alive)
  # until everything it queued is delivered: wait for the node to have it
  /usr/bin/python3 test/faults/fast_bag.py wait "$bag" 60 >"$logs/wait_${k}_r$rate.txt" 2>&1
  sleep 1.5  # the report after the last output
  jk_stop "$fault_child"
  fault_child=""
  # the first rate is the reference of the others
  [ -n "$reference" ] || reference=$out
  is_reference=0
  [ "$reference" != "$out" ] || is_reference=1
  line=$(/usr/bin/python3 test/faults/fast_bag.py score "$bag" "$out" "$reference" 2>&1 | tail -1)
  verdict=$(/usr/bin/python3 - "$line" "$max_error" "$max_off" "$is_reference" <<'PY'
import re, sys
line, max_error, max_off, reference = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4] == "1"
m = re.match(r"answered (\d+) of (\d+) \(received (\d+)\); lost (\d+) flagged, ERROR (yes|no); recorded (\d+) of \d+ in stance: "
             r"hip RMS error (\S+) % of peak, off the reference (\S+) % of peak at \d+ stamps$", line)
if not m:
    print("no score")
    sys.exit()
a, n, got, lost, error, rec = int(m[1]), int(m[2]), int(m[3]), int(m[4]), m[5] == "yes", int(m[6])
err, off = float(m[7]), float(m[8])
if reference and rec and not err <= max_error:
    print("answered samples off the truth: hip RMS error %.2f %% > %g %%" % (err, max_error))
elif not off <= max_off:
    print("answered samples off the reference: %.3f %% > %g %%" % (off, max_off))
elif got - a > lost:
    print("%d joint states received but unanswered, only %d flagged" % (got - a, lost))
elif a < got and not error:
    print("%d joint states received but unanswered, and /diagnostics never at ERROR for it" % (got - a))
elif got < n:
    # nothing after them shows the node a gap: only the count tells
    print("ok (the player ended before it delivered the last %d: rosbag play drops its queue at its end)" % (n - got))
else:
    print("ok")
PY
)
  xml=$results/fast_playback_${k}_r$rate.xml case=fast_playback_${k}_r$rate
  if [ "${verdict%% *}" = ok ]; then
    junit "$xml" fast_playback "$case" pass "$line"
  else
    junit "$xml" fast_playback "$case" fail "$line: $verdict"
    failed=1
  fi
  echo "fast_playback -r $rate: $line: $verdict"
done
rosparam set /use_sim_time false
exit $failed
