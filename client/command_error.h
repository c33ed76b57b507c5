// How a verb reports failure to main(), which alone decides the process exit code.
#ifndef XRL_CLIENT_COMMAND_ERROR_H_
#define XRL_CLIENT_COMMAND_ERROR_H_

#include <stdexcept>
#include <string>

#include "absl/status/status.h"

namespace xrl::client {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // the command ran and failed (server error, bad file, ...)
inline constexpr int kExitUsage = 2;    // the command line itself is wrong

// Thrown by verb callbacks; caught only in main().
class CommandError : public std::runtime_error {
 public:
  CommandError(int exit_code, const std::string& message)
      : std::runtime_error(message), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

// Throws CommandError(kExitFailure, context + ": " + message) unless `status` is ok.
void ThrowIfError(const absl::Status& status, const std::string& context);

}  // namespace xrl::client

#endif  // XRL_CLIENT_COMMAND_ERROR_H_
