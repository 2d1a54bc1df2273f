#!/usr/bin/env bash
# Remakes tests/data/mediapipe/: the PNG inputs (the make_parity_inputs tool, from the
# bundled sample photo and video) and the outputs the original .tflite graphs give on them
# (tools/mediapipe/tflite_numpy.py). Needs a build directory with make_parity_inputs built
# (default: build), npm registry access and /usr/bin/python3 with python3-flatbuffers and
# python3-numpy.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="${1:-$root/build}"
fixture="$root/tests/data/mediapipe"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

cp "$here/package.json" "$here/package-lock.json" "$work/"
npm ci --prefix "$work" --ignore-scripts --no-audit --no-fund >/dev/null
/usr/bin/python3 "$here/extract_assets.py" "$work/node_modules/@mediapipe/face_mesh" "$work/assets"
mkdir -p "$fixture"
HEADCAST_DATA_DIR="$root/data" "$build/make_parity_inputs" "$fixture"
/usr/bin/python3 "$here/make_parity_fixture.py" "$work/assets" "$fixture"
