#!/usr/bin/env bash
# roslaunch joint_kinetics kinetics.launch model:=<the prefix's two_link.urdf>
# from an install space, run by test/downstream/run.sh in an environment of
# that prefix's setup.sh only:
#   launch_check.sh PREFIX PORT WORKDIR
# Starts the launch on a private master (roslaunch -p PORT starts one; the
# port must be free), waits up to 30 s until /joint_kinetics (the node's name
# in the launch file; type joint_kinetics_node) is in `rosnode list` and has
# logged its start line, checks that the process runs PREFIX's executable,
# then stops the launch with SIGINT (as Ctrl-C does; SIGKILL to its process
# group only if it has not exited 15 s later). Last line "launch_check: ...".
set -uo pipefail
prefix=$1 port=$2 work=$3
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
setsid roslaunch -p "$port" joint_kinetics kinetics.launch model:="$urdf" >"$log" 2>&1 &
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
