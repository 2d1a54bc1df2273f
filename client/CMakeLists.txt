# The `headcast` CLI. Command files are compiled straight into the executable (not a
# static library) so their file-scope registrars are never dropped by the linker.
# The gRPC client commands (watch, push, sessions, stats) speak headcast.v1 through
# headcast_wire; `headcast relay` is the fleet's gRPC front end over NATS (service/relay/).
file(GLOB HEADCAST_CLI_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
add_executable(headcast main.cpp ${HEADCAST_CLI_COMMANDS})
target_link_libraries(headcast PRIVATE headcast_core headcast_dlib headcast_capture headcast_wire
                                       headcast_relay CLI11::CLI11)
