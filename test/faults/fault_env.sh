# shellcheck shell=bash
# Sourced by the fault checks (test/faults/*.sh). fault_env NAME DEVEL
# RESULTS_DIR: into the source tree, Debian's python3 first, DEVEL's setup,
# logs in RESULTS_DIR/NAME/ (emptied; $logs), a free port ($port) for a
# private master reached over loopback (scripts/private_master.sh), fail
# MESSAGE, and on exit the process $fault_child and the master stopped (a
# check with more children traps EXIT itself). Sets src, devel, results,
# logs, port.
# shellcheck disable=SC2034  # src, logs, port: for the callers
fault_env() {
  # absolute, from the caller's directory: roslaunch's nodes run elsewhere
  devel=$(cd "$2" && pwd) || exit 1
  results=$(mkdir -p "$3" && cd "$3" && pwd) || exit 1
  cd "$(dirname "${BASH_SOURCE[0]}")/../.." || exit 1
  src=$PWD
  logs=$results/$1
  fault_name=$1
  export PATH=/usr/bin:$PATH
  set +u
  # shellcheck disable=SC1091
  source "$devel/setup.bash"
  set -u
  rm -rf "$logs"
  mkdir -p "$logs"
  port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_LOG_DIR=$logs ROS_HOME=$logs
  export ROSCONSOLE_STDOUT_LINE_BUFFERED=1 PYTHONUNBUFFERED=1
  unset ROS_HOSTNAME
  # shellcheck source=scripts/private_master.sh
  source scripts/private_master.sh
  fault_child=""
  trap fault_cleanup EXIT
}

fault_cleanup() {
  [ -z "$fault_child" ] || jk_stop "$fault_child"
  jk_stop_master
}

fail() { echo "$fault_name: $*" >&2; exit 1; }

# junit FILE SUITE CASE pass|fail MESSAGE: FILE holds one JUnit XML test case
junit() {
  /usr/bin/python3 - "$@" <<'PY'
import sys
from xml.sax.saxutils import escape, quoteattr
path, suite, name, status, message = sys.argv[1:6]
body = "" if status == "pass" else "<failure message=%s>%s</failure>" % (quoteattr(message), escape(message))
with open(path, "w") as f:
    f.write('<?xml version="1.0" encoding="UTF-8"?>\n<testsuite name=%s tests="1" failures="%d">\n'
            '  <testcase classname="faults" name=%s>%s</testcase>\n</testsuite>\n'
            % (quoteattr(suite), status != "pass", quoteattr(name), body))
PY
}
