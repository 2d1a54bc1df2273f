# headcastd and what it shares with the client.
find_package(ZLIB REQUIRED)
# Imported targets are directory-scoped: find gRPC here as well as in proto/.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

# headcast_wire: core/avatar's types <-> headcast.v1 messages and the position encodings;
# used by the daemon, `headcast watch`, the tests and the delivery benchmark.
add_library(headcast_wire STATIC wire/position_codec.cpp wire/avatar_messages.cpp wire/client_channel.cpp wire/rig_messages.cpp)
target_link_libraries(headcast_wire PUBLIC headcast_proto headcast_core gRPC::grpc++ PRIVATE ZLIB::ZLIB)

# One log line format for the daemon and the relay (gRPC's and FFmpeg's own lines included).
add_library(headcast_log STATIC log.cpp)
target_include_directories(headcast_log PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(headcast_log PUBLIC headcast_capture gRPC::grpc++)

# headcast_service: the daemon without main(), so the end-to-end tests can run it in-process.
add_library(headcast_service STATIC
  avatar_hub.cpp avatar_store.cpp daemon.cpp daemon_config.cpp error_boundary.cpp
  listen_address.cpp
  headcast_service.cpp identity_guard.cpp kiosk_follow.cpp metrics_server.cpp pipeline.cpp
  push_frame_filter.cpp
  reconstruction_worker.cpp request_checks.cpp session_archive.cpp session_controller.cpp session_messages.cpp
  stats_report.cpp)
target_link_libraries(headcast_service PUBLIC headcast_wire headcast_log headcast_capture headcast_dlib
                                              gRPC::grpc++ gRPC::grpc++_reflection)

# The fleet (docs/DEPLOYMENT.md): the kiosk's NATS JetStream publisher and the relay.
# Debian 12's libnats-dev (cnats 3.4) and OpenSSL's SHA-256 (object digests, token hashes).
# (pkg-config: Debian's cnats CMake config names a static library the package lacks.)
find_package(PkgConfig REQUIRED)
pkg_check_modules(NATS REQUIRED IMPORTED_TARGET libnats)
find_package(OpenSSL REQUIRED)
add_library(headcast_nats STATIC nats/nats_connection.cpp nats/nats_config_checks.cpp nats/object_store.cpp)
target_link_libraries(headcast_nats PUBLIC headcast_core headcast_log PkgConfig::NATS PRIVATE OpenSSL::Crypto nlohmann_json::nlohmann_json)
target_sources(headcast_service PRIVATE nats/nats_publisher.cpp)
target_link_libraries(headcast_service PUBLIC headcast_nats PRIVATE OpenSSL::Crypto)
add_library(headcast_relay STATIC relay/kiosk_mirror.cpp relay/relay_service.cpp relay/relay.cpp)
target_link_libraries(headcast_relay PUBLIC headcast_wire headcast_nats gRPC::grpc++ gRPC::grpc++_reflection
                                     PRIVATE OpenSSL::Crypto)

# --http: the browser pages and the headcast.v1 calls over WebSockets (service/http/),
# with OpenSSL for HTTPS and the WebSocket handshake's SHA-1.
target_sources(headcast_service PRIVATE guidance.cpp http/connection.cpp http/http_request.cpp
                                        http/http_response.cpp http/websocket.cpp http/web_api.cpp
                                        http/web_server.cpp)
target_link_libraries(headcast_service PUBLIC OpenSSL::SSL OpenSSL::Crypto)
set_source_files_properties(http/web_server.cpp PROPERTIES
  COMPILE_DEFINITIONS HEADCAST_WEB_DIR="${PROJECT_BINARY_DIR}/web")

# The pages and their assets, copied into build/web at build time from web/ and the npm
# packages its lock file pins (`npm ci --prefix web`); headcastd serves them from there.
set(HEADCAST_WEB_SOURCES
  ${PROJECT_SOURCE_DIR}/web/pages/kiosk.html ${PROJECT_SOURCE_DIR}/web/pages/viewer.html
  ${PROJECT_SOURCE_DIR}/web/pages/phone.html)
file(GLOB HEADCAST_WEB_SCRIPTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/web/src/*.js ${PROJECT_SOURCE_DIR}/web/src/*.css)
set(HEADCAST_WEB_PACKAGES
  ${PROJECT_SOURCE_DIR}/web/node_modules/three/build/three.module.js
  ${PROJECT_SOURCE_DIR}/web/node_modules/three/examples/jsm/webxr/VRButton.js
  ${PROJECT_SOURCE_DIR}/web/node_modules/protobufjs/dist/protobuf.min.js)
set(web_outputs)
foreach(f ${HEADCAST_WEB_SOURCES})
  get_filename_component(n ${f} NAME)
  list(APPEND web_outputs ${PROJECT_BINARY_DIR}/web/${n})
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/web/${n} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${PROJECT_BINARY_DIR}/web/${n} DEPENDS ${f})
endforeach()
foreach(f ${HEADCAST_WEB_SCRIPTS} ${PROJECT_SOURCE_DIR}/proto/headcast/v1/headcast.proto)
  get_filename_component(n ${f} NAME)
  list(APPEND web_outputs ${PROJECT_BINARY_DIR}/web/assets/${n})
  add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/web/assets/${n} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${PROJECT_BINARY_DIR}/web/assets/${n} DEPENDS ${f})
endforeach()
set(HEADCAST_WEB_ASSETS_OK TRUE)
foreach(f ${HEADCAST_WEB_PACKAGES})
  get_filename_component(n ${f} NAME)
  if(EXISTS ${f})
    list(APPEND web_outputs ${PROJECT_BINARY_DIR}/web/assets/${n})
    add_custom_command(OUTPUT ${PROJECT_BINARY_DIR}/web/assets/${n} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${PROJECT_BINARY_DIR}/web/assets/${n} DEPENDS ${f})
  else()
    set(HEADCAST_WEB_ASSETS_OK FALSE)
  endif()
endforeach()
if(NOT HEADCAST_WEB_ASSETS_OK)
  message(WARNING "web/node_modules is missing: run `npm ci --prefix web` (scripts/setup.sh does) and "
                  "re-run cmake; until then headcastd --http serves its API but not three.js / protobuf.js")
endif()
set(HEADCAST_WEB_ASSETS_OK ${HEADCAST_WEB_ASSETS_OK} PARENT_SCOPE)
add_custom_target(headcast_web ALL DEPENDS ${web_outputs})

add_executable(headcastd main.cpp)
add_dependencies(headcastd headcast_web)
target_link_libraries(headcastd PRIVATE headcast_service CLI11::CLI11)
