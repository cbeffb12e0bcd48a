# lightcap::proto: the wire and session-log schema (lightcap.v1), generated at build time, never committed.
lightcap_add_library(proto SOURCES lightcap/v1/wire.proto lightcap/v1/session.proto PUBLIC_DEPS protobuf::libprotobuf)
protobuf_generate(TARGET lightcap_proto LANGUAGE cpp
                  IMPORT_DIRS "${CMAKE_CURRENT_SOURCE_DIR}"
                  PROTOC_OUT_DIR "${PROJECT_BINARY_DIR}/proto")
# Generated code is not ours to warn about.
target_compile_options(lightcap_proto PRIVATE -w)
# protoc's own includes are relative to the import dir; lightcap code includes "proto/lightcap/v1/wire.pb.h".
target_include_directories(lightcap_proto PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/proto>)
