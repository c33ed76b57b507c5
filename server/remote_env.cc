#include "server/remote_env.h"

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "xrl/v1/env_provider.grpc.pb.h"

namespace xrl::server {
namespace {

constexpr int kMaxObsDim = 4096;
constexpr int kMaxActions = 4096;
constexpr int kMaxActionDim = 64;
constexpr int kMaxEpisodeSteps = 10000000;

std::string Where(const envs::EnvSpec& spec, const RemoteEnvTarget& where) {
  return absl::StrCat("environment ", spec.id, " at ", where.target);
}

std::shared_ptr<grpc::Channel> Dial(const std::string& target) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(64 << 20);
  return grpc::CreateCustomChannel(target, grpc::InsecureChannelCredentials(), args);
}

absl::StatusOr<envs::BoxSpace> BoxFromProto(const xrl::v1::BoxSpace& box, const char* field,
                                            int max_dim, bool finite) {
  if (box.low_size() != box.high_size() || box.low_size() < 1 || box.low_size() > max_dim) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": ", box.low_size(), " low and ",
                                                   box.high_size(), " high bounds; allowed 1..",
                                                   max_dim, " each"));
  }
  envs::BoxSpace out;
  for (int i = 0; i < box.low_size(); ++i) {
    const float low = static_cast<float>(box.low(i));
    const float high = static_cast<float>(box.high(i));
    if (std::isnan(low) || std::isnan(high) || low > high ||
        (finite && (!std::isfinite(low) || !std::isfinite(high)))) {
      return absl::InvalidArgumentError(absl::StrCat(field, "[", i, "]: [", low, ", ", high,
                                                     "] is not a ", finite ? "finite " : "",
                                                     "interval"));
    }
    out.low.push_back(low);
    out.high.push_back(high);
  }
  return out;
}

absl::StatusOr<RemoteEnvDescription> FromProto(const std::string& env_id,
                                               const xrl::v1::DescribeEnvResponse& d) {
  if (d.id() != env_id) {
    return absl::InvalidArgumentError(
        absl::StrCat("id: the provider serves ", d.id(), ", not ", env_id));
  }
  RemoteEnvDescription out;
  envs::EnvSpec& spec = out.spec;
  spec.id = env_id;
  absl::StatusOr<envs::BoxSpace> obs =
      BoxFromProto(d.observation_space(), "observation_space", kMaxObsDim, /*finite=*/false);
  if (!obs.ok()) return obs.status();
  spec.observation_space = *std::move(obs);
  int action_count = 0;
  switch (d.action_space_case()) {
    case xrl::v1::DescribeEnvResponse::kNumActions:
      if (d.num_actions() < 1 || d.num_actions() > kMaxActions) {
        return absl::InvalidArgumentError(absl::StrCat(
            "num_actions = ", d.num_actions(), " is out of range: allowed 1..", kMaxActions));
      }
      spec.action_space = {d.num_actions()};
      action_count = d.num_actions();
      break;
    case xrl::v1::DescribeEnvResponse::kActionBox: {
      absl::StatusOr<envs::BoxSpace> box =
          BoxFromProto(d.action_box(), "action_box", kMaxActionDim, /*finite=*/true);
      if (!box.ok()) return box.status();
      spec.action_box = *std::move(box);
      action_count = spec.action_box.dim();
      break;
    }
    case xrl::v1::DescribeEnvResponse::ACTION_SPACE_NOT_SET:
      return absl::InvalidArgumentError("action_space: neither num_actions nor action_box is set");
  }
  if (d.observation_names_size() != spec.obs_dim()) {
    return absl::InvalidArgumentError(
        absl::StrCat("observation_names: ", d.observation_names_size(), " names for ",
                     spec.obs_dim(), " components"));
  }
  if (d.action_names_size() != action_count) {
    return absl::InvalidArgumentError(absl::StrCat("action_names: ", d.action_names_size(),
                                                   " names for ", action_count, " actions"));
  }
  spec.observation_names.assign(d.observation_names().begin(), d.observation_names().end());
  spec.action_names.assign(d.action_names().begin(), d.action_names().end());
  if (d.max_episode_steps() < 1 || d.max_episode_steps() > kMaxEpisodeSteps) {
    return absl::InvalidArgumentError(absl::StrCat("max_episode_steps = ", d.max_episode_steps(),
                                                   " is out of range: allowed 1..",
                                                   kMaxEpisodeSteps));
  }
  spec.max_episode_steps = d.max_episode_steps();
  spec.has_reward_threshold = d.has_reward_threshold();
  spec.reward_threshold = d.has_reward_threshold() ? d.reward_threshold() : 0.0;
  if (d.has_max_step_reward()) spec.max_step_reward = d.max_step_reward();
  out.can_snapshot = d.capabilities().snapshot();
  out.serialized = d.SerializeAsString();
  return out;
}

}  // namespace

