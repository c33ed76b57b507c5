# xrld: service implementations over core/, plus the server binary.
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)

add_library(xrl_server_lib STATIC
  admission.cc
  artifact_service.cc
  artifact_store.cc
  auth.cc
  csv_row_counter.cc
  data_dir_check.cc
  data_dir_lock.cc
  env_registrations.cc
  environment_service.cc
  job.cc
  job_kind_id.cc
  job_manager.cc
  job_service.cc
  jobs/child_jobs.cc
  jobs/collect.cc
  jobs/common.cc
  jobs/distill.cc
  jobs/evaluate.cc
  jobs/pipeline.cc
  jobs/register.cc
  jobs/train.cc
  jobs/upload.cc
  local_artifact_store.cc
  model_explanation.cc
  pg_connection.cc
  pg_job_store.cc
  proto_convert.cc
  rules_export.cc
  sqlite_job_store.cc
  scratch_dir.cc
  server_options.cc
  server_stores.cc
  remote_env.cc
  session_manager.cc
  sha256.cc
  status_mapping.cc
  store_health.cc
  upload_job.cc
  watch_limits.cc
)
target_include_directories(xrl_server_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(xrl_server_lib
  PUBLIC xrl_core xrl_export xrl_proto gRPC::grpc++ spdlog::spdlog SQLite::SQLite3 PkgConfig::LIBPQ
  PRIVATE OpenSSL::Crypto xrl_build_flags)

add_subdirectory(metrics)
add_subdirectory(http)

add_executable(xrld main.cc)
# `xrld --version` prints the project version.
target_compile_definitions(xrld PRIVATE XRL_VERSION="${PROJECT_VERSION}")
target_link_libraries(xrld PRIVATE xrl_server_lib xrl_http_lib xrl_metrics_lib
  gRPC::grpc++_reflection CLI11::CLI11
  Threads::Threads xrl_build_flags)
