// Environments served by another process over xrl.v1.EnvProvider (proto/xrl/v1/env_provider.proto):
// the description call, a batch of sub-environments over one Step stream (envs::BatchEnv), a single
// instance over a batch of one (envs::Env), and the registry entry that makes them.
#ifndef XRL_SERVER_REMOTE_ENV_H_
#define XRL_SERVER_REMOTE_ENV_H_

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/envs/batch_env.h"
#include "core/envs/env.h"
#include "core/envs/registry.h"

namespace xrl::server {

// Where an environment is served and how long xrld waits for it.
struct RemoteEnvTarget {
  // HOST:PORT of the provider (already checked against --allow-env-target).
  std::string target;
  // Each call (Describe, one reset or one step of a batch) must answer within this (xrld
  // --env-call-timeout); past it the stream is cancelled and the call fails with UNAVAILABLE.
  std::chrono::milliseconds call_timeout{10000};
};

// What Describe told about a provider.
struct RemoteEnvDescription {
  envs::EnvSpec spec;  // state_dim() 0: a remote environment's state is not visible
  bool can_snapshot = false;
  // The provider's xrl.v1.DescribeEnvResponse, serialized (what the job store keeps).
  std::string serialized;
};

// Reads back a stored `serialized` description of `env_id`, checked as DescribeRemoteEnv checks
// an answer (INVALID_ARGUMENT naming the field).
absl::StatusOr<RemoteEnvDescription> ParseRemoteEnvDescription(const std::string& env_id,
                                                               const std::string& serialized);

// Calls Describe on `where` and checks the answer: the id must equal `env_id`, spaces in range,
// names one per component. UNAVAILABLE naming the environment and the target when the provider
// does not answer in time; INVALID_ARGUMENT naming the field for a bad description.
absl::StatusOr<RemoteEnvDescription> DescribeRemoteEnv(const std::string& env_id,
                                                       const RemoteEnvTarget& where);

// A batch of sub-environments driven over one EnvProvider.Step stream, opened by Open and closed
// (cancelled) by the destructor. Request and response messages are reused: no allocation per
// step on this side once the buffers have grown. Applies the time limit of spec() itself. Not
// thread-safe (one job's worker uses it).
class RemoteBatchEnv final : public envs::BatchEnv {
 public:
  // Dials `where` and opens a stream of `num_envs` sub-environments; `spec` must outlive the
  // batch (the registry's). Nothing is reset yet.
  static absl::StatusOr<std::unique_ptr<RemoteBatchEnv>> Open(const envs::EnvSpec& spec,
                                                              const RemoteEnvTarget& where,
                                                              int num_envs);
  ~RemoteBatchEnv() override;

  const envs::EnvSpec& spec() const override { return *spec_; }
  int num_envs() const override { return num_envs_; }
  absl::Status Reset(std::span<const int> indices, std::span<const std::optional<uint64_t>> seeds,
                     std::span<float> obs) override;
  absl::Status Step(std::span<const int> actions, std::span<float> obs,
                    std::span<envs::StepResult> results) override;
  absl::Status Step(std::span<const float> actions, std::span<float> obs,
                    std::span<envs::StepResult> results) override;

  struct Stream;  // the gRPC stream and its watchdog (remote_env.cc)

 private:
  RemoteBatchEnv(const envs::EnvSpec& spec, const RemoteEnvTarget& where, int num_envs,
                 std::unique_ptr<Stream> stream);
  // Sends the prepared request and reads its answer; maps every failure to a sticky status_.
  absl::Status Call(const char* call);
  // Checks the step answer's shape and values and copies it out.
  absl::Status TakeStep(std::span<float> obs, std::span<envs::StepResult> results);
  absl::Status Fail(absl::Status status);

  const envs::EnvSpec* spec_;  // not owned
  RemoteEnvTarget where_;
  int num_envs_;
  bool opened_ = false;  // the first reset (naming num_envs) has been sent
  std::unique_ptr<Stream> stream_;
  std::vector<int> elapsed_;  // steps since each sub-environment's reset
  absl::Status status_;
};

// One sub-environment as an envs::Env (collection, evaluation, DAgger), over a batch of one.
// Failures end the episode (terminated) and stay in status(). Clone() gives an instance whose
// status() is FAILED_PRECONDITION: a remote environment's state cannot be copied (snapshots are
// not implemented yet).
class RemoteEnv final : public envs::Env {
 public:
  RemoteEnv(const envs::EnvSpec& spec, std::unique_ptr<RemoteBatchEnv> batch);
  std::unique_ptr<envs::Env> Clone() const override;
  absl::Status status() const override { return status_; }

 protected:
  void ResetDynamics(std::optional<uint64_t> seed) override;
  void DrawInitialState(random::Pcg64& /*rng*/) override {}
  envs::StepResult StepDynamics(int action, bool already_terminated) override;
  envs::StepResult StepContinuousDynamics(std::span<const float> action) override;
  void WriteObservation(std::span<float> obs) const override;
  void WriteState(std::span<double> /*state*/) const override {}
  void ReadState(std::span<const double> /*state*/) override {}

 private:
  envs::StepResult Finish(absl::Status status);

  std::shared_ptr<RemoteBatchEnv> batch_;  // null in a Clone()
  std::vector<float> obs_;
  envs::StepResult result_[1];
  absl::Status status_;
};

// The registry entry of the remote environment `description` served at `where`: single instances
// and batches open their own stream. `source` reads "remote HOST:PORT".
envs::EnvEntry RemoteEnvEntry(RemoteEnvDescription description, RemoteEnvTarget where);

}  // namespace xrl::server

#endif  // XRL_SERVER_REMOTE_ENV_H_
