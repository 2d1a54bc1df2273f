#!/usr/bin/env bash
# Installs every Debian 12 package headcast needs to build, test and run.
# Idempotent: re-running it only installs what is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libopencv-dev            # image I/O, solvePnP, video decoding (FFmpeg backend)
  libeigen3-dev            # linear algebra for PCA and fitting
  libdlib-dev libdlib-data # face detector + 68-point shape predictor model
  libblas-dev liblapack-dev
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev       # JSON output and glTF JSON chunk
  libcli11-dev             # subcommand CLI parsing with --help per command
  libturbojpeg0-dev        # fast MJPEG decode / JPEG encode
  libavutil-dev            # av_log_set_callback: FFmpeg's messages through our log
  libtinygltf-dev          # GLB reader for the export round-trip tests only
  openssl                  # the daemon test's self-signed TLS certificate
  libssl-dev               # SHA-256 for the NATS object store digests and kiosk token hashes
  libnats-dev              # NATS JetStream client (cnats): headcastd --publish, headcast relay
  nats-server              # the fleet's message server; the fleet tests start their own
  clang libclang-rt-14-dev # libFuzzer + ASan runtimes for scripts/fuzz.sh (tests/fuzz)
  chromium                 # headless browser for the page and GLB-render tests (puppeteer-core)
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Node.js runs the Khronos glTF-Validator in the tests. Some images ship their own
# Node (Debian's nodejs package then conflicts with it), so install it only if absent.
if ! command -v node >/dev/null 2>&1; then
  ${SUDO:-} apt-get install -y -qq --no-install-recommends nodejs npm
fi

if [ ! -f /usr/share/dlib/shape_predictor_68_face_landmarks.dat ]; then
  echo "setup: libdlib-data did not provide shape_predictor_68_face_landmarks.dat" >&2
  exit 1
fi
# The evaluation and the view-consistency tests texture their test heads from dlib's example
# photos (libdlib19.1's documentation). Images that strip /usr/share/doc (dpkg path-exclude)
# lose them: say so here rather than in a failing test.
if [ ! -f /usr/share/doc/libdlib19.1/examples/faces/2008_001009.jpg ]; then
  echo "setup: /usr/share/doc/libdlib19.1/examples/faces is missing (are docs excluded by dpkg?);" \
       "reinstall libdlib19.1 with docs or set HEADCAST_EVAL_PHOTOS to a copy" >&2
  exit 1
fi
# >>> export: Khronos glTF-Validator (tools/gltf_validator) >>>
# The export tests run the validator from tools/gltf_validator, pinned by its committed
# package-lock.json. `npm ci` deletes and reinstalls node_modules every time, so it runs only
# when the installed tree was not made from the current lock file (stamp file below).
GLTF_VALIDATOR_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tools/gltf_validator"
GLTF_VALIDATOR_STAMP="$GLTF_VALIDATOR_DIR/node_modules/.headcast-installed-lock.json"
if [ ! -f "$GLTF_VALIDATOR_DIR/node_modules/gltf-validator/package.json" ] ||
   ! cmp -s "$GLTF_VALIDATOR_DIR/package-lock.json" "$GLTF_VALIDATOR_STAMP"; then
  npm ci --prefix "$GLTF_VALIDATOR_DIR" --no-audit --no-fund --loglevel=error >/dev/null
  cp "$GLTF_VALIDATOR_DIR/package-lock.json" "$GLTF_VALIDATOR_STAMP"
fi
# <<< export: Khronos glTF-Validator <<<
# >>> web: browser assets and test tooling (web/) >>>
# three.js and protobuf.js are served by headcastd --http from web/node_modules (copied into
# the build, never fetched at run time); puppeteer-core drives Debian's chromium in the tests.
WEB_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/web"
WEB_STAMP="$WEB_DIR/node_modules/.headcast-installed-lock.json"
if [ ! -f "$WEB_DIR/node_modules/three/package.json" ] ||
   ! cmp -s "$WEB_DIR/package-lock.json" "$WEB_STAMP"; then
  PUPPETEER_SKIP_DOWNLOAD=1 npm ci --prefix "$WEB_DIR" --no-audit --no-fund --loglevel=error >/dev/null
  cp "$WEB_DIR/package-lock.json" "$WEB_STAMP"
fi
# <<< web <<<

echo "setup: all packages present"
