# Google Benchmark programs. Run them from a Release build; figures and the machine they
# were measured on are in docs/PERFORMANCE.md.
function(headcast_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${ARGN})
  target_compile_definitions(${name} PRIVATE HEADCAST_BENCH_DATA_DIR="${HEADCAST_DATA_DIR}")
endfunction()

headcast_benchmark(shape_bench headcast_core headcast_eval)
headcast_benchmark(mesh_bench headcast_core)
headcast_benchmark(export_bench headcast_core)
headcast_benchmark(capture_bench headcast_capture)
headcast_benchmark(tracking_bench headcast_dlib headcast_capture headcast_eval_subjects)
headcast_benchmark(texture_bench headcast_core)
if(HEADCAST_WITH_GRPC)
  headcast_benchmark(delivery_bench headcast_service)
  # The fleet: ready -> received through `headcast relay` and NATS, beside the direct path.
  headcast_benchmark(relay_bench headcast_service)
  target_compile_definitions(relay_bench PRIVATE HEADCAST_BENCH_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(relay_bench headcast)
endif()
# Live expression (issue 12): the solver alone, and decode + track + solve per frame.
if(TARGET headcast_dlib AND TARGET headcast_capture AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/expression_bench.cpp)
  headcast_benchmark(expression_bench headcast_dlib headcast_capture headcast_mouth_clip)
endif()
