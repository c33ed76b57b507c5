# /metrics: Prometheus' text format, RPC figures from a gRPC interceptor, the server's state.
add_library(xrl_metrics_lib STATIC
  prometheus_text.cc
  rpc_metrics.cc
  server_metrics.cc
)
target_include_directories(xrl_metrics_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(xrl_metrics_lib PUBLIC xrl_server_lib gRPC::grpc++ PRIVATE xrl_build_flags)
