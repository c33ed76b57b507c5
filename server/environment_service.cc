#include "server/environment_service.h"

#include <cmath>
#include <span>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "server/status_mapping.h"

namespace xrl::server {
namespace {

void ToProto(const envs::BoxSpace& box, xrl::v1::BoxSpace* out) {
  for (float v : box.low) out->add_low(v);
  for (float v : box.high) out->add_high(v);
}

void ToProto(const envs::EnvSpec& spec, xrl::v1::EnvironmentSpec* out,
             const std::string& source = "builtin") {
  out->set_id(spec.id);
  out->set_source(source);
  out->set_ppo_preset(spec.ppo_preset);
  ToProto(spec.observation_space, out->mutable_observation_space());
  out->set_num_actions(spec.num_actions());
  if (spec.continuous_actions()) ToProto(spec.action_box, out->mutable_action_space());
  out->set_max_episode_steps(spec.max_episode_steps);
  if (spec.has_reward_threshold) out->set_reward_threshold(spec.reward_threshold);
  for (const auto& n : spec.observation_names) out->add_observation_names(n);
  for (const auto& n : spec.action_names) out->add_action_names(n);
  for (const auto& n : spec.state_names) out->add_state_names(n);
  for (double v : spec.state_low) out->add_state_low(v);
  for (double v : spec.state_high) out->add_state_high(v);
}

// Prefixes a core error with the request field it concerns.
absl::Status ForField(const char* field, const absl::Status& status) {
  if (status.ok()) return status;
  return absl::Status(status.code(), absl::StrCat(field, ": ", status.message()));
}

absl::StatusOr<std::unique_ptr<envs::Env>> MakeForRequest(const std::string& env_id) {
  if (env_id.empty()) return absl::InvalidArgumentError("env_id: required");
  absl::StatusOr<std::unique_ptr<envs::Env>> env = envs::MakeEnv(env_id);
  if (!env.ok()) return ForField("env_id", env.status());
  return env;
}

void FillStep(const envs::Env& env, const std::vector<float>& obs, const envs::StepResult& r,
              xrl::v1::StepResponse* out) {
  for (double v : env.GetState()) out->add_state(v);
  for (float v : obs) out->add_observation(v);
  out->set_reward(r.reward);
  out->set_terminated(r.terminated);
  out->set_truncated(r.truncated);
  out->set_elapsed_steps(env.elapsed_steps());
}

// Checks the request's action against `env`'s action space and steps with it. Request is
// StepSessionRequest or StepFromStateRequest (the same `action_kind` oneof). A failed check leaves
// `env` untouched. Core accepts infinite continuous actions (Gymnasium defines them); the service
// refuses them since no client means one.
template <typename Request>
absl::StatusOr<envs::StepResult> CheckedStep(const Request& request, envs::Env& env,
                                             std::span<float> obs) {
  if (request.action_kind_case() == Request::kContinuousAction) {
    const auto& values = request.continuous_action().values();
    const std::span<const float> action(values.data(), values.size());
    if (absl::Status s = env.ValidateAction(action); !s.ok()) {
      return ForField("continuous_action", s);
    }
    for (size_t i = 0; i < action.size(); ++i) {
      if (!std::isfinite(action[i])) {
        return absl::InvalidArgumentError(
            absl::StrCat("continuous_action.values[", i, "] (", env.spec().action_names[i], ") is ",
                         action[i], ": allowed finite float32 values (clipped to [",
                         env.spec().action_box.low[i], ", ", env.spec().action_box.high[i], "])"));
      }
    }
    return env.Step(action, obs);
  }
  if (env.continuous_actions()) {
    const char* field =
        request.action_kind_case() == Request::kAction ? "action" : "continuous_action";
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": ", env.spec().id, " has a Box action space: send continuous_action",
                     " with ", env.action_dim(), " float value(s), not an action index"));
  }
  // Unset is action 0: a client built before the oneof sends nothing for it.
  const int action = request.action();
  if (absl::Status s = env.ValidateAction(action); !s.ok()) return ForField("action", s);
  return env.Step(action, obs);
}

// Resets `env` as the request asks; fills state and observation.
absl::Status ApplyReset(const xrl::v1::ResetSessionRequest& request, bool new_session,
                        envs::Env& env, xrl::v1::ResetSessionResponse* response) {
  std::vector<float> obs(env.obs_dim());
  switch (request.init_case()) {
    case xrl::v1::ResetSessionRequest::kSeed:
      env.Reset(request.seed(), obs);
      break;
    case xrl::v1::ResetSessionRequest::kState: {
      const auto& values = request.state().values();
      const std::vector<double> state(values.begin(), values.end());
      if (absl::Status s = env.SetState(state, obs); !s.ok()) return ForField("state", s);
      break;
    }
    case xrl::v1::ResetSessionRequest::INIT_NOT_SET:
      if (new_session) {
        return absl::InvalidArgumentError("seed or state: one is required for a new session");
      }
      env.Reset(std::nullopt, obs);
      break;
  }
  response->set_env_id(env.spec().id);
  response->clear_state();
  for (double v : env.GetState()) response->add_state(v);
  response->clear_observation();
  for (float v : obs) response->add_observation(v);
  return absl::OkStatus();
}

}  // namespace

