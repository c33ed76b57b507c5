# Generated Protobuf and gRPC code, in its own library so nothing in core/ sees it.
set(XRL_PROTOS
  ${CMAKE_CURRENT_SOURCE_DIR}/xrl/v1/environment.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/xrl/v1/env_provider.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/xrl/v1/models.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/xrl/v1/jobs.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/xrl/v1/artifacts.proto
)

set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${gen_dir})
get_target_property(grpc_cpp_plugin gRPC::grpc_cpp_plugin LOCATION)

set(gen_srcs)
foreach(proto ${XRL_PROTOS})
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${proto})
  string(REGEX REPLACE "\\.proto$" "" stem ${rel})
  set(outs
    ${gen_dir}/${stem}.pb.cc ${gen_dir}/${stem}.pb.h
    ${gen_dir}/${stem}.grpc.pb.cc ${gen_dir}/${stem}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND protobuf::protoc
      --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
      --cpp_out=${gen_dir}
      --grpc_out=${gen_dir}
      --plugin=protoc-gen-grpc=${grpc_cpp_plugin}
      ${proto}
    DEPENDS ${proto}
    COMMENT "protoc ${rel}")
  list(APPEND gen_srcs ${outs})
endforeach()

add_library(xrl_proto STATIC ${gen_srcs})
# Generated code is not ours to warn about.
target_include_directories(xrl_proto SYSTEM PUBLIC ${gen_dir})
target_link_libraries(xrl_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
