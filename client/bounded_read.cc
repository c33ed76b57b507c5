#include "client/bounded_read.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <vector>

#include "absl/strings/str_cat.h"

namespace xrl::client {

std::string ByteSize(size_t bytes) {
  constexpr size_t kMiB = size_t{1} << 20;
  if (bytes >= kMiB && bytes % kMiB == 0) return absl::StrCat(bytes / kMiB, " MiB");
  return absl::StrCat(bytes, " bytes");
}

absl::StatusOr<std::string> ReadFileAtMost(const std::string& path, size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int error = errno;
    if (error == ENOENT) return absl::NotFoundError(absl::StrCat("'", path, "' does not exist"));
    return absl::FailedPreconditionError(
        absl::StrCat("cannot open '", path, "': ", std::strerror(error)));
  }
  std::string bytes;
  std::vector<char> buffer(64 * 1024);
  // Invariant: bytes.size() <= max_bytes + 1, so a huge file costs one buffer past the bound.
  while (bytes.size() <= max_bytes) {
    const size_t want = std::min(buffer.size(), max_bytes + 1 - bytes.size());
    in.read(buffer.data(), static_cast<std::streamsize>(want));
    bytes.append(buffer.data(), static_cast<size_t>(in.gcount()));
    if (!in) break;
  }
  if (in.bad()) {
    return absl::FailedPreconditionError(absl::StrCat("cannot read '", path, "'"));
  }
  if (bytes.size() > max_bytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("'", path, "' is larger than ", ByteSize(max_bytes)));
  }
  return bytes;
}

}  // namespace xrl::client
