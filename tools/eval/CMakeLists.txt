# headcast_eval: what the evaluation needs and the product does not (docs/EVALUATION.md):
# the Surrey Face Model test fixture (non-commercial, so never part of data/), out-of-model
# test heads rendered from it, and the NoW-style scan-to-mesh shape error.
file(GLOB HEADCAST_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(headcast_eval STATIC ${HEADCAST_EVAL_SOURCES})
target_link_libraries(headcast_eval PUBLIC headcast_dlib headcast_core)
target_compile_definitions(headcast_eval PRIVATE
  HEADCAST_EVAL_FIXTURE_DIR="${PROJECT_SOURCE_DIR}/tests/data")
