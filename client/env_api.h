// The environment operations that `env replay` needs (EnvironmentService's sessions and its
// stateless step), as an interface so replay runs against an in-memory fake in tests. EnvClient
// is the gRPC implementation.
#ifndef XRL_CLIENT_ENV_API_H_
#define XRL_CLIENT_ENV_API_H_

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "xrl/v1/environment.pb.h"

namespace xrl::client {

// An action as the environment's action space takes it: an index for a discrete space, one
// float32 value per component for a Box space. The server rejects the wrong kind.
using EnvAction = std::variant<int, std::vector<float>>;

class EnvApi {
 public:
  virtual ~EnvApi() = default;

  // New session for env_id, started from `seed` or, if absent, from `state`.
  virtual absl::StatusOr<v1::ResetSessionResponse> NewSession(const std::string& env_id,
                                                              std::optional<uint64_t> seed,
                                                              std::span<const double> state) = 0;
  virtual absl::StatusOr<v1::StepResponse> Step(const std::string& session_id,
                                                const EnvAction& action) = 0;
  virtual absl::Status Close(const std::string& session_id) = 0;
  // One step from an explicit internal state, without a session.
  virtual absl::StatusOr<v1::StepResponse> StepFromState(const std::string& env_id,
                                                         std::span<const double> state,
                                                         const EnvAction& action,
                                                         bool already_terminated) = 0;

 protected:
  EnvApi() = default;
  EnvApi(const EnvApi&) = default;
  EnvApi& operator=(const EnvApi&) = default;
};

}  // namespace xrl::client

#endif  // XRL_CLIENT_ENV_API_H_
