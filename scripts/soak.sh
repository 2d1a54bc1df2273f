#!/usr/bin/env bash
# The soak and fault tests (tests/soak, CTest label `soak`) in their full form: 10 minutes
# of 100 churning subscribers with a pusher sending one bad frame in ten, 15 unplug /
# replug cycles of the emulated camera (20 s each), 30 SIGKILLs with restarts. Each test
# prints its figures (memory, latency p99, counts, resume times); docs/OPERATIONS.md has
# the last measured ones. CI runs the short form instead (about 2 minutes):
#   ctest --test-dir build -L soak --output-on-failure
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-}
cmake --build "$BUILD_DIR" -j "$(nproc)" --target soak_tests headcastd headcast_v4l2_emulator
HEADCAST_SOAK_FULL=1 ctest --test-dir "$BUILD_DIR" -L soak --output-on-failure -V --timeout 1200 "$@" |
  tee "$BUILD_DIR/soak.log" | grep -E "^[0-9]+: soak |Test +#|tests passed|FAILED" || true
grep -q "100% tests passed" "$BUILD_DIR/soak.log"
