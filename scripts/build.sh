#!/usr/bin/env bash
# Configures and builds joint_kinetics as a catkin package in build/ (or $1).
# Debian's ROS needs Debian's python3 (a python3 from elsewhere on PATH lacks
# catkin_pkg), hence /usr/bin first. The main build's devel space is devel/
# at the top: rosrun ignores every executable below <package>/build/, and so
# also finds exactly one of each (other builds, e.g. build/asan, stay hidden).
# JK_BUILD_TARGETS (space-separated) builds only those targets and what they
# need, e.g. the demo's programs without the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
export PATH=/usr/bin:$PATH
devel=()
[ "$build" != build ] || devel=(-DCATKIN_DEVEL_PREFIX="$PWD/devel")
mkdir -p "$build"
cmake -S . -B "$build" -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCATKIN_ENABLE_TESTING=ON "${devel[@]}" "$@" \
  >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log" >&2; exit 1; }
# shellcheck disable=SC2086  # the target list is split on purpose
cmake --build "$build" -j"$(nproc)" ${JK_BUILD_TARGETS:+--target $JK_BUILD_TARGETS}
