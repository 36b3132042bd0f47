#!/usr/bin/env bash
# Loads every *.urdf in the given folders as a new user would (the adapter,
# as the node and jk_analyze do) and compares each one that loads with
# Orocos KDL's tree RNEA at 5 random states with random external wrenches
# (test/test_rnea.cpp, RealRobots; tolerance 1e-9 relative). Prints one line
# per file (compared / loaded / refused, with the reason) and a summary.
# The files are other people's robot descriptions: they are not bundled.
#   scripts/check_real_urdfs.sh DIR [DIR ...]     after scripts/build.sh
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 1 ] || { echo "usage: scripts/check_real_urdfs.sh DIR [DIR ...]" >&2; exit 2; }
dirs=()
for d in "$@"; do dirs+=("$(cd "$d" && pwd)"); done
exe=devel/lib/joint_kinetics/test_rnea
[ -x "$exe" ] || { echo "check_real_urdfs.sh: $exe missing: run scripts/build.sh first" >&2; exit 1; }
JK_URDF_DIRS=$(IFS=:; echo "${dirs[*]}") "$exe" --gtest_filter='RealRobots.*' 2>/dev/null |
  grep -E '^(compared|loaded|refused|real robots|\[  (PASSED|FAILED) )|Failure|relative error'
