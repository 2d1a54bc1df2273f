#!/usr/bin/env bash
# Flakiness check under load: runs the CI test command (`ctest -j2 -LE soak` on an existing
# build) RUNS times in a row while a build keeps both cores busy beside it, and stops at the
# first failing run. Timing-sensitive tests (latency bounds, real-time playback, restarts)
# must hold on a loaded machine, not only on an idle one. Not part of CI (about 5 min a run).
#
#   bash scripts/ctest-under-load.sh [RUNS]       # default 10
#   BUILD_DIR=build                               # the build whose tests run
#   LOAD_DIR=/tmp/headcast-load                   # the scratch build that runs beside
#   BESIDE_FIRST="bash scripts/mutants.sh"        # optional: run this beside first, then the
#                                                 # build loop for the rest of the runs
#
# The load: a clean, uncached (CCACHE_DISABLE) -j2 build of this source tree into LOAD_DIR,
# started again each time it finishes, until the last ctest run ends. Each run's summary and
# the load average at its end go to $LOAD_DIR/ctest-runs.txt and to stdout; each run's whole
# ctest output (with a failing test's own output) to $LOAD_DIR/ctest-<run>.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-10}
BUILD_DIR=${BUILD_DIR:-build}
LOAD_DIR=${LOAD_DIR:-/tmp/headcast-load}
mkdir -p "$LOAD_DIR"
REPORT=$LOAD_DIR/ctest-runs.txt
: >"$REPORT"
[ -f "$BUILD_DIR/CTestTestfile.cmake" ] || { echo "no build in $BUILD_DIR: run scripts/test.sh first" >&2; exit 1; }

say() { echo "$*" | tee -a "$REPORT"; }

beside() {
  if [ -n "${BESIDE_FIRST:-}" ]; then
    echo "beside: $BESIDE_FIRST" >>"$REPORT"
    bash -c "$BESIDE_FIRST" >"$LOAD_DIR/beside-first.txt" 2>&1 || true
    echo "beside: $BESIDE_FIRST ended at $(date -u +%H:%M:%S)" >>"$REPORT"
  fi
  cmake -S . -B "$LOAD_DIR/build" -G Ninja -DCMAKE_BUILD_TYPE=Release >"$LOAD_DIR/cmake.txt" 2>&1
  local n=0
  while true; do
    n=$((n + 1))
    cmake --build "$LOAD_DIR/build" --target clean >/dev/null 2>&1 || true
    CCACHE_DISABLE=1 cmake --build "$LOAD_DIR/build" -j 2 >"$LOAD_DIR/build.txt" 2>&1 || true
    echo "beside: clean build $n ended at $(date -u +%H:%M:%S)" >>"$REPORT"
  done
}

# Job control puts the load into its own process group, so one kill ends it with every
# compiler it started.
set -m
beside &
load=$!
set +m
trap 'kill -- -$load 2>/dev/null || true' EXIT

say "ctest-under-load: $RUNS runs of ctest -j2 -LE soak in $BUILD_DIR, $(nproc) cores, $(date -u '+%F %H:%M') UTC"
for i in $(seq 1 "$RUNS"); do
  start=$SECONDS
  if ctest --test-dir "$BUILD_DIR" -j 2 --timeout 600 -LE soak --output-on-failure >"$LOAD_DIR/ctest-$i.txt" 2>&1; then
    status=passed
  else
    status=FAILED
  fi
  summary=$(grep -E 'tests passed|Total Test time' "$LOAD_DIR/ctest-$i.txt" | paste -sd' ' -)
  say "run $i: $status in $((SECONDS - start)) s: $summary; load $(cut -d' ' -f1-3 /proc/loadavg)"
  if [ "$status" = FAILED ]; then
    grep -E '\((Failed|Timeout|SEGFAULT|Subprocess aborted)\)' "$LOAD_DIR/ctest-$i.txt" | tee -a "$REPORT"
    exit 1
  fi
done
say "ctest-under-load: $RUNS of $RUNS runs passed"
