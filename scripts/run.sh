#!/usr/bin/env bash
# The README's main command: installs what is missing, builds headcast (Release), and
# runs the main job on the embedded default, the bundled sample photo:
#   headcast reconstruct --frontal data/samples/frontal.jpg -o out/head.glb --obj out/head.obj
# Extra arguments are passed to `headcast reconstruct` (e.g. --frontal my_photo.jpg).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j "$(nproc)" --target headcast
mkdir -p out
if [ "$#" -eq 0 ]; then
  set -- --frontal data/samples/frontal.jpg
fi
"$BUILD_DIR"/client/headcast reconstruct -o out/head.glb --obj out/head.obj "$@"
