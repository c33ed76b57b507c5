// Unpacking a pipeline's report bundle (the pipeline job's artifact) into a directory. The
// bundle comes from the server: its paths are not trusted.
#ifndef XRL_CLIENT_REPORT_BUNDLE_H_
#define XRL_CLIENT_REPORT_BUNDLE_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace xrl::client {

// OkStatus if `path` may name a file of a bundle: non-empty, at most 1024 bytes, relative, made of
// '/'-separated components that are neither empty, "." nor "..", with characters only from
// [A-Za-z0-9._-]. InvalidArgumentError saying why otherwise.
absl::Status CheckBundlePath(const std::string& path);

// Writes every file of the bundle (JSON {"format": "xrl.report_bundle", "files": [{"path",
// "base64"}, ...]}) under `dir`, creating it; returns the paths written, relative to `dir`, in
// the bundle's order. Nothing is written unless every check passes first:
//  - InvalidArgumentError: not a bundle, a path CheckBundlePath refuses, a path listed twice or
//    that is also another path's directory, bad base64;
//  - FailedPreconditionError: a path under `dir` that already has a symlink at or above it
//    (inside `dir`; `dir` itself may be one, the user named it), or a non-directory where a
//    directory is needed, or a directory where the file goes.
// Files are written to a fresh temporary name (O_EXCL | O_NOFOLLOW) and renamed into place.
// `dir` must pass CheckReportDestination(dir, overwrite) first; with `overwrite` its earlier
// contents are removed (after the bundle has been parsed and checked), so that the folder holds
// this report and nothing else.
absl::StatusOr<std::vector<std::string>> WriteReportBundle(const std::string& bundle_json,
                                                           const std::string& dir,
                                                           bool overwrite = false);

// The one rule for where a report may be written (xrlctl's pipeline and report download; the
// Python client's report() has the same): a missing or empty `dir` is fine. A non-empty one is
// refused (FailedPreconditionError naming --overwrite) unless `overwrite`, which replaces it
// whole, and then only if it holds an index.html (a report: a folder that is not one is never
// emptied). `dir` itself may be a symlink to a directory; a non-directory is refused.
absl::Status CheckReportDestination(const std::string& dir, bool overwrite);

}  // namespace xrl::client

#endif  // XRL_CLIENT_REPORT_BUNDLE_H_
