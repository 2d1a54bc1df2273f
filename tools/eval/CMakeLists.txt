# What the tests, benchmarks and tools need and the product does not.
#
# headcast_eval_subjects: test subjects and measures with no detector in them, so the core
# suites (and their sanitizer build) can use them without dlib: the synthetic head turn
# (rendered in memory with its exact pose), the per-vertex shape error and exact closest
# points on a mesh.
add_library(headcast_eval_subjects STATIC synthetic_head_turn.cpp shape_error.cpp closest_point.cpp)
target_link_libraries(headcast_eval_subjects PUBLIC headcast_core)

# headcast_eval: the evaluation (docs/EVALUATION.md): the Surrey Face Model test fixture
# (non-commercial, so never part of data/), out-of-model test heads rendered from it, and
# the NoW-style scan-to-mesh shape error.
file(GLOB HEADCAST_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER HEADCAST_EVAL_SOURCES EXCLUDE REGEX ".*/(synthetic_head_turn|shape_error|closest_point)\\.cpp$")
add_library(headcast_eval STATIC ${HEADCAST_EVAL_SOURCES})
target_link_libraries(headcast_eval PUBLIC headcast_eval_subjects headcast_dlib headcast_core)
target_compile_definitions(headcast_eval PRIVATE
  HEADCAST_EVAL_FIXTURE_DIR="${PROJECT_SOURCE_DIR}/tests/data")
