#!/usr/bin/env bash
# The whole test suite: installs the Debian packages, builds with warnings as
# errors, runs every test under ctest, then the C core's tests again under
# AddressSanitizer + UndefinedBehaviorSanitizer. Last line: "N passed, M failed"
# (individual test cases over all runs).
set -uo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh || exit 1
export PATH=/usr/bin:$PATH
status=0
rm -rf build/test_results build/asan/test_results
scripts/build.sh build -DJK_WERROR=ON || exit 1
ctest --test-dir build --output-on-failure -j2 || status=1
# sanitizers: everything but the allocation counters, the tests named
# *_alloc (they replace malloc, which ASan owns)
scripts/build.sh build/asan -DJK_SANITIZE=ON -DJK_WERROR=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo || exit 1
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build/asan --output-on-failure -j2 -E '_alloc$' || status=1
/usr/bin/python3 scripts/test_summary.py build/test_results build/asan/test_results || status=1
exit $status
