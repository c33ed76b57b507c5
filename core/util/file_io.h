// Whole-file reads and crash-safe whole-file writes.
#ifndef XRL_CORE_UTIL_FILE_IO_H_
#define XRL_CORE_UTIL_FILE_IO_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace xrl::util {

// Writes `contents` to a temporary file beside `path`, fsyncs it, then renames it over `path`: a
// reader sees the old file or the new one, never a partial one. On failure the temporary file is
// removed; RESOURCE_EXHAUSTED when the disk (or a quota, or the file size limit) is full.
absl::Status WriteFileAtomically(const std::string& path, const std::string& contents);

// The file's bytes; NotFoundError if it does not exist.
absl::StatusOr<std::string> ReadFile(const std::string& path);

}  // namespace xrl::util

#endif  // XRL_CORE_UTIL_FILE_IO_H_
