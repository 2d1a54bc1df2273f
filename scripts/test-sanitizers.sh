#!/usr/bin/env bash
# The sanitizer configuration of CI: AddressSanitizer + UBSan (leaks included) over the
# core suites (face model, regions, renderer, shape pipeline, database cache, export) and
# the capture suite (V4L2 through the preloaded emulator, HTTP MJPEG / RTSP, files), which
# need neither dlib nor gRPC and build in a few minutes on 2 cores. The capture tests
# wait on events and use a manual clock for pacing, so a sanitizer's slowdown does not
# break them (docs/TESTING.md).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build-asan}
# HEADCAST_WITH_GRPC=OFF: these suites build without proto/, service/ and client/, and CI
# sees that configuration configure and build. -O1 -g1: the level AddressSanitizer's
# documentation recommends, with line tables only, so a report still names file and line
# while the build skips -O2's inlining and full debug info for Eigen's and OpenCV's
# templates (the slowest part of it).
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHEADCAST_SANITIZE=ON \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DHEADCAST_BUILD_BENCH=OFF -DHEADCAST_WITH_GRPC=OFF
cmake --build "$BUILD_DIR" -j "$(nproc)" --target core_tests regions_tests shape_tests capture_tests headcast_v4l2_emulator
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Suites not built here register a placeholder test named <suite>_NOT_BUILT: skip those.
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)" --timeout 600 -E '_NOT_BUILT'
