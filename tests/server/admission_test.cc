#include "server/admission.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "core/data/dataset_io.h"
#include "core/envs/registry.h"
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
    if (r.kind == JobKindId::kCollect) {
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

// Issue 25: --max-artifact-bytes was checked only once the work was done.
TEST(Admission, ArtifactsBeyondTheLimitAreRefusedBeforeTheWork) {
  AdmissionLimits small;
  small.max_artifact_bytes = 1 << 20;
  v1::JobSpec collect;
  collect.mutable_collect()->set_teacher("j0000000000000001");
  collect.mutable_collect()->set_steps(10000);
  ExpectRefused(Admit(Validated(jobs::CollectKind(nullptr), collect), small),
                absl::StatusCode::kResourceExhausted,
                "collect.steps: 2" /* its bound, about 2 MB */);
  ExpectRefused(Admit(Validated(jobs::CollectKind(nullptr), collect), small),
                absl::StatusCode::kResourceExhausted,
                "bytes of dataset artifact at most (10000 rows of CartPole-v1) exceed this "
                "server's limit of 1048576 (xrld --max-artifact-bytes)");
  collect.mutable_collect()->set_steps(1000);
  EXPECT_TRUE(Admit(Validated(jobs::CollectKind(nullptr), collect), small).ok());

  v1::JobSpec pipeline;
  pipeline.mutable_pipeline()->add_env_ids("Acrobot-v1");
  ExpectRefused(Admit(Validated(jobs::PipelineKind(nullptr, nullptr, {}), pipeline), small),
                absl::StatusCode::kResourceExhausted, "rows of Acrobot-v1) exceed");

  // Networks this wide train within the memory and compute limits (one rollout) but save a
  // teacher of about 3 MB; the preset's 64-64 networks fit.
  v1::JobSpec wide;
  wide.mutable_train()->set_env_id("CartPole-v1");
  for (int i = 0; i < 2; ++i) wide.mutable_train()->mutable_config()->add_hidden(256);
  wide.mutable_train()->set_timesteps(2048);
  ExpectRefused(Admit(Validated(jobs::TrainKind(), wide), small),
                absl::StatusCode::kResourceExhausted, "train.config.hidden: ");
  ExpectRefused(Admit(Validated(jobs::TrainKind(), wide), small),
                absl::StatusCode::kResourceExhausted,
                "bytes of saved teacher at most exceed this server's limit of 1048576 (xrld "
                "--max-artifact-bytes)");
  wide.mutable_train()->mutable_config()->clear_hidden();
  EXPECT_TRUE(Admit(Validated(jobs::TrainKind(), wide), small).ok());
}

// The default limit holds --max-dataset-rows rows of every environment, as its flag says.
TEST(Admission, TheDefaultArtifactLimitHoldsTheLargestDatasetOfEveryEnvironment) {
  const AdmissionLimits limits;
  for (const char* env :
       {"CartPole-v1", "MountainCar-v0", "Acrobot-v1", "Pendulum-v1", "MountainCarContinuous-v0"}) {
    EXPECT_LE(DatasetArtifactBound(limits.max_dataset_rows, env), limits.max_artifact_bytes) << env;
  }
}

// The bounds are bounds: datasets of the longest numbers JSON can hold stay within them, and so
// does a teacher that a real train job saves.
TEST(Admission, ArtifactBoundsHoldForTheLongestNumbers) {
  constexpr int kRows = 50;
  const float kLongFloat = -1.1754942e-38f;  // prints as 23 characters
  const double kLongDouble = -2.2250738585072014e-308;
  for (const char* env : {"CartPole-v1", "Acrobot-v1"}) {
    const envs::EnvSpec& spec = **envs::FindEnv(env);
    data::Dataset d;
    d.env_id = env;
    d.obs_dim = spec.obs_dim();
    d.num_actions = spec.num_actions();
    d.obs.assign(kRows * d.obs_dim, kLongFloat);
    d.actions.assign(kRows, spec.num_actions() - 1);
    d.episode_ids.assign(kRows, std::numeric_limits<int>::max());
    d.probs.assign(kRows * d.num_actions, kLongDouble);
    d.values.assign(kRows, kLongDouble);
    const int64_t bytes = static_cast<int64_t>(data::DatasetToJson(d).dump().size());
    EXPECT_LE(bytes, DatasetArtifactBound(kRows, env)) << env;
    // Tight per row: the bound less its fixed allowance is within 10% of the worst case.
    EXPECT_GE(bytes * 1.1, DatasetArtifactBound(kRows, env) - DatasetArtifactBound(0, env)) << env;
  }
  for (const char* env : {"Pendulum-v1", "MountainCarContinuous-v0"}) {
    const envs::EnvSpec& spec = **envs::FindEnv(env);
    data::ContinuousDataset d;
    d.env_id = env;
    d.obs_dim = spec.obs_dim();
    d.action_dim = spec.action_dim();
    d.obs.assign(kRows * d.obs_dim, kLongFloat);
    d.actions.assign(kRows * d.action_dim, kLongFloat);
    d.episode_ids.assign(kRows, std::numeric_limits<int>::max());
    d.values.assign(kRows, kLongDouble);
    EXPECT_LE(static_cast<int64_t>(data::DatasetToJson(d).dump().size()),
              DatasetArtifactBound(kRows, env))
        << env;
  }

  v1::JobSpec train;
  train.mutable_train()->set_env_id("CartPole-v1");
  train.mutable_train()->mutable_config()->set_num_envs(1);
  train.mutable_train()->mutable_config()->set_n_steps(64);
  train.mutable_train()->mutable_config()->set_batch_size(64);
  train.mutable_train()->set_timesteps(64);
  JobRecord job;
  job.id = "j0000000000000009";
  job.spec = Validated(jobs::TrainKind(), train);
  util::CancelToken cancel;
  JobContext ctx{.cancel = cancel, .report = [](double, const v1::JobMetrics&) {}};
  absl::StatusOr<JobOutput> out = jobs::TrainKind().run(job, ctx);
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_TRUE(out->artifact.has_value());
  EXPECT_LE(static_cast<int64_t>(out->artifact->size()), TeacherArtifactBound(job.spec.train()));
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
