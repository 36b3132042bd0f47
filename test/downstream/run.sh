#!/usr/bin/env bash
# The install space as another package sees it (scripts/test.sh runs this
# after the main ctest run, on its build/):
#   install          configures BUILD with CMAKE_INSTALL_PREFIX=PREFIX (catkin
#                    writes the prefix into setup.sh, the CMake config and the
#                    .pc, so it is configured, not only given to cmake
#                    --install) and runs the install target into an emptied
#                    PREFIX; checks that the expected files are there
#   catkin_consumer  test/downstream/catkin_consumer (a catkin package:
#                    find_package(catkin REQUIRED COMPONENTS joint_kinetics))
#                    configured, built and run in an environment with nothing
#                    but the prefix's setup.sh (no devel space, no source tree)
#   plain_cmake      test/downstream/plain_consumer (C, no catkin):
#                    find_package(joint_kinetics) with -DCMAKE_PREFIX_PATH=prefix
#                    only, joint_kinetics::jk_estimator and jk_assist (and
#                    jk_core through them); built and run
#   plain_pkgconfig  the same main.c compiled by cc with pkg-config jk_estimator
#                    jk_assist (which require jk_core), run; pkg-config joint_kinetics
#                    (catkin's) must resolve too
#   roslaunch        roslaunch joint_kinetics kinetics.launch from the prefix
#                    on a private master (test/downstream/launch_check.sh)
#   nodelet          roslaunch joint_kinetics nodelet.launch from the prefix:
#                    KineticsNodelet and its stand-in driver in one manager
# Each check prints one line and writes one JUnit XML test case,
# BUILD/downstream/test_results/install_<check>.xml (logs beside it); a check
# not reached stays written as failed. Exit status 1 if any failed.
#   test/downstream/run.sh [BUILD]     (default build; port: JK_INSTALL_PORT, default 11511)
# PREFIX and the consumers' builds are in ${TMPDIR:-/tmp}/jk_install-<hash of
# this checkout>/, removed afterwards (JK_KEEP_INSTALL=1 keeps them): never
# below the source tree, where roslaunch in the devel space would find every
# installed launch file a second time; one fixed path per checkout, so that
# BUILD's CMAKE_INSTALL_PREFIX stays the same from run to run.
set -uo pipefail
cd "$(dirname "$0")/../.."
src=$PWD
build=$(cd "${1:-build}" && pwd) || exit 1
logs=$build/downstream
results=$logs/test_results
work=${TMPDIR:-/tmp}/jk_install-$(printf %s "$src" | md5sum | cut -c1-8)
prefix=$work/install
checks=(install catkin_consumer plain_cmake plain_pkgconfig roslaunch nodelet)
export PATH=/usr/bin:$PATH

rm -rf "$work" "$logs"
mkdir -p "$work" "$results"
[ "${JK_KEEP_INSTALL:-0}" = 1 ] || trap 'rm -rf "$work"' EXIT

# junit CHECK pass|fail MESSAGE [LOG]: one test case in install_CHECK.xml
junit() {
  /usr/bin/python3 - "$results/install_$1.xml" "$@" <<'PY'
import sys
from xml.sax.saxutils import escape, quoteattr
path, name, status, message = sys.argv[1:5]
log = ""
if len(sys.argv) > 5:
    try:
        with open(sys.argv[5], errors="replace") as f:
            log = "".join(f.readlines()[-40:])
    except OSError:
        pass
failure = "" if status == "pass" else \
    '<failure message=%s>%s</failure>' % (quoteattr(message), escape(log))
with open(path, "w") as f:
    f.write('<?xml version="1.0" encoding="UTF-8"?>\n'
            '<testsuite name="install" tests="1" failures="%d">'
            '<testcase classname="install" name=%s>%s<system-out>%s</system-out></testcase>'
            '</testsuite>\n' % (status != "pass", quoteattr(name), failure, escape(message)))
PY
}
for c in "${checks[@]}"; do junit "$c" fail "not run (an earlier step of test/downstream/run.sh stopped it)"; done

