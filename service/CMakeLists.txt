# headcastd and what it shares with the client.
find_package(ZLIB REQUIRED)
# Imported targets are directory-scoped: find gRPC here as well as in proto/.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

# headcast_wire: core/avatar's types <-> headcast.v1 messages and the position encodings;
# used by the daemon, `headcast watch`, the tests and the delivery benchmark.
add_library(headcast_wire STATIC wire/position_codec.cpp wire/avatar_messages.cpp wire/client_channel.cpp)
target_link_libraries(headcast_wire PUBLIC headcast_proto headcast_core gRPC::grpc++ PRIVATE ZLIB::ZLIB)

# headcast_service: the daemon without main(), so the end-to-end tests can run it in-process.
add_library(headcast_service STATIC
  avatar_hub.cpp avatar_store.cpp avatar_texturer.cpp daemon.cpp daemon_config.cpp error_boundary.cpp
  headcast_service.cpp identity_guard.cpp log.cpp metrics_server.cpp pipeline.cpp push_frame_filter.cpp request_checks.cpp session_messages.cpp
  stats_report.cpp)
target_link_libraries(headcast_service PUBLIC headcast_wire headcast_capture headcast_dlib
                                              gRPC::grpc++ gRPC::grpc++_reflection)

add_executable(headcastd main.cpp)
target_link_libraries(headcastd PRIVATE headcast_service CLI11::CLI11)
