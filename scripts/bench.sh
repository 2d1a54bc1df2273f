#!/usr/bin/env bash
# Runs every Google Benchmark program in bench/ (Release build) and keeps its results:
# docs/PERFORMANCE.md quotes these runs, each figure with the command that produced it.
#   scripts/bench.sh [NAME...]     e.g. scripts/bench.sh shape_bench texture_bench
# Results: $OUT_DIR/<name>.json (Google Benchmark's JSON, with the machine's context) and
# $OUT_DIR/<name>.txt (the console table). Run it on an idle machine: the figures are
# CPU times of one thread, and other work on the same cores inflates them.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build}
OUT_DIR=${OUT_DIR:-$BUILD_DIR/bench-results}
REPS=${REPS:-3}
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  names=(capture_bench export_bench shape_bench texture_bench tracking_bench mesh_bench
         expression_bench delivery_bench relay_bench)
fi
cmake --build "$BUILD_DIR" -j "$(nproc)" --target "${names[@]}"
mkdir -p "$OUT_DIR"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)," \
  "load average $(cut -d' ' -f1-3 /proc/loadavg), $(date -u '+%Y-%m-%d %H:%M UTC')" | tee "$OUT_DIR/machine.txt"
for n in "${names[@]}"; do
  echo "== $BUILD_DIR/bench/$n --benchmark_repetitions=$REPS --benchmark_report_aggregates_only=true"
  "$BUILD_DIR/bench/$n" --benchmark_repetitions="$REPS" --benchmark_report_aggregates_only=true \
    --benchmark_out="$OUT_DIR/$n.json" --benchmark_out_format=json | tee "$OUT_DIR/$n.txt"
  echo "load average after $n: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$OUT_DIR/machine.txt"
done
