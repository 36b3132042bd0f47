#!/usr/bin/env bash
# roslaunch joint_kinetics kinetics.launch model:=<the prefix's two_link.urdf>
# from an install space, run by test/downstream/run.sh in an environment of
# that prefix's setup.sh only:
#   launch_check.sh PREFIX PORT WORKDIR [nodelet]
# With "nodelet": launch/nodelet.launch instead, with its stand-in driver
# (driver:=true, 2 s at 1 kHz): up means the driver's result file holds a
# latency line with 0 lost, and the manager process (/jk_manager) must have
# PREFIX's libjk_nodelet.so mapped (pluginlib found the installed plugin).
# Otherwise:
# Starts the launch on a private master (roslaunch -p PORT starts one; the
# port must be free), waits up to 30 s until /joint_kinetics (the node's name
# in the launch file; type joint_kinetics_node) is in `rosnode list` and has
# logged its start line, checks that the process runs PREFIX's executable,
# then stops the launch with SIGINT (as Ctrl-C does; SIGKILL to its process
# group only if it has not exited 15 s later). Last line "launch_check: ...".
set -uo pipefail
prefix=$1 port=$2 work=$3 mode=${4:-node}
mkdir -p "$work"
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOME=$work/ros_home
# the node's INFO start line reaches the log while it runs, not at exit
export ROSCONSOLE_STDOUT_LINE_BUFFERED=1 PYTHONUNBUFFERED=1
unset ROS_HOSTNAME
fail() { echo "launch_check: $*"; exit 1; }

pkg=$(rospack find joint_kinetics 2>&1)
[ "$pkg" = "$prefix/share/joint_kinetics" ] || fail "rospack finds joint_kinetics in '$pkg', not in $prefix/share"
if timeout 5 rosnode list >/dev/null 2>&1; then
  fail "a ROS master already runs at $ROS_MASTER_URI; set JK_INSTALL_PORT to a free port"
fi

log=$work/roslaunch.log
urdf=$prefix/share/joint_kinetics/urdf/two_link.urdf
# its own session: the fallback kill reaches roslaunch's children too
if [ "$mode" = nodelet ]; then
  result=$work/nodelet_result.txt
  rm -f "$result"
  setsid roslaunch -p "$port" joint_kinetics nodelet.launch model:="$urdf" driver:=true duration:=2 \
    result:="$result" >"$log" 2>&1 &
else
  setsid roslaunch -p "$port" joint_kinetics kinetics.launch model:="$urdf" >"$log" 2>&1 &
fi
launch=$!
killed=0
stop() {
  kill -INT "$launch" 2>/dev/null
  for _ in $(seq 30); do kill -0 "$launch" 2>/dev/null || break; sleep 0.5; done
  if kill -0 "$launch" 2>/dev/null; then
    killed=1
    kill -KILL -- "-$launch" 2>/dev/null
  fi
  wait "$launch" 2>/dev/null
}

up=0
if [ "$mode" = nodelet ]; then
  for _ in $(seq 40); do
    kill -0 "$launch" 2>/dev/null || break
    [ -s "$result" ] && { up=1; break; }
    sleep 1
  done
  manager_pid=$( [ $up -eq 1 ] && rosnode info /jk_manager 2>/dev/null | sed -n 's/^Pid: *//p')
  mapped=$( [ -n "$manager_pid" ] && grep -o '/[^ ]*libjk_nodelet\.so[^ ]*' "/proc/$manager_pid/maps" | head -1 || true)
  line=$( [ $up -eq 1 ] && cat "$result")
  stop
  echo "--- roslaunch output"
  cat "$log"
  echo "---"
  [ $up -eq 1 ] || fail "no result from the nodelet driver within 40 s"
  case $line in error:*) fail "nodelet driver: $line" ;; esac
  # "<target> <rate> median p99 max sent received lost breaks": the node
  # withholds 2 outputs after each of the driver's own hold-ups (breaks)
  read -r _ _ median _ _ sent received lost breaks <<<"$line"
  [ "${sent:-0}" -gt 0 ] && [ "$lost" -le $((2 * ${breaks:-0})) ] ||
    fail "nodelet driver: '$line' (nothing sent, or lost samples)"
  case $mapped in "$prefix"/lib/*) ;; *) fail "the manager maps '$mapped', not $prefix/lib/libjk_nodelet.so" ;; esac
  [ $killed -eq 0 ] || fail "roslaunch still ran 15 s after SIGINT (SIGKILL to its process group)"
  echo "launch_check: KineticsNodelet from $mapped in /jk_manager: $received of $sent samples back, median $median us"
  exit 0
fi
for _ in $(seq 30); do
  kill -0 "$launch" 2>/dev/null || break
  if rosnode list 2>/dev/null | grep -qx /joint_kinetics && grep -q 'joint_kinetics_node: [0-9]* joints' "$log"; then
    up=1
    break
  fi
  sleep 1
done
# the node's own answer (roslaunch's "started with pid" line may still sit in its buffer)
node_pid=$( [ $up -eq 1 ] && rosnode info /joint_kinetics 2>/dev/null | sed -n 's/^Pid: *//p')
exe=$( [ -n "$node_pid" ] && readlink "/proc/$node_pid/exe" || true)
start_line=$(grep -o 'joint_kinetics_node: [0-9]* joints[^[:cntrl:]]*' "$log" | head -1)
stop
echo "--- roslaunch output"
cat "$log"
echo "---"
[ $up -eq 1 ] || fail "/joint_kinetics not up with its start line within 30 s"
[ "$exe" = "$prefix/lib/joint_kinetics/joint_kinetics_node" ] ||
  fail "the node runs '$exe', not $prefix/lib/joint_kinetics/joint_kinetics_node"
[ $killed -eq 0 ] || fail "roslaunch still ran 15 s after SIGINT (SIGKILL to its process group)"
echo "launch_check: /joint_kinetics up from $exe ($start_line), stopped with SIGINT"
