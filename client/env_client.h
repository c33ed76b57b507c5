// Client library for xrl.v1.EnvironmentService: one method per RPC, errors as absl::Status.
#ifndef XRL_CLIENT_ENV_CLIENT_H_
#define XRL_CLIENT_ENV_CLIENT_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <optional>
#include <span>
#include <string>

#include "absl/status/statusor.h"
#include "client/env_api.h"
#include "xrl/v1/environment.grpc.pb.h"

namespace xrl::client {

// Thread-compatible; the channel may be shared.
class EnvClient final : public EnvApi {
 public:
  // `address` is only used in error messages; every call gets `timeout_seconds` as deadline.
  EnvClient(std::shared_ptr<grpc::Channel> channel, std::string address, int timeout_seconds,
            std::string token = "");

  absl::StatusOr<v1::ListEnvironmentsResponse> ListEnvironments();
  absl::StatusOr<v1::AddEnvResponse> AddEnv(const v1::AddEnvRequest& request);
  absl::Status RemoveEnv(const std::string& env_id);
  // EnvApi, over RPC.
  absl::StatusOr<v1::ResetSessionResponse> NewSession(const std::string& env_id,
                                                      std::optional<uint64_t> seed,
                                                      std::span<const double> state) override;
  absl::StatusOr<v1::StepResponse> Step(const std::string& session_id,
                                        const EnvAction& action) override;
  absl::Status Close(const std::string& session_id) override;
  absl::StatusOr<v1::StepResponse> StepFromState(const std::string& env_id,
                                                 std::span<const double> state,
                                                 const EnvAction& action,
                                                 bool already_terminated) override;

 private:
  void Prepare(grpc::ClientContext& context) const;
  absl::Status Convert(const grpc::Status& status) const;

  std::unique_ptr<v1::EnvironmentService::Stub> stub_;
  std::string address_;
  int timeout_seconds_;
  std::string token_;  // sent as "authorization: Bearer <token>" when not empty
};

}  // namespace xrl::client

#endif  // XRL_CLIENT_ENV_CLIENT_H_
