# Sourced by the benchmark scripts that run their own ROS graph
# (bench_latency.sh, soak.sh): a roscore on a private port in its own
# process group, and polite stops. The caller sets ROS_MASTER_URI and defines
# fail MESSAGE (exits).
jk_core_pid=""

# stop PID politely (roscpp unregisters on SIGINT), then for sure
jk_stop() {
  local pid=$1
  kill -INT "$pid" 2>/dev/null || return 0
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
  kill -KILL "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
}

# roscore -p PORT, its log in LOGDIR/roscore.log; returns when it answers
jk_start_master() {
  local port=$1 logdir=$2
  if timeout 5 rosparam list >/dev/null 2>&1; then fail "a ROS master already runs on port $port"; fi
  setsid roscore -p "$port" >"$logdir/roscore.log" 2>&1 &
  jk_core_pid=$!
  for _ in $(seq 100); do timeout 5 rosparam list >/dev/null 2>&1 && break; sleep 0.2; done
  timeout 5 rosparam list >/dev/null 2>&1 || fail "roscore on port $port did not start"
}

# roscore runs in its own process group (setsid): rosmaster and rosout too
jk_stop_master() {
  [ -n "$jk_core_pid" ] || return 0
  kill -INT -- "-$jk_core_pid" 2>/dev/null || true
  for _ in $(seq 50); do kill -0 "$jk_core_pid" 2>/dev/null || break; sleep 0.1; done
  kill -KILL -- "-$jk_core_pid" 2>/dev/null || true
  wait "$jk_core_pid" 2>/dev/null || true
  jk_core_pid=""
}
