// Train jobs (server/jobs/train.cc): the preset filled in, field errors, cancellation, the
// Gaussian preset of continuous-action environments.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>

#include "core/rl/ppo_config.h"
#include "server/proto_convert.h"
#include "tests/server/jobs/job_kinds_fixture.h"

namespace xrl::server {
namespace {

using testing::ExpectRefused;
using ::testing::HasSubstr;
using TrainJobTest = testing::JobKindsTest;
using testing::AwaitDone;
using testing::AwaitTrue;
using testing::ProtoEquals;
using testing::TrainSpec;

TEST_F(TrainJobTest, TrainFillsTheCompleteConfiguration) {
  const ValidatedSpec v = Valid(TrainSpec(3));
  EXPECT_TRUE(v.refs.empty());
  const v1::TrainSpec& train = v.spec.train();
  EXPECT_EQ(train.env_id(), "CartPole-v1");
  EXPECT_EQ(train.seed(), 3u);
  EXPECT_EQ(train.timesteps(), 100000);  // the preset's
  EXPECT_TRUE(ProtoEquals(train.config(), ToProto(*rl::PpoPreset("CartPole-v1"))));

  v1::JobSpec spec = TrainSpec(4, 0, "MountainCar-v0");
  spec.mutable_train()->mutable_config()->set_n_steps(16);
  spec.mutable_train()->mutable_config()->set_gamma(0.95);
  const v1::TrainSpec car = Valid(spec).spec.train();
  EXPECT_EQ(car.timesteps(), 1000000);
  rl::PpoConfig expected = *rl::PpoPreset("MountainCar-v0");
  expected.n_steps = 16;
  expected.gamma = 0.95;
  EXPECT_TRUE(ProtoEquals(car.config(), ToProto(expected)));
  EXPECT_EQ(Valid(TrainSpec(4, 777)).spec.train().timesteps(), 777);
}

TEST_F(TrainJobTest, TrainErrorsNameTheField) {
  ExpectRefused(Refusal(TrainSpec(1, 0, "")), absl::StatusCode::kInvalidArgument,
                {"train.env_id", "required"});
  ExpectRefused(Refusal(TrainSpec(1, 0, "Pong-v5")), absl::StatusCode::kInvalidArgument,
                {"train.env_id", "Pong-v5"});
  v1::JobSpec spec = TrainSpec(1);
  spec.mutable_train()->set_timesteps(0);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"train", "timesteps"});
  spec = TrainSpec(1);
  spec.mutable_train()->mutable_config()->set_gamma(2.0);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"train", "gamma", "(0, 1]"});
  spec = TrainSpec(1);
  spec.mutable_train()->mutable_config()->set_batch_size(100000);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"train", "batch_size"});
  spec = TrainSpec(1);
  spec.mutable_train()->mutable_config()->set_activation("sigmoid");
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"train", "activation"});
  spec = TrainSpec(1);
  spec.mutable_train()->mutable_config()->add_hidden(0);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"train", "hidden"});
}

// The field a message names is the proto field's path, as the submitted spec spells it.
TEST_F(TrainJobTest, TrainOptionErrorsNameTheProtoFieldPath) {
  v1::JobSpec spec = TrainSpec(1);
  spec.mutable_train()->set_timesteps(0);
  EXPECT_THAT(std::string(Refusal(spec).message()), HasSubstr("train.timesteps"));
  spec = TrainSpec(1);
  spec.mutable_train()->mutable_config()->set_gamma(2.0);
  EXPECT_THAT(std::string(Refusal(spec).message()), HasSubstr("train.config.gamma"));
}

TEST_F(TrainJobTest, ARunningTrainingStopsWhenCancelled) {
  const absl::StatusOr<JobRecord> job = manager().Submit(TrainSpec(5, 100000000));
  ASSERT_TRUE(job.ok()) << job.status();
  ASSERT_TRUE(AwaitTrue([&] { return manager().Get(job->id)->progress > 0.0; }));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(manager().Cancel(job->id).ok());
  const JobRecord done = AwaitDone(manager(), job->id);
  EXPECT_EQ(done.state, v1::CANCELLED);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
  EXPECT_FALSE(artifacts_->ReadBytes(job->id).ok());  // no artifact for a cancelled job
}

TEST_F(TrainJobTest, TrainOfAContinuousEnvironmentFillsTheGaussianPreset) {
  const ValidatedSpec v = Valid(TrainSpec(3, 0, "Pendulum-v1"));
  const v1::TrainSpec& train = v.spec.train();
  EXPECT_EQ(train.timesteps(), 100000);
  const v1::PpoOverrides& c = train.config();
  EXPECT_EQ(c.num_envs(), 4);
  EXPECT_EQ(c.n_steps(), 1024);
  EXPECT_EQ(c.gamma(), 0.9);
  ASSERT_TRUE(c.has_use_sde());
  EXPECT_TRUE(c.use_sde());
  EXPECT_EQ(c.sde_sample_freq(), 4);
  EXPECT_EQ(c.log_std_init(), 0.0);
  EXPECT_TRUE(c.ortho_init());
  const ValidatedSpec car = Valid(TrainSpec(3, 0, "MountainCarContinuous-v0"));
  EXPECT_EQ(car.spec.train().config().log_std_init(), -3.29);
  EXPECT_FALSE(car.spec.train().config().ortho_init());
  EXPECT_EQ(car.spec.train().config().eval_interval(), 1000);
  // The discrete path stores no Gaussian field.
  const ValidatedSpec discrete_spec = Valid(TrainSpec(3));
  const v1::PpoOverrides& discrete = discrete_spec.spec.train().config();
  EXPECT_FALSE(discrete.has_use_sde() || discrete.has_log_std_init() ||
               discrete.has_sde_sample_freq() || discrete.has_ortho_init());
}

TEST_F(TrainJobTest, GaussianFieldsAreCheckedAndRefusedForDiscreteEnvironments) {
  v1::JobSpec sde_for_discrete = TrainSpec(1);
  sde_for_discrete.mutable_train()->mutable_config()->set_use_sde(true);
  ExpectRefused(Refusal(sde_for_discrete), absl::StatusCode::kInvalidArgument,
                {"train.config.use_sde", "continuous-action", "CartPole-v1"});
  v1::JobSpec bad_freq = TrainSpec(1, 0, "Pendulum-v1");
  bad_freq.mutable_train()->mutable_config()->set_sde_sample_freq(0);
  ExpectRefused(Refusal(bad_freq), absl::StatusCode::kInvalidArgument,
                {"train.config.sde_sample_freq = 0", "-1 or 1..1000000"});
  v1::JobSpec bad_std = TrainSpec(1, 0, "MountainCarContinuous-v0");
  bad_std.mutable_train()->mutable_config()->set_log_std_init(5.0);
  ExpectRefused(Refusal(bad_std), absl::StatusCode::kInvalidArgument,
                {"train.config.log_std_init = 5", "[-20, 2]"});
}

}  // namespace
}  // namespace xrl::server
