# Sourced by the scripts that run ROS graphs (demo.sh, record_bag.sh): Debian's
# python3 first, the package's devel space ($JK_DEVEL, default devel/ beside
# scripts/: set it to another build's devel), and a private master on port
# $JK_PORT (default 11411; the usual 11311 may belong to someone else's
# roscore) reached over loopback.
export PATH=/usr/bin:$PATH
set +u  # catkin's setup scripts read unset variables
# shellcheck disable=SC1091
source "${JK_DEVEL:-$(dirname "${BASH_SOURCE[0]}")/../devel}/setup.bash"
set -u
export ROS_MASTER_URI=http://127.0.0.1:${JK_PORT:-11411} ROS_IP=127.0.0.1
unset ROS_HOSTNAME
if timeout 5 rosparam list >/dev/null 2>&1; then
  echo "$(basename "$0"): a ROS master already runs at $ROS_MASTER_URI; set JK_PORT to a free port" >&2
  exit 1
fi
