#include "server/remote_env.h"

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/envs/registry.h"
#include "core/envs/vector_env.h"
#include "xrl/v1/env_provider.grpc.pb.h"

namespace xrl::server {
namespace {

enum class Mode { kGood, kSleep, kWrongShape, kNaN, kRaise };

// An EnvProvider in this process that serves the built-in CartPole-v1 under `id`, misbehaving as
// `mode` says from the first step on.
class FakeProvider final : public v1::EnvProvider::Service {
 public:
  FakeProvider(std::string id, Mode mode) : id_(std::move(id)), mode_(mode) {}

  grpc::Status Describe(grpc::ServerContext*, const v1::DescribeEnvRequest*,
                        v1::DescribeEnvResponse* d) override {
    const envs::EnvSpec& spec = *envs::FindEnv("CartPole-v1").value();
    d->set_id(id_);
    for (float v : spec.observation_space.low) d->mutable_observation_space()->add_low(v);
    for (float v : spec.observation_space.high) d->mutable_observation_space()->add_high(v);
    for (const std::string& n : spec.observation_names) d->add_observation_names(n);
    d->set_num_actions(2);
    for (const std::string& n : spec.action_names) d->add_action_names(n);
    d->set_max_episode_steps(spec.max_episode_steps);
    d->set_reward_threshold(spec.reward_threshold);
    return grpc::Status::OK;
  }

  grpc::Status Step(
      grpc::ServerContext* context,
      grpc::ServerReaderWriter<v1::EnvBatchResponse, v1::EnvBatchRequest>* stream) override {
    std::vector<std::unique_ptr<envs::Env>> envs;
    v1::EnvBatchRequest req;
    while (stream->Read(&req)) {
      v1::EnvBatchResponse resp;
      std::vector<float> obs(4);
      if (req.has_reset()) {
        const v1::ResetBatch& r = req.reset();
        if (envs.empty()) {
          for (int i = 0; i < r.num_envs(); ++i) envs.push_back(*envs::MakeEnv("CartPole-v1"));
        }
        const int count = r.indices_size() == 0 ? static_cast<int>(envs.size()) : r.indices_size();
        for (int k = 0; k < count; ++k) {
          const int i = r.indices_size() == 0 ? k : r.indices(k);
          envs[i]->Reset(r.seeded(k) ? std::optional<uint64_t>(r.seeds(k)) : std::nullopt, obs);
          for (float v : obs) resp.add_observations(v);
        }
      } else {
        if (mode_ == Mode::kSleep) {
          while (!context->IsCancelled()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
          return grpc::Status::CANCELLED;
        }
        if (mode_ == Mode::kRaise) {
          resp.mutable_failure()->set_message("ValueError: pole snapped");
          resp.mutable_failure()->set_location("my_env.py:42");
          resp.mutable_failure()->set_call("step");
        }
        for (size_t i = 0; i < envs.size(); ++i) {
          // Built-in time limit off: the client applies it.
          envs[i]->set_max_episode_steps(0);
          const envs::StepResult s = envs[i]->Step(req.step().actions(i), obs);
          if (mode_ == Mode::kNaN) obs[2] = std::numeric_limits<float>::quiet_NaN();
          for (float v : obs) resp.add_observations(v);
          resp.add_rewards(s.reward);
          resp.add_terminated(s.terminated);
          resp.add_truncated(false);
        }
        if (mode_ == Mode::kWrongShape) resp.mutable_rewards()->RemoveLast();
      }
      if (!stream->Write(resp)) break;
    }
    return grpc::Status::OK;
  }

 private:
  std::string id_;
  Mode mode_;
};

class RemoteEnvTest : public ::testing::Test {
 protected:
  void Serve(const std::string& id, Mode mode) {
    provider_ = std::make_unique<FakeProvider>(id, mode);
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(provider_.get());
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    where_ = {"127.0.0.1:" + std::to_string(port), std::chrono::milliseconds(2000)};
  }
  void TearDown() override {
    if (server_ != nullptr) server_->Shutdown(std::chrono::system_clock::now());
  }

