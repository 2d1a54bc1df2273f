# The `headcast` CLI. Command files are compiled straight into the executable (not a
# static library) so their file-scope registrars are never dropped by the linker.
file(GLOB HEADCAST_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
add_executable(headcast main.cpp ${HEADCAST_CLI_COMMANDS})
target_link_libraries(headcast PRIVATE headcast_core CLI11::CLI11)
if(TARGET headcast_dlib)
  target_link_libraries(headcast PRIVATE headcast_dlib)
endif()
if(TARGET headcast_capture)
  target_link_libraries(headcast PRIVATE headcast_capture)
endif()
# The gRPC client commands (watch, push) speak headcast.v1 through headcast_wire.
if(TARGET headcast_wire)
  target_link_libraries(headcast PRIVATE headcast_wire)
endif()
# `headcast relay`: the fleet's gRPC front end over NATS (service/relay/).
if(TARGET headcast_relay)
  target_link_libraries(headcast PRIVATE headcast_relay)
endif()
