#include "client/command_error.h"

#include "absl/strings/str_cat.h"

namespace xrl::client {

void ThrowIfError(const absl::Status& status, const std::string& context) {
  if (status.ok()) return;
  throw CommandError(
      kExitFailure,
      absl::StrCat(context, ": ", absl::StatusCodeToString(status.code()), ": ", status.message()));
}

}  // namespace xrl::client
