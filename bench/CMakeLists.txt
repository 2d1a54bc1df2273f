# Google Benchmark programs. Run them from a Release build; figures and the machine they
# were measured on are in docs/PERFORMANCE.md.
function(headcast_benchmark name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${ARGN})
  target_compile_definitions(${name} PRIVATE HEADCAST_BENCH_DATA_DIR="${HEADCAST_DATA_DIR}")
endfunction()

headcast_benchmark(shape_bench headcast_core)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/export_bench.cpp)
  headcast_benchmark(export_bench headcast_core)
endif()
if(TARGET headcast_capture AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/capture_bench.cpp)
  headcast_benchmark(capture_bench headcast_capture)
endif()
if(TARGET headcast_dlib AND TARGET headcast_capture AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tracking_bench.cpp)
  headcast_benchmark(tracking_bench headcast_dlib headcast_capture)
endif()