status=0
# report CHECK RC MESSAGE LOG: the check's one line, its XML; the log's end on failure
report() {
  if [ "$2" -eq 0 ]; then
    echo "install test $1: ok: $3"
    junit "$1" pass "$3"
  else
    echo "install test $1: FAILED: $3 (log: $4)"
    tail -20 "$4" | sed 's/^/    /' >&2
    junit "$1" fail "$3" "$4"
    status=1
  fi
}
# an environment with the prefix's setup.sh only (no devel space, no ROS_*
# of the caller); the command runs in bash with "$prefix" as $1
in_prefix() {
  local cmd=$1
  shift
  env -i HOME="$HOME" PATH=/usr/bin:/bin LANG=C.UTF-8 TMPDIR="${TMPDIR:-/tmp}" \
    bash -c 'source "$1/setup.sh" || exit 1; shift; '"$cmd" _ "$prefix" "$@"
}

# 1. install
log=$logs/install.log
expected=(
  lib/libjk_core.so.0 lib/libjk_adapter.so.0 lib/libjk_core.so lib/libjk_adapter.so
  lib/libjk_estimator.so.0 lib/libjk_estimator.so lib/libjk_assist.so.0 lib/libjk_assist.so
  include/jk/model.h include/jk/dynamics.h include/jk/filter.h include/jk/estimator.h
  include/jk/assist.h
  include/joint_kinetics/urdf_model.h include/joint_kinetics/wrench_msg.h
  include/joint_kinetics/JointKinetics.h
  lib/joint_kinetics/jk_analyze lib/joint_kinetics/jk_bench lib/joint_kinetics/joint_kinetics_node
  lib/joint_kinetics/jk_simulator lib/joint_kinetics/jk_latency lib/joint_kinetics/jk_assist
  lib/joint_kinetics/assist_figures.py share/joint_kinetics/launch/assist_demo.launch
  share/joint_kinetics/config/assist_leg3.yaml
  lib/joint_kinetics/compare_truth.py lib/joint_kinetics/plot_kinetics.py
  lib/joint_kinetics/make_example_trial.py
  lib/joint_kinetics/plot_gait.py lib/joint_kinetics/pool_cycles.py
  share/joint_kinetics/config/conventions_leg3.yaml share/joint_kinetics/data/leg3_walk_states.csv
  share/joint_kinetics/package.xml
  share/joint_kinetics/launch/kinetics.launch share/joint_kinetics/launch/demo.launch
  share/joint_kinetics/launch/playback.launch share/joint_kinetics/config/kinetics.yaml
  share/joint_kinetics/urdf/two_link.urdf share/joint_kinetics/data/leg3_sim.bag
  share/joint_kinetics/data/leg3_trial_states.csv share/joint_kinetics/msg/JointKinetics.msg
  share/joint_kinetics/cmake/joint_kineticsConfig.cmake
  share/joint_kinetics/cmake/joint_kineticsConfig-version.cmake
  share/joint_kinetics/cmake/joint_kineticsTargets.cmake
  share/joint_kinetics/cmake/joint_kinetics-targets.cmake
  lib/pkgconfig/joint_kinetics.pc lib/pkgconfig/jk_core.pc lib/pkgconfig/jk_estimator.pc lib/pkgconfig/jk_assist.pc setup.sh
  lib/libjk_nodelet.so lib/libjk_latency_nodelet.so share/joint_kinetics/nodelet_plugins.xml
  share/joint_kinetics/launch/nodelet.launch
)
{
  cmake -S "$src" -B "$build" -DCMAKE_INSTALL_PREFIX="$prefix" &&
    cmake --build "$build" --target install -j"$(nproc)"
} >"$log" 2>&1
rc=$?
missing=()
for f in "${expected[@]}"; do [ -e "$prefix/$f" ] || missing+=("$f"); done
if [ $rc -ne 0 ]; then
  report install 1 "cmake install into $prefix failed" "$log"
