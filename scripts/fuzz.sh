#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang with -fsanitize=fuzzer,address,undefined)
# and runs each for SECONDS (default 60) on its seed corpus in tests/fuzz/corpus/<target>/.
# New inputs the fuzzer finds go to a scratch copy, never into the committed corpus; a
# crash leaves its input in $BUILD_DIR/crashes/<target>/ and fails the script.
#   scripts/fuzz.sh [SECONDS]
# FUZZ_TARGETS="fuzz_frame_decode ..." picks some of them (CI leaves out fuzz_config, whose
# build compiles the whole core library with clang: about 10 minutes on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-60}
BUILD_DIR=${BUILD_DIR:-build-fuzz}
read -r -a TARGETS <<<"${FUZZ_TARGETS:-fuzz_frame_decode fuzz_push_frames fuzz_config fuzz_source_uri fuzz_glb_reader}"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DHEADCAST_FUZZ=ON \
  -DHEADCAST_BUILD_TESTS=OFF -DHEADCAST_BUILD_BENCH=OFF ${CMAKE_ARGS:-} >/dev/null
cmake --build "$BUILD_DIR" -j "$(nproc)" --target "${TARGETS[@]}"
status=0
for t in "${TARGETS[@]}"; do
  work="$BUILD_DIR/corpus/$t"
  crashes="$BUILD_DIR/crashes/$t"
  rm -rf "$work" && mkdir -p "$work" "$crashes"
  cp tests/fuzz/corpus/"$t"/* "$work"/ 2>/dev/null || true
  echo "== $t: ${SECONDS_PER_TARGET} s from $(ls tests/fuzz/corpus/$t | wc -l) seeds"
  # rss_limit: a frame that gets past the pixel limit would show as an out-of-memory.
  if ! ASAN_OPTIONS=detect_leaks=1 "$BUILD_DIR/tests/fuzz/$t" "$work" \
      -max_total_time="$SECONDS_PER_TARGET" -rss_limit_mb=2048 -max_len=262144 \
      -artifact_prefix="$crashes/" -print_final_stats=1 >"$BUILD_DIR/$t.log" 2>&1; then
    echo "!! $t found a problem: see $BUILD_DIR/$t.log and $crashes/"
    tail -40 "$BUILD_DIR/$t.log"
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$BUILD_DIR/$t.log" | tr '\n' ' '
    echo
  fi
done
exit $status
