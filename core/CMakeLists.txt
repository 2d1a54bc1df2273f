# core/: one static library per folder (a layer), headcast_core_<folder>, built from that
# folder's *.cpp and linking exactly the layers that core/layers.txt names for it. That file
# is the one place the layer order is written; tools/check_layers.py checks the #includes
# against it (ctest: check_layers).
#
# headcast_core links every layer, for the programs and tests that use core/ as a whole.
# headcast_dlib is the one translation unit that includes dlib (plus the landmarker choice,
# which constructs the dlib detector), so that dlib's heavy headers compile once.

# The third-party libraries every layer may use; the others link them through common.
set(HEADCAST_CORE_THIRD_PARTY ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)

# One layer: the folder's sources (a folder of headers only gives an INTERFACE library).
function(headcast_core_layer layer)
  set(target headcast_core_${layer})
  foreach(dep IN LISTS ARGN)
    if(NOT TARGET headcast_core_${dep})
      message(FATAL_ERROR "core/layers.txt: '${layer}' names '${dep}', which is not a layer above it")
    endif()
  endforeach()
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  # dlib's translation units and the landmarker choice go into headcast_dlib (below).
  list(FILTER srcs EXCLUDE REGEX ".*/dlib_[^/]*\\.cpp$")
  list(FILTER srcs EXCLUDE REGEX ".*/landmarks/(landmarker|hybrid_landmark_detector)\\.cpp$")
  list(TRANSFORM ARGN PREPEND headcast_core_ OUTPUT_VARIABLE deps)
  if(srcs)
    add_library(${target} STATIC ${srcs})
    target_link_libraries(${target} PUBLIC ${deps})
  else()
    add_library(${target} INTERFACE)
    target_link_libraries(${target} INTERFACE ${deps})
  endif()
  set(HEADCAST_CORE_LAYER_TARGETS ${HEADCAST_CORE_LAYER_TARGETS} ${target} PARENT_SCOPE)
endfunction()

file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/layers.txt layer_lines REGEX "^[a-z0-9_]+:")
set(HEADCAST_CORE_LAYERS)
set(HEADCAST_CORE_LAYER_TARGETS)
foreach(line IN LISTS layer_lines)
  string(REGEX MATCH "^([a-z0-9_]+):(.*)$" _ "${line}")
  set(layer ${CMAKE_MATCH_1})
  separate_arguments(layer_deps UNIX_COMMAND "${CMAKE_MATCH_2}")
  if(NOT IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${layer})
    message(FATAL_ERROR "core/layers.txt names '${layer}', but there is no folder core/${layer}/")
  endif()
  headcast_core_layer(${layer} ${layer_deps})
  list(APPEND HEADCAST_CORE_LAYERS ${layer})
endforeach()

# A folder that core/layers.txt does not name yet still builds: as a layer above all the
# others (tools/check_layers.py fails until its line is added, and says what to write).
file(GLOB core_children LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(child IN LISTS core_children)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child} AND NOT child IN_LIST HEADCAST_CORE_LAYERS)
    message(WARNING "core/${child}/ is not in core/layers.txt: built as a layer above all others; add its line")
    headcast_core_layer(${child} ${HEADCAST_CORE_LAYERS})
    list(APPEND HEADCAST_CORE_LAYERS ${child})
  endif()
endforeach()

target_include_directories(headcast_core_common PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(headcast_core_common PUBLIC ${HEADCAST_CORE_THIRD_PARTY})
# Only paths.cpp needs the data folder's absolute path: on the whole library it would make
# every file's compile line differ between two checkouts, so ccache could share none.
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/common/paths.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             HEADCAST_DEFAULT_DATA_DIR="${HEADCAST_DATA_DIR}")
# The morph's inner loop (exp, sqrt over every vertex for every landmark) only vectorises
# with -ffast-math and -fopenmp-simd (glibc then declares its SIMD expf); its results stay within float rounding (tests/core/shape/equations_test).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/shape/landmark_morph.cpp PROPERTIES COMPILE_OPTIONS "-ffast-math;-fopenmp-simd")

add_library(headcast_core INTERFACE)
target_link_libraries(headcast_core INTERFACE ${HEADCAST_CORE_LAYER_TARGETS})

file(GLOB HEADCAST_DLIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/landmarks/dlib_*.cpp)
list(APPEND HEADCAST_DLIB_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/landmarks/landmarker.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/landmarks/hybrid_landmark_detector.cpp)
add_library(headcast_dlib STATIC ${HEADCAST_DLIB_SOURCES})
target_link_libraries(headcast_dlib PUBLIC headcast_core PRIVATE dlib::dlib)
