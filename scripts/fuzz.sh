#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang with -fsanitize=fuzzer,address,undefined)
# and runs each for SECONDS (default 60) on its seed corpus in tests/fuzz/corpus/<target>/.
# New inputs the fuzzer finds go to a scratch copy, never into the committed corpus; a
# crash leaves its input in $BUILD_DIR/crashes/<target>/ and fails the script.
#   scripts/fuzz.sh [SECONDS]
# FUZZ_TARGETS="fuzz_frame_decode ..." picks some of them; FUZZ_JOBS how many run at once
# (default: one per core).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-60}
BUILD_DIR=${BUILD_DIR:-build-fuzz}
read -r -a TARGETS <<<"${FUZZ_TARGETS:-fuzz_frame_decode fuzz_push_frames fuzz_config fuzz_source_uri fuzz_glb_reader}"
# -O1 with line tables: libFuzzer's usual build (a crash report names file and line), and
# about a third less build time than -O2 -g in CI.
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DHEADCAST_FUZZ=ON \
  -DHEADCAST_BUILD_TESTS=OFF -DHEADCAST_BUILD_BENCH=OFF ${CMAKE_ARGS:-} >/dev/null
cmake --build "$BUILD_DIR" -j "$(nproc)" --target "${TARGETS[@]}"
# One fuzzer per core at a time (each is single-threaded): 60 s per target still, in
# ceil(targets / cores) minutes of wall time.
fuzz_one() {
  local t=$1 work="$BUILD_DIR/corpus/$1" crashes="$BUILD_DIR/crashes/$1"
  rm -rf "$work" && mkdir -p "$work" "$crashes"
  cp tests/fuzz/corpus/"$t"/* "$work"/ 2>/dev/null || true
  # rss_limit: a frame that gets past the pixel limit would show as an out-of-memory.
  if ASAN_OPTIONS=detect_leaks=1 "$BUILD_DIR/tests/fuzz/$t" "$work" \
      -max_total_time="$SECONDS_PER_TARGET" -rss_limit_mb=2048 -max_len=262144 \
      -artifact_prefix="$crashes/" -print_final_stats=1 >"$BUILD_DIR/$t.log" 2>&1; then
    echo "== $t: ${SECONDS_PER_TARGET} s from $(ls tests/fuzz/corpus/$t | wc -l) seeds:" \
      $(grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$BUILD_DIR/$t.log" | tr '\n' ' ')
  else
    echo "!! $t found a problem: see $BUILD_DIR/$t.log and $crashes/"
    tail -40 "$BUILD_DIR/$t.log"
    return 1
  fi
}
JOBS=${FUZZ_JOBS:-$(nproc)}
status=0
pids=()
for t in "${TARGETS[@]}"; do
  fuzz_one "$t" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$JOBS" ]; then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || status=1; done
exit $status
