// Unpacking a pipeline's report bundle (the pipeline job's artifact) into a directory.
#ifndef XRL_CLIENT_REPORT_BUNDLE_H_
#define XRL_CLIENT_REPORT_BUNDLE_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace xrl::client {

// Writes every file of the bundle (JSON {"format": "xrl.report_bundle", "files": [{"path",
// "base64"}]}) under `dir`, creating it; returns the paths written, relative to `dir`. A path that
// is absolute, contains "..", or has characters outside [A-Za-z0-9._/-] is refused
// (InvalidArgumentError) before anything is written.
absl::StatusOr<std::vector<std::string>> WriteReportBundle(const std::string& bundle_json,
                                                           const std::string& dir);

}  // namespace xrl::client

#endif  // XRL_CLIENT_REPORT_BUNDLE_H_
