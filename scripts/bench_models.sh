#!/usr/bin/env bash
# jk_bench on the bundled models and on generated random trees (chain30,
# wide30, quadruped12 from scripts/gen_bench_trees.py, written to a temporary
# directory and removed afterwards), in one run, so all lines compare.
# Usage: scripts/bench_models.sh [BUILD_DIR]   (default build; output as jk_bench's)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
bench=$build/devel/lib/joint_kinetics/jk_bench
[ "$build" != build ] || bench=devel/lib/joint_kinetics/jk_bench
[ -x "$bench" ] || { echo "bench_models: no $bench; build first (scripts/build.sh $build)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mapfile -t generated < <(/usr/bin/python3 scripts/gen_bench_trees.py "$tmp")
bundled=()
for name in two_link leg3 arm7 lower_limb humanoid30; do
  [ ! -f "urdf/$name.urdf" ] || bundled+=("urdf/$name.urdf")
done
"$bench" "${bundled[@]}" "${generated[@]}"
