# xrld's HTTP port: /metrics, the dashboard and its JSON API, on cpp-httplib (libcpp-httplib-dev).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# The dashboard's files, compiled in (server/http/static_assets.h).
set(XRL_HTTP_ASSETS
  ${CMAKE_CURRENT_SOURCE_DIR}/static/index.html
  ${CMAKE_CURRENT_SOURCE_DIR}/static/app.js
  ${CMAKE_CURRENT_SOURCE_DIR}/static/style.css
)
set(XRL_HTTP_ASSETS_CC ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cc)
add_custom_command(
  OUTPUT ${XRL_HTTP_ASSETS_CC}
  COMMAND ${CMAKE_COMMAND} "-DFILES=${XRL_HTTP_ASSETS}" -DOUT=${XRL_HTTP_ASSETS_CC}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${XRL_HTTP_ASSETS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the dashboard's files"
  VERBATIM)

add_library(xrl_http_lib STATIC
  curve_recorder.cc
  dashboard_api.cc
  guarded_server.cc
  http_frontend.cc
  http_server.cc
  ${XRL_HTTP_ASSETS_CC}
)
target_include_directories(xrl_http_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(xrl_http_lib
  PUBLIC xrl_metrics_lib xrl_server_lib gRPC::grpc++
  PRIVATE PkgConfig::HTTPLIB xrl_build_flags)
