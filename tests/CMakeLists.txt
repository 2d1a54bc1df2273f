include(GoogleTest)

# The layers (core/layers.txt): tools/check_layers.py over the source tree's includes, and
# its own test, which plants wrong-way includes in a copy and expects each to be caught.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME check_layers COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/tools/check_layers.py
                                   ${PROJECT_SOURCE_DIR})
add_test(NAME check_layers_catches_wrong_way_includes
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_layers_test.py ${PROJECT_SOURCE_DIR})

# tests/ mirrors the source tree: the tests of core/texture/ are in tests/core/texture/, of
# service/wire/ in tests/service/wire/, of client/ in tests/client/, of tools/eval/ in
# tests/tools/eval/. Suites that test the whole (e2e, v4l2, soak, fleet, fuzz, web) have
# folders of their own.
#
# One test executable per suite, built from the *.cpp of its folders (a ;-list, relative to
# tests/), linked against the libraries it tests. Every test runs with HEADCAST_DATA_DIR
# pointing at the repository's data/.
function(headcast_test_suite name folders)
  set(srcs)
  foreach(folder IN LISTS folders)
    file(GLOB folder_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
    list(APPEND srcs ${folder_srcs})
  endforeach()
  # The end-to-end helpers are one library (headcast_e2e_support), not a source of each suite.
  list(FILTER srcs EXCLUDE REGEX "/e2e/(e2e_support|daemon_process)\\.cpp$")
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE GTest::gtest_main GTest::gmock ${ARGN})
  # The test code itself is compiled at -O1 in Release: its translation units (gtest, gRPC
  # stubs, nlohmann-json) are the largest half of a clean build, and what they run is the
  # libraries' code, which stays -O3. The sanitizer build sets its own level.
  if(NOT HEADCAST_SANITIZE)
    target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1>)
  endif()
  # Precompiled headers: parsing gtest, OpenCV (and gRPC with the generated API for
  # the suites that speak it) was 2.5-6 s of every test translation unit. Only suites with
  # a few sources gain from a header of their own.
  list(LENGTH srcs n_srcs)
  if(HEADCAST_PCH AND n_srcs GREATER_EQUAL 3)
    set(pch <gtest/gtest.h> <opencv2/core.hpp> <filesystem> <string> <vector>)
    if("headcast_service" IN_LIST ARGN)
      list(APPEND pch <grpcpp/grpcpp.h> <headcast/v1/headcast.grpc.pb.h>)
    endif()
    target_precompile_headers(${name} PRIVATE ${pch})
  endif()
  target_compile_definitions(${name} PRIVATE
    HEADCAST_TEST_DATA_DIR="${HEADCAST_DATA_DIR}"
    HEADCAST_TEST_SHARED_DIR="${HEADCAST_SHARED_DIR}"
    HEADCAST_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}"
    HEADCAST_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Tests that compare with the original float32 model (shared/ beside the checkout, as
  # in CI) look for it at run time and skip with a message where it is missing.
  gtest_discover_tests(${name}
    PROPERTIES ENVIRONMENT "HEADCAST_DATA_DIR=${HEADCAST_DATA_DIR}" ${HEADCAST_TEST_EXTRA_PROPERTIES}
    DISCOVERY_TIMEOUT 60)
endfunction()

headcast_test_suite(core_tests "core/common;core/model;core/render;core/io" headcast_core)
headcast_test_suite(regions_tests core/regions headcast_core_regions)
headcast_test_suite(shape_tests "core/database;core/fitting;core/shape" headcast_core headcast_eval_subjects)
headcast_test_suite(texture_tests "core/texture;core/photometric" headcast_core)
# Export tests (tests/core/io/export_*): tinygltf reads our GLBs back in the round-trip test
# only. Without it that test fails and says to run scripts/setup.sh.
find_package(TinyGLTF QUIET)
if(TinyGLTF_FOUND)
  target_link_libraries(core_tests PRIVATE TinyGLTF::TinyGLTF)
  target_compile_definitions(core_tests PRIVATE HEADCAST_HAVE_TINYGLTF=1)
endif()
headcast_test_suite(landmark_tests core/landmarks headcast_dlib)
# The V4L2 tests talk to an emulated camera: the LD_PRELOAD shim of tools/v4l2_emulator.
set(preload ${HEADCAST_V4L2_EMULATOR_PATH})
if(HEADCAST_SANITIZE)  # ASan insists on coming first among preloaded libraries
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE asan OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(preload "${asan}:${preload}")
endif()
set(HEADCAST_TEST_EXTRA_PROPERTIES ENVIRONMENT_MODIFICATION "LD_PRELOAD=set:${preload}")
headcast_test_suite(capture_tests capture headcast_capture)
unset(HEADCAST_TEST_EXTRA_PROPERTIES)
add_dependencies(capture_tests headcast_v4l2_emulator)
headcast_test_suite(tracking_tests core/tracking headcast_dlib headcast_capture headcast_eval_subjects)
# IncrementalAvatar on a real photo's landmarks, the topology against the export mesh.
headcast_test_suite(avatar_tests core/avatar headcast_dlib headcast_eval_subjects)
# Live expression (core/expression): the solver, and on a rendered clip whose mouth opens.
headcast_test_suite(expression_tests core/expression headcast_mouth_solve)
# The evaluation's pieces (NoW-style metric, Surrey fixture) and its CI subset.
headcast_test_suite(eval_tests tools/eval headcast_eval headcast_dlib)
# Everything below speaks gRPC or runs the `headcast` CLI (HEADCAST_WITH_GRPC=OFF: not built).
if(HEADCAST_WITH_GRPC)
  # CLI tests run the built `headcast` binary as a user would.
  headcast_test_suite(cli_tests client headcast_core)
  add_dependencies(cli_tests headcast)
  # The daemon and its gRPC API (tests/service: units; tests/e2e: headcastd on 127.0.0.1).
  headcast_test_suite(service_tests "service;service/http;service/wire" headcast_service)
  # The codec's golden test inflates the wire bytes itself.
  find_package(ZLIB REQUIRED)
  target_link_libraries(service_tests PRIVATE ZLIB::ZLIB)
  # The end-to-end helpers (headcastd in-process or as a process, gRPC stubs, clips), shared
  # by the e2e, V4L2, soak and fleet suites: compiled once instead of once per suite.
  add_library(headcast_e2e_support STATIC e2e/e2e_support.cpp e2e/daemon_process.cpp)
  target_link_libraries(headcast_e2e_support PUBLIC headcast_service GTest::gtest)
  target_compile_definitions(headcast_e2e_support PRIVATE
    HEADCAST_TEST_DATA_DIR="${HEADCAST_DATA_DIR}"
    HEADCAST_TEST_SHARED_DIR="${HEADCAST_SHARED_DIR}"
    HEADCAST_TEST_BINARY_DIR="${PROJECT_BINARY_DIR}"
    HEADCAST_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(NOT HEADCAST_SANITIZE)
    target_compile_options(headcast_e2e_support PRIVATE $<$<CONFIG:Release>:-O1>)
  endif()
  headcast_test_suite(e2e_tests e2e headcast_e2e_support headcast_service headcast_eval_subjects)
  add_dependencies(e2e_tests headcast headcastd)
  # headcastd on the emulated V4L2 camera: preloaded like the capture suite.
  set(HEADCAST_TEST_EXTRA_PROPERTIES ENVIRONMENT_MODIFICATION "LD_PRELOAD=set:${preload}")
  headcast_test_suite(e2e_v4l2_tests e2e/v4l2 headcast_e2e_support headcast_service)
  unset(HEADCAST_TEST_EXTRA_PROPERTIES)
  add_dependencies(e2e_v4l2_tests headcast_v4l2_emulator)
  # Soak and fault tests (tests/soak), labelled `soak`: scripts/test.sh leaves them out
  # (ctest -LE soak); CI runs their short form (~2 min) as its own step, scripts/soak.sh
  # the full one (HEADCAST_SOAK_FULL=1, ~10 min of churn). Preloaded like the V4L2 suites.
  set(HEADCAST_TEST_EXTRA_PROPERTIES ENVIRONMENT_MODIFICATION "LD_PRELOAD=set:${preload}" LABELS soak)
  headcast_test_suite(soak_tests soak headcast_e2e_support headcast_service)
  unset(HEADCAST_TEST_EXTRA_PROPERTIES)
  add_dependencies(soak_tests headcastd headcast_v4l2_emulator)
  # The fleet (issue 14): kiosks publishing to a nats-server of each test's own, relays,
  # `headcast watch` failing over (tests/fleet).
  headcast_test_suite(fleet_tests fleet headcast_e2e_support headcast_service headcast_relay)
  add_dependencies(fleet_tests headcast headcastd)
endif()

# The browser pages (tests/web/): headless Chromium driven by puppeteer-core from
# web/node_modules against headcastd --http; they skip (exit 77) where Chromium or the npm
# packages are missing. Labelled `web`; together they take about a minute on 2 idle cores.
find_program(HEADCAST_NODE node)
if(HEADCAST_NODE AND TARGET headcastd)
  add_test(NAME web_positions_decoder COMMAND ${HEADCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/positions_test.mjs)
  add_test(NAME web_image_size COMMAND ${HEADCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/image_size_test.mjs)
  add_test(NAME web_kiosk_viewer_token
           COMMAND ${HEADCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/kiosk_viewer_test.mjs
                   $<TARGET_FILE:headcastd> ${PROJECT_BINARY_DIR}/web_test/kiosk)
  set(fake_camera ${PROJECT_BINARY_DIR}/web_test/head_turn.y4m)
  add_custom_command(OUTPUT ${fake_camera}
                     COMMAND make_fake_camera ${HEADCAST_DATA_DIR}/samples/head_turn.avi ${fake_camera}
                     DEPENDS make_fake_camera ${HEADCAST_DATA_DIR}/samples/head_turn.avi)
  add_custom_target(headcast_web_fake_camera ALL DEPENDS ${fake_camera})
  add_test(NAME web_phone
           COMMAND ${HEADCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/phone_test.mjs
                   $<TARGET_FILE:headcastd> ${fake_camera} ${PROJECT_BINARY_DIR}/web_test/tls)
  # Live expression in the page (issue 12): the synthetic mouth-open clip, with a sidecar of
  # its true jawOpen weights, as the daemon's camera.
  set(mouth_clip ${PROJECT_BINARY_DIR}/web_test/mouth_open.avi)
  add_custom_command(OUTPUT ${mouth_clip}
                     COMMAND make_mouth_open_video ${mouth_clip}
                     DEPENDS make_mouth_open_video)
  add_custom_target(headcast_web_mouth_clip ALL DEPENDS ${mouth_clip})
  add_test(NAME web_viewer_expression
           COMMAND ${HEADCAST_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer_expression_test.mjs
                   $<TARGET_FILE:headcastd> ${mouth_clip})
  set_tests_properties(web_positions_decoder web_image_size web_kiosk_viewer_token web_phone web_viewer_expression PROPERTIES
                       LABELS web SKIP_RETURN_CODE 77 TIMEOUT 180
                       ENVIRONMENT "HEADCAST_DATA_DIR=${HEADCAST_DATA_DIR}")
  # Two browser tests at once on 2 cores would starve each other's daemon.
  set_tests_properties(web_kiosk_viewer_token web_phone web_viewer_expression PROPERTIES
                       RESOURCE_LOCK headcast_browser)
endif()
