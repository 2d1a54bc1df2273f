#!/usr/bin/env bash
# Builds headcast (Release) and runs every test with CTest. This is the README's test
# command and exactly what .ci/run calls after the set-up.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-}
cmake --build "$BUILD_DIR" -j "$(nproc)"
echo "== built in ${SECONDS} s; the tests:"
# The soak tests (label `soak`, ~2 min, CPU-heavy) run as their own CI step (.ci/run).
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)" --timeout 600 -LE soak "$@"
