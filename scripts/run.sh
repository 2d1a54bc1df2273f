#!/usr/bin/env bash
# The README's main command: installs what is missing, builds headcast (Release), and
# starts the daemon on the embedded default, the bundled head-turn video played as a
# looping virtual camera (data/samples/head_turn.avi), serving gRPC on 127.0.0.1:50051 and
# the browser pages on http://127.0.0.1:8080/, and writing each finished avatar to
# out/avatars/<session>.glb.
# Extra arguments go to headcastd (e.g. --source v4l2:/dev/video0 --listen 0.0.0.0:50051).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$BUILD_DIR" -j "$(nproc)" --target headcast headcastd headcast_web
mkdir -p out/avatars
cat >&2 <<EOF_HELP
headcast: starting headcastd. Each pass of the sample video is one visitor; about 2 s after
the face has gone, the finished, rigged avatar (GLB, 53 morph targets) is written to
out/avatars/<session>.glb. Open http://127.0.0.1:8080/ in a browser (the kiosk screen;
/viewer: the avatar as a VR client sees it). In another terminal:
  $BUILD_DIR/client/headcast sessions 127.0.0.1:50051         # sessions and their avatar files
  $BUILD_DIR/client/headcast stats 127.0.0.1:50051            # counters
  $BUILD_DIR/client/headcast watch 127.0.0.1:50051 --out out/live   # the avatar live
Stop with Ctrl-C (the live session is finished and written first).
EOF_HELP
exec "$BUILD_DIR"/service/headcastd --out-dir out/avatars --http 127.0.0.1:8080 "$@"
