# libFuzzer targets (HEADCAST_FUZZ=ON, with CMAKE_CXX_COMPILER=clang++): the code under
# test is compiled into each target with -fsanitize=fuzzer,address (coverage-guided and
# checked); the libraries around it are linked as they are. scripts/fuzz.sh builds and
# runs them on the seed corpora in tests/fuzz/corpus/<target>/.
set(HEADCAST_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)

function(headcast_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp ${F_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
  target_compile_options(${name} PRIVATE ${HEADCAST_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${HEADCAST_FUZZ_FLAGS})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
endfunction()

find_path(FUZZ_TURBOJPEG_INCLUDE_DIR turbojpeg.h REQUIRED)
find_library(FUZZ_TURBOJPEG_LIBRARY NAMES turbojpeg REQUIRED)
set(decoder_sources ${PROJECT_SOURCE_DIR}/capture/frame_decode.cpp ${PROJECT_SOURCE_DIR}/capture/capture_log.cpp)

headcast_fuzz_target(fuzz_frame_decode SOURCES ${decoder_sources}
                     LIBS ${OpenCV_LIBS} ${FUZZ_TURBOJPEG_LIBRARY})
headcast_fuzz_target(fuzz_push_frames SOURCES ${decoder_sources} ${PROJECT_SOURCE_DIR}/service/push_frame_filter.cpp
                     LIBS headcast_proto ${OpenCV_LIBS} ${FUZZ_TURBOJPEG_LIBRARY})
headcast_fuzz_target(fuzz_source_uri SOURCES ${PROJECT_SOURCE_DIR}/capture/source_uri.cpp)
# The parser checks the shape method's and the landmarker's names (their own small files,
# without the reconstruction or dlib) and the fleet options (nats_config_checks.cpp, without
# the NATS client), so the target builds in seconds, not with the whole core library.
headcast_fuzz_target(fuzz_config SOURCES ${PROJECT_SOURCE_DIR}/service/daemon_config.cpp
                     ${PROJECT_SOURCE_DIR}/service/nats/nats_config_checks.cpp
                     ${PROJECT_SOURCE_DIR}/core/shape/shape_method_names.cpp
                     ${PROJECT_SOURCE_DIR}/core/landmarks/landmarker_names.cpp
                     ${PROJECT_SOURCE_DIR}/core/common/paths.cpp
                     LIBS nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_definitions(fuzz_config PRIVATE HEADCAST_DEFAULT_DATA_DIR="${HEADCAST_DATA_DIR}")
find_package(TinyGLTF REQUIRED)
headcast_fuzz_target(fuzz_glb_reader LIBS nlohmann_json::nlohmann_json)
get_target_property(tinygltf_includes TinyGLTF::TinyGLTF INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(fuzz_glb_reader PRIVATE ${tinygltf_includes})

# The seed generator (not a fuzzer): make_seeds tests/fuzz/corpus
add_executable(fuzz_make_seeds make_seeds.cpp)
target_include_directories(fuzz_make_seeds PRIVATE ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(fuzz_make_seeds PRIVATE headcast_proto ${OpenCV_LIBS})