absl::StatusOr<RemoteEnvDescription> ParseRemoteEnvDescription(const std::string& env_id,
                                                               const std::string& serialized) {
  xrl::v1::DescribeEnvResponse d;
  if (!d.ParseFromString(serialized)) {
    return absl::DataLossError(absl::StrCat("stored description of ", env_id, " is damaged"));
  }
  return FromProto(env_id, d);
}

absl::StatusOr<RemoteEnvDescription> DescribeRemoteEnv(const std::string& env_id,
                                                       const RemoteEnvTarget& where) {
  auto stub = xrl::v1::EnvProvider::NewStub(Dial(where.target));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + where.call_timeout);
  xrl::v1::DescribeEnvResponse response;
  const grpc::Status status = stub->Describe(&context, {}, &response);
  if (!status.ok()) {
    return absl::UnavailableError(absl::StrCat("environment ", env_id, " at ", where.target,
                                               ": Describe failed: ", status.error_message()));
  }
  absl::StatusOr<RemoteEnvDescription> d = FromProto(env_id, response);
  if (!d.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("environment ", env_id, " at ", where.target,
                     " describes itself badly: ", d.status().message()));
  }
  return d;
}

// The stream and a watchdog thread that cancels it when a call outlives its deadline. The
// watchdog sleeps without a deadline while no call is under way (an idle batch costs nothing).
struct RemoteBatchEnv::Stream {
  using ReaderWriter =
      grpc::ClientReaderWriter<xrl::v1::EnvBatchRequest, xrl::v1::EnvBatchResponse>;

  std::shared_ptr<grpc::Channel> channel;
  std::unique_ptr<xrl::v1::EnvProvider::Stub> stub;
  grpc::ClientContext context;
  std::unique_ptr<ReaderWriter> rw;
  xrl::v1::EnvBatchRequest request;
  xrl::v1::EnvBatchResponse response;
  bool finished = false;

  std::mutex mu;
  std::condition_variable cv;
  std::optional<std::chrono::steady_clock::time_point> deadline;  // guarded by mu
  bool stop = false;                                              // guarded by mu
  bool timed_out = false;                                         // guarded by mu
  std::thread watchdog;

  void Watch() {
    std::unique_lock<std::mutex> lock(mu);
    while (!stop) {
      if (!deadline.has_value()) {
        cv.wait(lock);
      } else if (std::chrono::steady_clock::now() >= *deadline) {
        timed_out = true;
        deadline.reset();
        context.TryCancel();
      } else {
        cv.wait_until(lock, *deadline);
      }
    }
  }

  ~Stream() {
    {
      std::lock_guard<std::mutex> lock(mu);
      stop = true;
    }
    cv.notify_all();
    if (watchdog.joinable()) watchdog.join();
    if (rw != nullptr && !finished) {
      context.TryCancel();
      rw->Finish();
    }
  }
};

absl::StatusOr<std::unique_ptr<RemoteBatchEnv>> RemoteBatchEnv::Open(const envs::EnvSpec& spec,
                                                                     const RemoteEnvTarget& where,
                                                                     int num_envs) {
  auto stream = std::make_unique<Stream>();
  stream->channel = Dial(where.target);
  if (!stream->channel->WaitForConnected(std::chrono::system_clock::now() + where.call_timeout)) {
    return absl::UnavailableError(absl::StrCat(Where(spec, where), ": cannot connect within ",
                                               where.call_timeout.count(), " ms"));
  }
  stream->stub = xrl::v1::EnvProvider::NewStub(stream->channel);
  stream->rw = stream->stub->Step(&stream->context);
  stream->watchdog = std::thread([s = stream.get()] { s->Watch(); });
  return std::unique_ptr<RemoteBatchEnv>(
      new RemoteBatchEnv(spec, where, num_envs, std::move(stream)));
}

RemoteBatchEnv::RemoteBatchEnv(const envs::EnvSpec& spec, const RemoteEnvTarget& where,
                               int num_envs, std::unique_ptr<Stream> stream)
    : spec_(&spec),
      where_(where),
      num_envs_(num_envs),
      stream_(std::move(stream)),
      elapsed_(num_envs, 0) {}

RemoteBatchEnv::~RemoteBatchEnv() = default;

