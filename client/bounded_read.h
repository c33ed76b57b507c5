// Reading a whole user-named file with a bound on its size, so a wrong path (a log, a device) is
// refused before it is held in memory.
#ifndef XRL_CLIENT_BOUNDED_READ_H_
#define XRL_CLIENT_BOUNDED_READ_H_

#include <cstddef>
#include <string>

#include "absl/status/statusor.h"

namespace xrl::client {

// The file's bytes. NotFoundError if it does not exist, FailedPreconditionError if it cannot be
// opened or read, InvalidArgumentError ("... is larger than 1 MiB") if it holds more than
// `max_bytes` bytes; at most max_bytes + 1 bytes are read either way.
absl::StatusOr<std::string> ReadFileAtMost(const std::string& path, size_t max_bytes);

// "1 MiB", "256 MiB", "1000 bytes": a size as the messages above quote it.
std::string ByteSize(size_t bytes);

}  // namespace xrl::client

#endif  // XRL_CLIENT_BOUNDED_READ_H_