elif ((${#missing[@]})); then
  echo "missing: ${missing[*]}" >>"$log"
  report install 1 "missing in $prefix: ${missing[*]}" "$log"
else
  report install 0 "$(find "$prefix" -type f | wc -l) files in $prefix, the ${#expected[@]} expected ones among them" "$log"
fi

# 2. a catkin package, from the install space only
log=$logs/catkin_consumer.log
consumer=$work/catkin_consumer
in_prefix 'cmake -S "$1/catkin_consumer" -B "$2" -DPYTHON_EXECUTABLE=/usr/bin/python3 \
             -DCATKIN_DEVEL_PREFIX="$2/devel" -DJK_EXPECT_PREFIX="$3" &&
           cmake --build "$2" &&
           "$2/devel/lib/jk_catkin_consumer/jk_catkin_consumer"' \
  "$src/test/downstream" "$consumer" "$prefix" >"$log" 2>&1
rc=$?
report catkin_consumer $rc "$(grep -h '^catkin_consumer:' "$log" | tail -1 || true)" "$log"

# 3. plain CMake, no catkin environment at all
log=$logs/plain_cmake.log
plain=$work/plain_consumer
env -i HOME="$HOME" PATH=/usr/bin:/bin LANG=C.UTF-8 bash -c \
  'cmake -S "$1" -B "$2" -DCMAKE_PREFIX_PATH="$3" -DJK_EXPECT_PREFIX="$3" && cmake --build "$2" && "$2/pendulum"' \
  _ "$src/test/downstream/plain_consumer" "$plain" "$prefix" >"$log" 2>&1
rc=$?
report plain_cmake $rc "$(grep -h '^pendulum:' "$log" | tail -1 || true)" "$log"

# 4. pkg-config: cc main.c $(pkg-config --cflags --libs jk_estimator jk_assist)
log=$logs/plain_pkgconfig.log
env -i HOME="$HOME" PATH=/usr/bin:/bin LANG=C.UTF-8 PKG_CONFIG_PATH="$prefix/lib/pkgconfig" bash -c '
  set -e
  echo "pkg-config jk_estimator jk_assist: $(pkg-config --cflags --libs jk_estimator jk_assist)"
  cc -std=c11 -Wall -Wextra -Wpedantic -Werror "$1/main.c" -o "$2/pendulum_pc" \
    $(pkg-config --cflags --libs jk_estimator jk_assist) -lm -Wl,-rpath,"$(pkg-config --variable=libdir jk_estimator)"
  "$2/pendulum_pc"
  flags=$(pkg-config --cflags --libs joint_kinetics)
  echo "pkg-config joint_kinetics: $flags"
  for l in -ljk_core -ljk_estimator -ljk_assist -ljk_adapter; do
    case " $flags " in *" $l "*) ;; *) echo "joint_kinetics.pc lacks $l"; exit 1 ;; esac
  done
' _ "$src/test/downstream/plain_consumer" "$work" >"$log" 2>&1
rc=$?
report plain_pkgconfig $rc "$(grep -h '^pendulum:' "$log" | tail -1 || true); joint_kinetics.pc resolves" "$log"

# 5. roslaunch from the install space
log=$logs/roslaunch.log
in_prefix '"$1" "$2" "$3" "$4"' "$src/test/downstream/launch_check.sh" "$prefix" \
  "${JK_INSTALL_PORT:-11511}" "$work/launch" >"$log" 2>&1
rc=$?
report roslaunch $rc "$(grep -h '^launch_check:' "$log" | tail -1 || true)" "$log"

# 6. the nodelet from the install space
log=$logs/nodelet.log
in_prefix '"$1" "$2" "$3" "$4" "$5"' "$src/test/downstream/launch_check.sh" "$prefix" \
  "${JK_INSTALL_PORT:-11511}" "$work/launch_nodelet" nodelet >"$log" 2>&1
rc=$?
report nodelet $rc "$(grep -h '^launch_check:' "$log" | tail -1 || true)" "$log"

exit $status