absl::Status RemoteBatchEnv::Fail(absl::Status status) {
  if (status_.ok()) status_ = std::move(status);
  return status_;
}

absl::Status RemoteBatchEnv::Call(const char* call) {
  Stream& s = *stream_;
  {
    std::lock_guard<std::mutex> lock(s.mu);
    s.deadline = std::chrono::steady_clock::now() + where_.call_timeout;
  }
  s.cv.notify_all();
  const bool ok = s.rw->Write(s.request) && s.rw->Read(&s.response);
  bool timed_out = false;
  {
    std::lock_guard<std::mutex> lock(s.mu);
    s.deadline.reset();
    timed_out = s.timed_out;
  }
  if (!ok) {
    const grpc::Status status = s.rw->Finish();
    s.finished = true;
    if (timed_out) {
      return Fail(absl::UnavailableError(absl::StrCat(Where(*spec_, where_), ": no answer to ",
                                                      call, " within ", where_.call_timeout.count(),
                                                      " ms (--env-call-timeout)")));
    }
    const absl::StatusCode code = status.ok() ? absl::StatusCode::kUnavailable
                                              : static_cast<absl::StatusCode>(status.error_code());
    return Fail(absl::Status(
        code, absl::StrCat(Where(*spec_, where_), ": ", call,
                           " failed: ", status.ok() ? "stream ended" : status.error_message())));
  }
  if (s.response.has_failure()) {
    const xrl::v1::EnvFailure& f = s.response.failure();
    return Fail(absl::FailedPreconditionError(absl::StrCat(
        Where(*spec_, where_), " raised in ", f.call().empty() ? call : f.call(), ": ", f.message(),
        f.location().empty() ? "" : absl::StrCat(" (", f.location(), ")"))));
  }
  return absl::OkStatus();
}

absl::Status RemoteBatchEnv::Reset(std::span<const int> indices,
                                   std::span<const std::optional<uint64_t>> seeds,
                                   std::span<float> obs) {
  if (!status_.ok()) return status_;
  const int count = indices.empty() ? num_envs_ : static_cast<int>(indices.size());
  assert(static_cast<int>(seeds.size()) == count);
  xrl::v1::ResetBatch* reset = stream_->request.mutable_reset();
  reset->Clear();
  if (!opened_) reset->set_num_envs(num_envs_);
  for (int i : indices) reset->add_indices(i);
  for (const std::optional<uint64_t>& seed : seeds) {
    reset->add_seeds(seed.value_or(0));
    reset->add_seeded(seed.has_value());
  }
  if (absl::Status st = Call("reset"); !st.ok()) return st;
  opened_ = true;
  const int d = spec_->obs_dim();
  const auto& got = stream_->response.observations();
  if (got.size() != count * d) {
    return Fail(absl::InvalidArgumentError(absl::StrCat(Where(*spec_, where_), ": reset answered ",
                                                        got.size(), " observation values, ", count,
                                                        " x ", d, " expected")));
  }
  for (int k = 0; k < count; ++k) {
    const int i = indices.empty() ? k : indices[k];
    for (int j = 0; j < d; ++j) {
      const float v = got[k * d + j];
      if (!std::isfinite(v)) {
        return Fail(absl::InvalidArgumentError(
            absl::StrCat(Where(*spec_, where_), ": reset observation ", spec_->observation_names[j],
                         " of sub-environment ", i, " is ", v)));
      }
      obs[static_cast<size_t>(i) * d + j] = v;
    }
    elapsed_[i] = 0;
  }
  return absl::OkStatus();
}

absl::Status RemoteBatchEnv::Step(std::span<const int> actions, std::span<float> obs,
                                  std::span<envs::StepResult> results) {
  if (!status_.ok()) return status_;
  xrl::v1::StepBatch* step = stream_->request.mutable_step();
  step->clear_continuous_actions();
  step->clear_actions();  // keeps its capacity: no allocation once grown
  for (int a : actions) step->add_actions(a);
  if (absl::Status st = Call("step"); !st.ok()) return st;
  return TakeStep(obs, results);
}

absl::Status RemoteBatchEnv::Step(std::span<const float> actions, std::span<float> obs,
                                  std::span<envs::StepResult> results) {
  if (!status_.ok()) return status_;
  xrl::v1::StepBatch* step = stream_->request.mutable_step();
  step->clear_actions();
  step->clear_continuous_actions();
  for (float a : actions) step->add_continuous_actions(a);
  if (absl::Status st = Call("step"); !st.ok()) return st;
  return TakeStep(obs, results);
}

