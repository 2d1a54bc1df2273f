# libheadcast_v4l2_emulator.so: an LD_PRELOAD shim that emulates one V4L2 webcam at a
# path that does not exist on disk (default /dev/video-emu), for machines without a
# camera or without V4L2 in the kernel. See emu_device.h for its environment variables
# and emu_control.h for the commands that unplug it, slow it down or corrupt frames.
find_path(TURBOJPEG_INCLUDE_DIR turbojpeg.h REQUIRED)
find_library(TURBOJPEG_LIBRARY NAMES turbojpeg REQUIRED)

file(GLOB HEADCAST_V4L2_EMU_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(headcast_v4l2_emulator SHARED ${HEADCAST_V4L2_EMU_SOURCES})
target_include_directories(headcast_v4l2_emulator PRIVATE ${OpenCV_INCLUDE_DIRS} ${TURBOJPEG_INCLUDE_DIR})
target_link_libraries(headcast_v4l2_emulator PRIVATE opencv_core opencv_imgproc opencv_imgcodecs
                      opencv_videoio ${TURBOJPEG_LIBRARY} Threads::Threads ${CMAKE_DL_LIBS})
# Only the interposed libc symbols and the control function are exported. Fortify
# wrappers would turn our definitions of open()/read()/poll() into redefinitions.
set_target_properties(headcast_v4l2_emulator PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tools/v4l2_emulator)
# Optimised in every build type: a Debug emulator could not produce 720p YUYV at 30 fps,
# and the tests time its frames.
target_compile_options(headcast_v4l2_emulator PRIVATE -U_FORTIFY_SOURCE -O2)
# The shim goes into programs built without sanitizers too; an ASan shim would require
# the ASan runtime to be loaded first.
if(HEADCAST_SANITIZE)
  target_compile_options(headcast_v4l2_emulator PRIVATE -fno-sanitize=all)
  target_link_options(headcast_v4l2_emulator PRIVATE -fno-sanitize=all)
endif()
set(HEADCAST_V4L2_EMULATOR_PATH
    ${PROJECT_BINARY_DIR}/tools/v4l2_emulator/libheadcast_v4l2_emulator.so
    CACHE INTERNAL "LD_PRELOAD path of the V4L2 emulator")
