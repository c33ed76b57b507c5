#include "server/admission.h"

#include <gtest/gtest.h>

#include <string>

#include "server/job.h"
#include "server/jobs/job_kinds.h"

namespace xrl::server {
namespace {

// The spec as the kind's validation fills it (admission sees only validated specs).
v1::JobSpec Validated(const JobKind& kind, const v1::JobSpec& spec) {
  const JobLookup lookup = [](const std::string& id) -> absl::StatusOr<JobRecord> {
    JobRecord r;
    r.id = id;
    r.kind = id == "j0000000000000001" ? JobKindId::kTrain : JobKindId::kCollect;
    r.state = v1::SUCCEEDED;
    r.spec.mutable_train()->set_env_id("CartPole-v1");
    r.spec.mutable_train()->mutable_config()->set_gamma(0.99);
    if (r.kind == "collect") {
      r.spec.mutable_collect()->set_env_id("CartPole-v1");
      r.spec.mutable_collect()->set_teacher("j0000000000000001");
    }
    return r;
  };
  absl::StatusOr<ValidatedSpec> v = kind.validate(spec, lookup);
  EXPECT_TRUE(v.ok()) << v.status();
  return v.ok() ? v->spec : v1::JobSpec();
}

void ExpectRefused(const absl::Status& s, absl::StatusCode code, const std::string& part) {
  EXPECT_EQ(s.code(), code) << s;
  EXPECT_NE(s.message().find(part), std::string::npos) << s;
}

TEST(Admission, ThePapersJobsAreAdmittedByDefault) {
  const AdmissionLimits limits;
  for (const char* env : {"CartPole-v1", "MountainCar-v0", "Acrobot-v1"}) {
    v1::JobSpec train;
    train.mutable_train()->set_env_id(env);
    EXPECT_TRUE(Admit(Validated(jobs::TrainKind(), train), limits).ok()) << env;
  }
  v1::JobSpec pipeline;
  for (const char* env : {"CartPole-v1", "MountainCar-v0", "Acrobot-v1"}) {
    pipeline.mutable_pipeline()->add_env_ids(env);
  }
  EXPECT_TRUE(Admit(Validated(jobs::PipelineKind(nullptr, nullptr, {}), pipeline), limits).ok());
}

// Issue 15: all of these were accepted and ran the server out of memory or time.
TEST(Admission, WorkFarBeyondTheLimitsIsRefusedNamingFieldAndFlag) {
  const AdmissionLimits limits;
  v1::JobSpec pipeline;
  pipeline.mutable_pipeline()->add_env_ids("CartPole-v1");
  pipeline.mutable_pipeline()->set_steps(10000000);
  ExpectRefused(Admit(Validated(jobs::PipelineKind(nullptr, nullptr, {}), pipeline), limits),
                absl::StatusCode::kResourceExhausted,
                "pipeline.steps: 10000000 dataset rows exceed this server's limit of 2000000 "
                "(xrld --max-dataset-rows)");
  pipeline.mutable_pipeline()->set_steps(10000);
  pipeline.mutable_pipeline()->set_episodes(100000);
  AdmissionLimits tighter;
  tighter.max_job_steps = 20000000;
  ExpectRefused(Admit(Validated(jobs::PipelineKind(nullptr, nullptr, {}), pipeline), tighter),
                absl::StatusCode::kResourceExhausted,
                "pipeline.episodes: 50000000 environment steps at most per evaluation on "
                "CartPole-v1 (100000 episodes of up to 500)");

  v1::JobSpec collect;
  collect.mutable_collect()->set_teacher("j0000000000000001");
  collect.mutable_collect()->set_steps(5000000);
  ExpectRefused(Admit(Validated(jobs::CollectKind(nullptr), collect), limits),
                absl::StatusCode::kResourceExhausted, "collect.steps: 5000000 dataset rows");

  v1::JobSpec dagger;
  v1::DistillSpec* d = dagger.mutable_distill();
  d->set_dataset("j0000000000000002");
  d->set_teacher("j0000000000000001");
  d->set_student(v1::STUDENT_TREE);
  d->set_method(v1::METHOD_DAGGER);
  d->mutable_dagger()->set_iterations(100);
  d->mutable_dagger()->set_steps_per_iteration(1000000);
  ExpectRefused(Admit(Validated(jobs::DistillKind(nullptr), dagger), limits),
                absl::StatusCode::kResourceExhausted,
                "distill.dagger.iterations x distill.dagger.steps_per_iteration: 100000000");

  v1::JobSpec train;
  train.mutable_train()->set_env_id("CartPole-v1");
  train.mutable_train()->set_timesteps(1000000000);
  ExpectRefused(Admit(Validated(jobs::TrainKind(), train), limits),
                absl::StatusCode::kResourceExhausted, "train.timesteps: 1000000000 environment");
  train.mutable_train()->clear_timesteps();
  AdmissionLimits small;
  small.max_rollout_bytes = 1000;
  ExpectRefused(Admit(Validated(jobs::TrainKind(), train), small),
                absl::StatusCode::kResourceExhausted, "xrld --max-rollout-bytes");
}

// Issue 25 item 4: admitted by estimate 100x the time of anything else; the compute of one
// training job is now bounded, the refusal naming --max-train-flops.
TEST(Admission, TrainingComputeIsBoundedNamingTheFlag) {
  v1::JobSpec train;
  train.mutable_train()->set_env_id("CartPole-v1");
  train.mutable_train()->set_timesteps(10000000);
  v1::PpoOverrides* c = train.mutable_train()->mutable_config();
  for (int i = 0; i < 4; ++i) c->add_hidden(1024);
  c->set_n_epochs(1000);
  c->set_batch_size(1);
  const v1::JobSpec probe = Validated(jobs::TrainKind(), train);
  EXPECT_GT(EstimateTrainCost(probe.train()).flops, int64_t{100'000'000'000'000'000});
  ExpectRefused(Admit(probe, {}), absl::StatusCode::kResourceExhausted,
                "floating-point operations exceed this server's limit of 1000000000000000 (xrld "
                "--max-train-flops)");
  // The presets are far inside it, and the estimate grows with every factor.
  for (const char* env : {"CartPole-v1", "MountainCar-v0", "Acrobot-v1"}) {
    v1::JobSpec preset;
    preset.mutable_train()->set_env_id(env);
    const TrainCost cost = EstimateTrainCost(Validated(jobs::TrainKind(), preset).train());
    EXPECT_LT(cost.flops, int64_t{1'000'000'000'000}) << env;
    EXPECT_GT(cost.flops, int64_t{1'000'000'000}) << env;
  }
  AdmissionLimits tight;
  tight.max_train_flops = 1000;
  v1::JobSpec preset;
  preset.mutable_train()->set_env_id("CartPole-v1");
  ExpectRefused(Admit(Validated(jobs::TrainKind(), preset), tight),
                absl::StatusCode::kResourceExhausted, "--max-train-flops");
}

TEST(Admission, FewerTimestepsThanOneRolloutIsInvalid) {
  v1::JobSpec train;
  train.mutable_train()->set_env_id("CartPole-v1");
  train.mutable_train()->set_timesteps(1);
  const v1::JobSpec v = Validated(jobs::TrainKind(), train);
  const int64_t rollout = int64_t{v.train().config().num_envs()} * v.train().config().n_steps();
  ExpectRefused(Admit(v, {}), absl::StatusCode::kInvalidArgument,
                "train.timesteps: 1 is less than one rollout");
  train.mutable_train()->set_timesteps(rollout);
  EXPECT_TRUE(Admit(Validated(jobs::TrainKind(), train), {}).ok());
}

TEST(Admission, LimitsValidate) {
  AdmissionLimits l;
  EXPECT_TRUE(l.Validate().ok());
  l.max_dataset_rows = 0;
  ExpectRefused(l.Validate(), absl::StatusCode::kInvalidArgument, "--max-dataset-rows");
  l = AdmissionLimits();
  l.max_train_flops = 0;
  ExpectRefused(l.Validate(), absl::StatusCode::kInvalidArgument, "--max-train-flops");
}

}  // namespace
}  // namespace xrl::server
