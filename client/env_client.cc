#include "client/env_client.h"

#include <chrono>
#include <variant>
#include <vector>

#include "client/grpc_status.h"

namespace xrl::client {
namespace {

// Sets the request's `action_kind` oneof from `action`.
template <typename Request>
void SetAction(const EnvAction& action, Request& request) {
  if (const int* index = std::get_if<int>(&action)) {
    request.set_action(*index);
    return;
  }
  // Set even when empty, so that the server sees the kind the caller meant.
  v1::ContinuousAction* values = request.mutable_continuous_action();
  for (float v : std::get<std::vector<float>>(action)) values->add_values(v);
}

}  // namespace

EnvClient::EnvClient(std::shared_ptr<grpc::Channel> channel, std::string address,
                     int timeout_seconds, std::string token)
    : stub_(v1::EnvironmentService::NewStub(channel)),
      address_(std::move(address)),
      timeout_seconds_(timeout_seconds),
      token_(std::move(token)) {}

void EnvClient::Prepare(grpc::ClientContext& context) const {
  if (!token_.empty()) context.AddMetadata("authorization", "Bearer " + token_);
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(timeout_seconds_));
}

absl::Status EnvClient::Convert(const grpc::Status& status) const {
  return FromGrpcStatus(status, address_);
}

absl::StatusOr<v1::ListEnvironmentsResponse> EnvClient::ListEnvironments() {
  grpc::ClientContext context;
  Prepare(context);
  v1::ListEnvironmentsResponse response;
  if (absl::Status s = Convert(stub_->ListEnvironments(&context, {}, &response)); !s.ok()) return s;
  return response;
}

absl::StatusOr<v1::AddEnvResponse> EnvClient::AddEnv(const v1::AddEnvRequest& request) {
  grpc::ClientContext context;
  Prepare(context);
  v1::AddEnvResponse response;
  if (absl::Status s = Convert(stub_->AddEnv(&context, request, &response)); !s.ok()) return s;
  return response;
}

absl::Status EnvClient::RemoveEnv(const std::string& env_id) {
  grpc::ClientContext context;
  Prepare(context);
  v1::RemoveEnvRequest request;
  request.set_env_id(env_id);
  v1::RemoveEnvResponse response;
  return Convert(stub_->RemoveEnv(&context, request, &response));
}

absl::StatusOr<v1::ResetSessionResponse> EnvClient::NewSession(const std::string& env_id,
                                                               std::optional<uint64_t> seed,
                                                               std::span<const double> state) {
  grpc::ClientContext context;
  Prepare(context);
  v1::ResetSessionRequest request;
  request.set_env_id(env_id);
  if (seed.has_value()) {
    request.set_seed(*seed);
  } else {
    for (double v : state) request.mutable_state()->add_values(v);
  }
  v1::ResetSessionResponse response;
  if (absl::Status s = Convert(stub_->ResetSession(&context, request, &response)); !s.ok()) {
    return s;
  }
  return response;
}

absl::StatusOr<v1::StepResponse> EnvClient::Step(const std::string& session_id,
                                                 const EnvAction& action) {
  grpc::ClientContext context;
  Prepare(context);
  v1::StepSessionRequest request;
  request.set_session_id(session_id);
  SetAction(action, request);
  v1::StepResponse response;
  if (absl::Status s = Convert(stub_->StepSession(&context, request, &response)); !s.ok()) return s;
  return response;
}

absl::Status EnvClient::Close(const std::string& session_id) {
  grpc::ClientContext context;
  Prepare(context);
  v1::CloseSessionRequest request;
  request.set_session_id(session_id);
  v1::CloseSessionResponse response;
  return Convert(stub_->CloseSession(&context, request, &response));
}

absl::StatusOr<v1::StepResponse> EnvClient::StepFromState(const std::string& env_id,
                                                          std::span<const double> state,
                                                          const EnvAction& action,
                                                          bool already_terminated) {
  grpc::ClientContext context;
  Prepare(context);
  v1::StepFromStateRequest request;
  request.set_env_id(env_id);
  for (double v : state) request.add_state(v);
  SetAction(action, request);
  request.set_already_terminated(already_terminated);
  v1::StepResponse response;
  if (absl::Status s = Convert(stub_->StepFromState(&context, request, &response)); !s.ok()) {
    return s;
  }
  return response;
}

}  // namespace xrl::client
