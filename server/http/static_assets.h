// The dashboard's files, compiled into xrld (server/http/static/, embedded by embed_assets.cmake),
// plus Chart.js read from Debian's libjs-chart.js. Served by name from a fixed table: no request
// path ever reaches the file system.
#ifndef XRL_SERVER_HTTP_STATIC_ASSETS_H_
#define XRL_SERVER_HTTP_STATIC_ASSETS_H_

#include <string>
#include <string_view>

namespace xrl::server::http {

struct StaticAsset {
  std::string_view content_type;
  std::string_view body;
};

// The embedded file `name` ("index.html", "app.js", "style.css"), or nullptr.
const StaticAsset* FindEmbeddedAsset(std::string_view name);

// Where Chart.js (UMD build) is read from: Debian's libjs-chart.js.
inline constexpr char kChartJsPath[] = "/usr/share/javascript/chart.js/chart.min.js";

}  // namespace xrl::server::http

#endif  // XRL_SERVER_HTTP_STATIC_ASSETS_H_
