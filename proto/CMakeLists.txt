# Protobuf messages (railstab_proto, no gRPC) and the gRPC service stubs
# (railstab_grpc), generated from proto/railstab/v1/*.proto.
file(GLOB RAILSTAB_PROTOS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/railstab/v1/*.proto)
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${GEN_DIR})
get_target_property(GRPC_CPP_PLUGIN gRPC::grpc_cpp_plugin LOCATION)

set(PROTO_SRCS)
set(GRPC_SRCS)
foreach(proto ${RAILSTAB_PROTOS})
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${proto})
  string(REGEX REPLACE "\\.proto$" "" base ${rel})
  set(pb_cc ${GEN_DIR}/${base}.pb.cc)
  set(pb_h ${GEN_DIR}/${base}.pb.h)
  set(grpc_cc ${GEN_DIR}/${base}.grpc.pb.cc)
  set(grpc_h ${GEN_DIR}/${base}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${pb_cc} ${pb_h} ${grpc_cc} ${grpc_h}
    COMMAND protobuf::protoc
      --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
      --cpp_out=${GEN_DIR}
      --grpc_out=${GEN_DIR}
      --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
      ${rel}
    DEPENDS ${proto} protobuf::protoc
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "protoc ${rel}")
  list(APPEND PROTO_SRCS ${pb_cc})
  list(APPEND GRPC_SRCS ${grpc_cc})
endforeach()

add_library(railstab_proto STATIC ${PROTO_SRCS})
# job_state.h: hand-written helpers on the generated types, beside the .proto.
target_include_directories(railstab_proto PUBLIC ${GEN_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(railstab_proto PUBLIC protobuf::libprotobuf)
# Generated code is not ours to keep warning-clean.
target_compile_options(railstab_proto PRIVATE -w)

add_library(railstab_grpc STATIC ${GRPC_SRCS})
target_include_directories(railstab_grpc PUBLIC ${GEN_DIR})
target_link_libraries(railstab_grpc PUBLIC railstab_proto gRPC::grpc++)
target_compile_options(railstab_grpc PRIVATE -w)
