# xrlctl: client library (one class per RPC service, printers) plus one file per verb.
add_library(xrl_client_lib STATIC
  artifact_args.cc
  artifact_client.cc
  command_error.cc
  connection.cc
  env_client.cc
  grpc_status.cc
  job_client.cc
  job_printer.cc
  submit_common.cc
  json_writer.cc
  replay.cc
  report_bundle.cc
  table_printer.cc
)
target_include_directories(xrl_client_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(xrl_client_lib
  PUBLIC xrl_core xrl_proto gRPC::grpc++ absl::status absl::statusor absl::strings
    nlohmann_json::nlohmann_json
  PRIVATE xrl_build_flags)

add_executable(xrlctl
  main.cc
  artifacts_download.cc
  datasets_upload.cc
  explain.cc
  rules_get.cc
  env_replay.cc
  env_reset.cc
  envs_list.cc
  jobs.cc
  pipeline.cc
  submit_collect.cc
  submit_distill.cc
  submit_evaluate.cc
  submit_train.cc
)
target_link_libraries(xrlctl PRIVATE xrl_client_lib CLI11::CLI11 xrl_build_flags)