grpc::Status EnvironmentServiceImpl::ListEnvironments(grpc::ServerContext* context,
                                                      const xrl::v1::ListEnvironmentsRequest*,
                                                      xrl::v1::ListEnvironmentsResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  for (const auto* list : {&envs::RegisteredEnvs(), &envs::ContinuousEnvs()}) {
    for (const envs::EnvSpec& spec : *list) ToProto(spec, response->add_environments());
  }
  if (registrations_ != nullptr) {
    // The store's list, not this process's registry: it includes other replicas' registrations.
    absl::StatusOr<std::vector<envs::EnvEntry>> added = registrations_->List();
    if (!added.ok()) return ToGrpcStatus(added.status());
    for (const envs::EnvEntry& e : *added) {
      ToProto(e.spec, response->add_environments(), e.source);
    }
  }
  return grpc::Status::OK;
}

grpc::Status EnvironmentServiceImpl::AddEnv(grpc::ServerContext* context,
                                            const xrl::v1::AddEnvRequest* request,
                                            xrl::v1::AddEnvResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  if (registrations_ == nullptr) {
    return ToGrpcStatus(absl::FailedPreconditionError("this server registers no environments"));
  }
  absl::StatusOr<envs::EnvSpec> spec =
      registrations_->Add(request->env_id(), request->target(), request->ppo_preset());
  if (!spec.ok()) return ToGrpcStatus(spec.status());
  ToProto(*spec, response->mutable_environment(), absl::StrCat("remote ", request->target()));
  return grpc::Status::OK;
}

grpc::Status EnvironmentServiceImpl::RemoveEnv(grpc::ServerContext* context,
                                               const xrl::v1::RemoveEnvRequest* request,
                                               xrl::v1::RemoveEnvResponse*) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  if (registrations_ == nullptr) {
    return ToGrpcStatus(absl::FailedPreconditionError("this server registers no environments"));
  }
  return ToGrpcStatus(registrations_->Remove(request->env_id()));
}

grpc::Status EnvironmentServiceImpl::ResetSession(grpc::ServerContext* context,
                                                  const xrl::v1::ResetSessionRequest* request,
                                                  xrl::v1::ResetSessionResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  if (request->session_id().empty()) {
    absl::StatusOr<std::unique_ptr<envs::Env>> env = MakeForRequest(request->env_id());
    if (!env.ok()) return ToGrpcStatus(env.status());
    if (absl::Status s = ApplyReset(*request, /*new_session=*/true, **env, response); !s.ok()) {
      return ToGrpcStatus(s);
    }
    absl::StatusOr<std::string> id = sessions_->Create(*std::move(env));
    if (!id.ok()) return ToGrpcStatus(id.status());
    response->set_session_id(*id);
    return grpc::Status::OK;
  }
  const absl::Status status = sessions_->WithSession(request->session_id(), [&](envs::Env& env) {
    if (!request->env_id().empty() && request->env_id() != env.spec().id) {
      return absl::InvalidArgumentError(
          absl::StrCat("env_id: session runs ", env.spec().id, ", not ", request->env_id()));
    }
    return ApplyReset(*request, /*new_session=*/false, env, response);
  });
  if (status.ok()) response->set_session_id(request->session_id());
  return ToGrpcStatus(status);
}

grpc::Status EnvironmentServiceImpl::StepSession(grpc::ServerContext* context,
                                                 const xrl::v1::StepSessionRequest* request,
                                                 xrl::v1::StepResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  return ToGrpcStatus(sessions_->WithSession(request->session_id(), [&](envs::Env& env) {
    std::vector<float> obs(env.obs_dim());
    const absl::StatusOr<envs::StepResult> r = CheckedStep(*request, env, obs);
    if (!r.ok()) return r.status();
    FillStep(env, obs, *r, response);
    return absl::OkStatus();
  }));
}

grpc::Status EnvironmentServiceImpl::CloseSession(grpc::ServerContext* context,
                                                  const xrl::v1::CloseSessionRequest* request,
                                                  xrl::v1::CloseSessionResponse*) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  return ToGrpcStatus(sessions_->Close(request->session_id()));
}

grpc::Status EnvironmentServiceImpl::StepFromState(grpc::ServerContext* context,
                                                   const xrl::v1::StepFromStateRequest* request,
                                                   xrl::v1::StepResponse* response) {
  if (grpc::Status a = auth_->Check(context); !a.ok()) return a;
  absl::StatusOr<std::unique_ptr<envs::Env>> made = MakeForRequest(request->env_id());
  if (!made.ok()) return ToGrpcStatus(made.status());
  envs::Env& env = **made;
  env.set_max_episode_steps(0);  // a single raw step: no time limit
  std::vector<float> obs(env.obs_dim());
  const std::vector<double> state(request->state().begin(), request->state().end());
  if (absl::Status s = env.SetState(state, obs, request->already_terminated()); !s.ok()) {
    return ToGrpcStatus(ForField("state", s));
  }
  const absl::StatusOr<envs::StepResult> r = CheckedStep(*request, env, obs);
  if (!r.ok()) return ToGrpcStatus(r.status());
  FillStep(env, obs, *r, response);
  response->set_elapsed_steps(0);
  return grpc::Status::OK;
}

}  // namespace xrl::server
