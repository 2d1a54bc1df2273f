# headcast_core: everything in core/ except the one translation unit that includes dlib
# (headcast_dlib), so that dlib's heavy headers compile once.
file(GLOB_RECURSE HEADCAST_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER HEADCAST_CORE_SOURCES EXCLUDE REGEX ".*/dlib_.*\\.cpp$")
# The landmarker choice constructs the dlib detector, so it lives with it.
list(FILTER HEADCAST_CORE_SOURCES EXCLUDE REGEX ".*/landmarks/landmarker\\.cpp$")
add_library(headcast_core STATIC ${HEADCAST_CORE_SOURCES})
target_include_directories(headcast_core PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(headcast_core PUBLIC ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json
                                           Threads::Threads)
# The morph's inner loop (exp, sqrt over every vertex for every landmark) only vectorises
# with -ffast-math and -fopenmp-simd (glibc then declares its SIMD expf); its results stay within float rounding (tests/shape/equations_test).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/shape/landmark_morph.cpp PROPERTIES COMPILE_OPTIONS "-ffast-math;-fopenmp-simd")
# Only paths.cpp needs the data folder's absolute path: on the whole library it would make
# every file's compile line differ between two checkouts, so ccache could share none.
set_property(SOURCE ${CMAKE_CURRENT_SOURCE_DIR}/common/paths.cpp APPEND PROPERTY COMPILE_DEFINITIONS
             HEADCAST_DEFAULT_DATA_DIR="${HEADCAST_DATA_DIR}")

file(GLOB HEADCAST_DLIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/landmarks/dlib_*.cpp)
list(APPEND HEADCAST_DLIB_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/landmarks/landmarker.cpp)
if(HEADCAST_DLIB_SOURCES)
  add_library(headcast_dlib STATIC ${HEADCAST_DLIB_SOURCES})
  target_link_libraries(headcast_dlib PUBLIC headcast_core PRIVATE dlib::dlib)
endif()