absl::Status RemoteBatchEnv::TakeStep(std::span<float> obs, std::span<envs::StepResult> results) {
  const xrl::v1::EnvBatchResponse& r = stream_->response;
  const int n = num_envs_;
  const int d = spec_->obs_dim();
  if (r.observations_size() != n * d || r.rewards_size() != n || r.terminated_size() != n ||
      r.truncated_size() != n) {
    return Fail(absl::InvalidArgumentError(absl::StrCat(
        Where(*spec_, where_), ": step answered ", r.observations_size(), " observation values, ",
        r.rewards_size(), " rewards, ", r.terminated_size(), " terminated and ", r.truncated_size(),
        " truncated flags for ", n, " sub-environments of ", d, " observation values")));
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < d; ++j) {
      const float v = r.observations(i * d + j);
      if (!std::isfinite(v)) {
        return Fail(absl::InvalidArgumentError(
            absl::StrCat(Where(*spec_, where_), ": step observation ", spec_->observation_names[j],
                         " of sub-environment ", i, " is ", v)));
      }
      obs[static_cast<size_t>(i) * d + j] = v;
    }
    if (!std::isfinite(r.rewards(i))) {
      return Fail(absl::InvalidArgumentError(absl::StrCat(
          Where(*spec_, where_), ": reward of sub-environment ", i, " is ", r.rewards(i))));
    }
    ++elapsed_[i];
    results[i].reward = r.rewards(i);
    results[i].terminated = r.terminated(i);
    results[i].truncated = r.truncated(i) || elapsed_[i] >= spec_->max_episode_steps;
  }
  return absl::OkStatus();
}

RemoteEnv::RemoteEnv(const envs::EnvSpec& spec, std::unique_ptr<RemoteBatchEnv> batch)
    : envs::Env(spec), batch_(std::move(batch)), obs_(spec.obs_dim(), 0.f) {
  if (batch_ == nullptr) {
    status_ = absl::FailedPreconditionError(absl::StrCat(
        "environment ", spec.id,
        " is served by another process and cannot be copied (VIPER's look-ahead, counterfactual "
        "rollouts): xrld does not use the provider's snapshot capability yet"));
  }
}

std::unique_ptr<envs::Env> RemoteEnv::Clone() const {
  return std::make_unique<RemoteEnv>(spec(), nullptr);
}

envs::StepResult RemoteEnv::Finish(absl::Status status) {
  if (status.ok()) return result_[0];
  if (status_.ok()) status_ = std::move(status);
  return {0.0, true, false};
}

void RemoteEnv::ResetDynamics(std::optional<uint64_t> seed) {
  if (!status_.ok()) return;
  const std::optional<uint64_t> seeds[1] = {seed};
  if (absl::Status s = batch_->Reset({}, seeds, obs_); !s.ok()) status_ = std::move(s);
}

envs::StepResult RemoteEnv::StepDynamics(int action, bool /*already_terminated*/) {
  if (!status_.ok()) return {0.0, true, false};
  const int actions[1] = {action};
  return Finish(batch_->Step(actions, obs_, result_));
}

envs::StepResult RemoteEnv::StepContinuousDynamics(std::span<const float> action) {
  if (!status_.ok()) return {0.0, true, false};
  return Finish(batch_->Step(action, obs_, result_));
}

void RemoteEnv::WriteObservation(std::span<float> obs) const {
  std::copy(obs_.begin(), obs_.end(), obs.begin());
}

envs::EnvEntry RemoteEnvEntry(RemoteEnvDescription description, RemoteEnvTarget where) {
  envs::EnvEntry entry;
  entry.spec = std::move(description.spec);
  entry.source = absl::StrCat("remote ", where.target);
  entry.make_env =
      [where](const envs::EnvSpec& spec) -> absl::StatusOr<std::unique_ptr<envs::Env>> {
    absl::StatusOr<std::unique_ptr<RemoteBatchEnv>> batch = RemoteBatchEnv::Open(spec, where, 1);
    if (!batch.ok()) return batch.status();
    return std::make_unique<RemoteEnv>(spec, *std::move(batch));
  };
  entry.make_batch = [where](const envs::EnvSpec& spec,
                             int n) -> absl::StatusOr<std::unique_ptr<envs::BatchEnv>> {
    absl::StatusOr<std::unique_ptr<RemoteBatchEnv>> batch = RemoteBatchEnv::Open(spec, where, n);
    if (!batch.ok()) return batch.status();
    return std::unique_ptr<envs::BatchEnv>(*std::move(batch));
  };
  return entry;
}

}  // namespace xrl::server
