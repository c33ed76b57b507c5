# xrlctl: client library (one class per RPC service, spec builders, printers) plus one file per
# verb.
add_library(xrl_client_lib STATIC
  agent_table.cc
  artifact_args.cc
  artifact_client.cc
  bounded_read.cc
  command_error.cc
  connection.cc
  enum_names.cc
  env_client.cc
  explanation_printer.cc
  flag_terms.cc
  grpc_status.cc
  job_client.cc
  job_fields.cc
  job_pages.cc
  job_printer.cc
  json_writer.cc
  ppo_config_help.cc
  proto_json.cc
  region_query.cc
  replay.cc
  report_bundle.cc
  report_fetch.cc
  seed_flag.cc
  spec_builders.cc
  submit_common.cc
  table_printer.cc
  tune_flags.cc
)
target_include_directories(xrl_client_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(xrl_client_lib
  PUBLIC xrl_core xrl_proto gRPC::grpc++ absl::status absl::statusor absl::strings absl::time
    nlohmann_json::nlohmann_json CLI11::CLI11
  PRIVATE xrl_build_flags)

add_executable(xrlctl
  main.cc
  artifacts_download.cc
  datasets_upload.cc
  env_replay.cc
  env_reset.cc
  envs_add.cc
  envs_list.cc
  explain.cc
  explain_regions.cc
  jobs_cancel.cc
  jobs_delete.cc
  jobs_get.cc
  jobs_list.cc
  jobs_watch.cc
  pipeline.cc
  report_download.cc
  rules_get.cc
  submit_collect.cc
  submit_distill.cc
  submit_evaluate.cc
  submit_train.cc
  teachers_import.cc
)
target_link_libraries(xrlctl PRIVATE xrl_client_lib CLI11::CLI11 xrl_build_flags)
