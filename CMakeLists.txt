cmake_minimum_required(VERSION 3.22)
project(headcast VERSION 0.1.0 LANGUAGES CXX C)

# Release (-O3) by default: dlib's shape predictor is ~4x slower at -O2.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HEADCAST_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(HEADCAST_BUILD_TESTS "Build the tests" ON)
option(HEADCAST_BUILD_BENCH "Build the benchmarks" ON)
# libFuzzer targets (tests/fuzz; needs CMAKE_CXX_COMPILER=clang++): scripts/fuzz.sh.
option(HEADCAST_FUZZ "Build the libFuzzer targets" OFF)
# OFF builds core/ and capture/ (their libraries, tools and tests) without gRPC or
# Protobuf: no proto/, service/ or client/.
option(HEADCAST_WITH_GRPC "Build the daemon, the CLI and everything that speaks gRPC" ON)
# Precompiled headers for the test suites and the CLI (the front end of gtest, gRPC, OpenCV
# and Eigen dominated their clean build). OFF for tools that read the sources one by one.
option(HEADCAST_PCH "Precompile the heavy headers of the tests and the CLI" ON)

add_compile_options(-Wall -Wextra)
if(HEADCAST_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Where the project's data lives at run time (the ICT model, the sample media).
# Binaries look here unless HEADCAST_DATA_DIR is set in the environment.
set(HEADCAST_DATA_DIR "${CMAKE_SOURCE_DIR}/data" CACHE PATH "headcast data directory")
# A copy of the project's shared/ folder (only tests that compare against the original
# float32 model use it; the product never reads it).
set(HEADCAST_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "shared/ folder beside the repository")

find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio objdetect dnn)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(dlib REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(core)
add_subdirectory(capture)
if(HEADCAST_WITH_GRPC)
  add_subdirectory(proto)
  add_subdirectory(service)
  add_subdirectory(client)
endif()
add_subdirectory(tools/eval)

if(HEADCAST_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(HEADCAST_FUZZ)
  if(NOT HEADCAST_WITH_GRPC)
    message(FATAL_ERROR "HEADCAST_FUZZ needs HEADCAST_WITH_GRPC=ON (fuzz_push_frames parses headcast.v1 messages)")
  endif()
  add_subdirectory(tests/fuzz)
endif()
if(HEADCAST_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

add_executable(pack_ict_model tools/pack_ict_model.cpp)
target_link_libraries(pack_ict_model PRIVATE headcast_core)

# Measures the shape pipeline's constants on held-out heads (docs/EVALUATION.md).
add_executable(shape_sweep tools/shape_sweep.cpp)
target_link_libraries(shape_sweep PRIVATE headcast_eval_subjects)

# Renders the bundled sample photo data/samples/frontal.jpg (see the tool's header).
add_executable(make_sample tools/make_sample.cpp)
target_link_libraries(make_sample PRIVATE headcast_core)

# The evaluation of docs/EVALUATION.md: every shape method on held-out in-model and
# out-of-model (Surrey) heads, with landmark, pose, shape, texture and selection errors.
add_executable(method_eval tools/method_eval.cpp)
target_link_libraries(method_eval PRIVATE headcast_eval)

# Renders the synthetic head-turn video and its pose sidecar, data/samples/head_turn.avi
# (see the tool's header).
add_executable(make_head_turn_video tools/make_head_turn_video.cpp)
target_link_libraries(make_head_turn_video PRIVATE headcast_eval_subjects)

# The synthetic mouth-open clip (tools/mouth_open_clip.h): the expression tests render it in
# memory, make_mouth_open_video writes it for the browser test and for trying it by hand.
add_library(headcast_mouth_clip STATIC tools/mouth_open_clip.cpp)
target_link_libraries(headcast_mouth_clip PUBLIC headcast_core)
add_executable(make_mouth_open_video tools/make_mouth_open_video.cpp)
target_link_libraries(make_mouth_open_video PRIVATE headcast_mouth_clip)
# The clip tracked with dlib and solved as the daemon solves it (tools/mouth_open_solve.h):
# the expression tests and expression_eval, the live-expression figures of docs/EVALUATION.md.
add_library(headcast_mouth_solve STATIC tools/mouth_open_solve.cpp)
target_link_libraries(headcast_mouth_solve PUBLIC headcast_mouth_clip headcast_dlib)
add_executable(expression_eval tools/expression_eval.cpp)
target_link_libraries(expression_eval PRIVATE headcast_mouth_solve)

# The input images of the MediaPipe parity fixture tests/data/mediapipe/
# (tools/mediapipe/make_parity_fixture.sh).
add_executable(make_parity_inputs tools/mediapipe/make_parity_inputs.cpp)
target_link_libraries(make_parity_inputs PRIVATE headcast_dlib)

# The 468-point -> ICT surface table data/mediapipe/ict_correspondence.txt (see the tool).
add_executable(make_ict_correspondence tools/mediapipe/make_ict_correspondence.cpp)
target_link_libraries(make_ict_correspondence PRIVATE headcast_eval)
# ... re-placed where the network puts its points on rendered ICT heads (see the tool).
add_executable(calibrate_ict_correspondence tools/mediapipe/calibrate_ict_correspondence.cpp)
target_link_libraries(calibrate_ict_correspondence PRIVATE headcast_eval)

# Cuts the bundled side stills data/samples/left.jpg and right.jpg (+ side_stills.json, their
# true pose) out of the sample video (see the tool's header).
add_executable(cut_side_stills tools/cut_side_stills.cpp)
target_link_libraries(cut_side_stills PRIVATE headcast_core)

# The phone page's browser test films the bundled sample through Chromium's fake camera,
# which reads Y4M (tests/web/).
add_executable(make_fake_camera tools/make_fake_camera.cpp)
target_link_libraries(make_fake_camera PRIVATE headcast_core)
# Whether the focal length can be told from three views (docs/EVALUATION.md, "Focal length").
add_executable(focal_probe tools/focal_probe.cpp)
target_link_libraries(focal_probe PRIVATE headcast_eval)
