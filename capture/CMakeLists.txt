# headcast_capture: frame sources (V4L2, HTTP MJPEG / RTSP via FFmpeg, video files,
# image folders) behind one URI-chosen interface. Knows nothing about faces.
find_path(TURBOJPEG_INCLUDE_DIR turbojpeg.h REQUIRED)
find_library(TURBOJPEG_LIBRARY NAMES turbojpeg REQUIRED)
# libavutil (Debian's libavutil-dev, the same library OpenCV's FFmpeg backend loads): only
# for av_log_set_callback, so FFmpeg's messages go through our log (ffmpeg_log.h).
find_package(PkgConfig REQUIRED)
pkg_check_modules(AVUTIL REQUIRED IMPORTED_TARGET libavutil)

file(GLOB_RECURSE HEADCAST_CAPTURE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(headcast_capture STATIC ${HEADCAST_CAPTURE_SOURCES})
target_include_directories(headcast_capture PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_include_directories(headcast_capture PRIVATE ${TURBOJPEG_INCLUDE_DIR})
target_link_libraries(headcast_capture PUBLIC ${OpenCV_LIBS} Threads::Threads ${TURBOJPEG_LIBRARY}
                                       PRIVATE PkgConfig::AVUTIL)

# The LD_PRELOAD V4L2 camera emulator the capture tests run against (and that anyone can
# put in front of a V4L2 program on a machine without a camera).
add_subdirectory(${PROJECT_SOURCE_DIR}/tools/v4l2_emulator ${PROJECT_BINARY_DIR}/tools/v4l2_emulator)