  std::unique_ptr<FakeProvider> provider_;
  std::unique_ptr<grpc::Server> server_;
  RemoteEnvTarget where_;
};

TEST_F(RemoteEnvTest, DescribeGivesTheSpecAndRefusesAnotherId) {
  Serve("Fake-v0", Mode::kGood);
  absl::StatusOr<RemoteEnvDescription> d = DescribeRemoteEnv("Fake-v0", where_);
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->spec.obs_dim(), 4);
  EXPECT_EQ(d->spec.num_actions(), 2);
  EXPECT_EQ(d->spec.max_episode_steps, 500);
  EXPECT_EQ(d->spec.observation_names[2], "Pole Angle");
  EXPECT_FALSE(d->can_snapshot);
  absl::StatusOr<RemoteEnvDescription> back = ParseRemoteEnvDescription("Fake-v0", d->serialized);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->spec.observation_names, d->spec.observation_names);
  EXPECT_EQ(DescribeRemoteEnv("Other-v0", where_).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(RemoteEnvTest, DescribeOfNoServerIsUnavailableNamingTheTarget) {
  RemoteEnvTarget nowhere{"127.0.0.1:1", std::chrono::milliseconds(500)};
  absl::Status s = DescribeRemoteEnv("Fake-v0", nowhere).status();
  EXPECT_EQ(s.code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(s.message().find("Fake-v0 at 127.0.0.1:1"), std::string::npos) << s;
}

// The same seeds and actions through a remote batch and through the built-in vector env: the
// same observations, rewards, ends and auto-resets.
TEST_F(RemoteEnvTest, BatchedVectorEnvMatchesTheBuiltin) {
  Serve("FakeCart-v0", Mode::kGood);
  absl::StatusOr<RemoteEnvDescription> d = DescribeRemoteEnv("FakeCart-v0", where_);
  ASSERT_TRUE(d.ok());
  ASSERT_TRUE(envs::EnvRegistry::Global().Add(RemoteEnvEntry(*d, where_)).ok());
  absl::StatusOr<envs::VectorEnv> remote = envs::VectorEnv::Create("FakeCart-v0", 5);
  absl::StatusOr<envs::VectorEnv> local = envs::VectorEnv::Create("CartPole-v1", 5);
  ASSERT_TRUE(remote.ok()) << remote.status();
  remote->Reset(11);
  local->Reset(11);
  std::vector<int> actions(5);
  int ends = 0;
  for (int t = 0; t < 300; ++t) {
    for (int i = 0; i < 5; ++i) actions[i] = (t * 7 + i * 3) % 5 < 2 ? 1 : 0;
    remote->Step(actions);
    local->Step(actions);
    ASSERT_TRUE(remote->status().ok()) << remote->status();
    ASSERT_TRUE(std::equal(remote->observations().begin(), remote->observations().end(),
                           local->observations().begin()));
    for (int i = 0; i < 5; ++i) {
      EXPECT_EQ(remote->result(i).reward, local->result(i).reward);
      EXPECT_EQ(remote->result(i).terminated, local->result(i).terminated);
      ends += remote->result(i).terminated;
    }
  }
  EXPECT_GT(ends, 5);  // the auto-reset path ran
  ASSERT_TRUE(envs::EnvRegistry::Global().Remove("FakeCart-v0").ok());
}

TEST_F(RemoteEnvTest, SingleEnvMatchesTheBuiltinAndTruncatesAtTheLimit) {
  Serve("FakeOne-v0", Mode::kGood);
  absl::StatusOr<RemoteEnvDescription> d = DescribeRemoteEnv("FakeOne-v0", where_);
  ASSERT_TRUE(d.ok());
  d->spec.max_episode_steps = 7;
  envs::EnvEntry entry = RemoteEnvEntry(*d, where_);
  absl::StatusOr<std::unique_ptr<envs::Env>> remote = entry.make_env(entry.spec);
  ASSERT_TRUE(remote.ok()) << remote.status();
  std::unique_ptr<envs::Env> local = *envs::MakeEnv("CartPole-v1");
  local->set_max_episode_steps(7);
  std::vector<float> a(4), b(4);
  (*remote)->Reset(3, a);
  local->Reset(3, b);
  EXPECT_EQ(a, b);
  for (int t = 0; t < 7; ++t) {
    const envs::StepResult ra = (*remote)->Step(t % 2, a);
    const envs::StepResult rb = local->Step(t % 2, b);
    EXPECT_EQ(a, b);
    EXPECT_EQ(ra.truncated, rb.truncated);
  }
  EXPECT_TRUE((*remote)->status().ok());
  EXPECT_EQ((*remote)->Clone()->status().code(), absl::StatusCode::kFailedPrecondition);
}

// Opens a batch of 2 on the fake provider in `mode`, resets it and steps once.
absl::Status StepOnce(const envs::EnvSpec& spec, const RemoteEnvTarget& where) {
  absl::StatusOr<std::unique_ptr<RemoteBatchEnv>> batch = RemoteBatchEnv::Open(spec, where, 2);
  if (!batch.ok()) return batch.status();
  std::vector<float> obs(8);
  const std::optional<uint64_t> seeds[2] = {1, 2};
  if (absl::Status s = (*batch)->Reset({}, seeds, obs); !s.ok()) return s;
  const int actions[2] = {0, 1};
  envs::StepResult results[2];
  absl::Status s = (*batch)->Step(actions, obs, results);
  // Sticky: the next call gives the same error without asking the provider.
  if (!s.ok() && (*batch)->Step(actions, obs, results) != s) {
    return absl::InternalError("not sticky");
  }
  return s;
}

TEST_F(RemoteEnvTest, AProviderPastTheDeadlineIsUnavailableInBoundedTime) {
  Serve("Slow-v0", Mode::kSleep);
  where_.call_timeout = std::chrono::milliseconds(300);
  const envs::EnvSpec spec = DescribeRemoteEnv("Slow-v0", where_)->spec;
  const auto start = std::chrono::steady_clock::now();
  absl::Status s = StepOnce(spec, where_);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(3));
  EXPECT_EQ(s.code(), absl::StatusCode::kUnavailable) << s;
  EXPECT_NE(s.message().find("no answer to step within 300 ms (--env-call-timeout)"),
            std::string::npos)
      << s;
}

TEST_F(RemoteEnvTest, BadAnswersFailNamingTheProblem) {
  Serve("Bad-v0", Mode::kWrongShape);
  envs::EnvSpec spec = DescribeRemoteEnv("Bad-v0", where_)->spec;
  absl::Status s = StepOnce(spec, where_);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("step answered 8 observation values, 1 rewards"), std::string::npos)
      << s;
  TearDown();
  Serve("Bad-v0", Mode::kNaN);
  s = StepOnce(spec, where_);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("step observation Pole Angle of sub-environment 0 is nan"),
            std::string::npos)
      << s;
  TearDown();
  Serve("Bad-v0", Mode::kRaise);
  s = StepOnce(spec, where_);
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(s.message().find("Bad-v0 at " + where_.target +
                             " raised in step: ValueError: pole snapped (my_env.py:42)"),
            std::string::npos)
      << s;
}

TEST_F(RemoteEnvTest, ADeadProviderIsUnavailable) {
  Serve("Dead-v0", Mode::kGood);
  const envs::EnvSpec spec = DescribeRemoteEnv("Dead-v0", where_)->spec;
  absl::StatusOr<std::unique_ptr<RemoteBatchEnv>> batch = RemoteBatchEnv::Open(spec, where_, 1);
  ASSERT_TRUE(batch.ok());
  std::vector<float> obs(4);
  const std::optional<uint64_t> seeds[1] = {1};
  ASSERT_TRUE((*batch)->Reset({}, seeds, obs).ok());
  server_->Shutdown(std::chrono::system_clock::now());
  server_.reset();
  const int actions[1] = {0};
  envs::StepResult results[1];
  absl::Status s = (*batch)->Step(actions, obs, results);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("Dead-v0 at " + where_.target), std::string::npos) << s;
}

}  // namespace
}  // namespace xrl::server
