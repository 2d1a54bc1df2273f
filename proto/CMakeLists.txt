# headcast_proto: the generated protobuf + gRPC code of proto/headcast/v1, in one small
# library used only by service/ and client/ (generated code compiles slowly; nothing in
# core/ or capture/ may depend on it).
#
# Debian 12 ships no CMake config for protobuf: FindProtobuf provides protobuf_generate.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

add_library(headcast_proto STATIC ${CMAKE_CURRENT_SOURCE_DIR}/headcast/v1/headcast.proto)
protobuf_generate(TARGET headcast_proto LANGUAGE cpp
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET headcast_proto LANGUAGE grpc
                  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                  PLUGIN "protoc-gen-grpc=\$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
# Include as "headcast/v1/headcast.grpc.pb.h".
target_include_directories(headcast_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(headcast_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
# Generated code is not ours to fix: keep -Wall, drop -Wextra's unused-parameter noise.
target_compile_options(headcast_proto PRIVATE -Wno-extra -Wno-unused-parameter)
