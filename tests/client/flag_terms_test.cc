#include "client/flag_terms.h"

#include <gtest/gtest.h>

#include <string>

namespace xrl::client {
namespace {

v1::JobSpec Distill() {
  v1::JobSpec spec;
  spec.mutable_distill()->set_dataset("j1");
  return spec;
}

v1::JobSpec Pipeline() {
  v1::JobSpec spec;
  spec.mutable_pipeline()->add_env_ids("Pendulum-v1");
  return spec;
}

TEST(FlagTermsTest, DistillFieldsAndEnumsBecomeFlags) {
  EXPECT_EQ(InFlagTerms("distill.tree: only for a STUDENT_TREE student", Distill()),
            "--options tree: only for a --student tree student");
  EXPECT_EQ(InFlagTerms("distill.tree.max_depth = 99 is out of range: allowed 1..32", Distill()),
            "--max-depth = 99 is out of range: allowed 1..32");
  EXPECT_EQ(InFlagTerms("distill.dagger.q_estimator: use Q_ESTIMATOR_ROLLOUT", Distill()),
            "--q-estimator: use --q-estimator rollout");
}

TEST(FlagTermsTest, PipelineSpeaksOfItsFlags) {
  EXPECT_EQ(InFlagTerms("pipeline.methods: METHOD_TUNE does not apply to Pendulum-v1 in "
                        "pipeline.env_ids.",
                        Pipeline()),
            "--methods: --methods tune does not apply to Pendulum-v1 in --env.");
  EXPECT_EQ(InFlagTerms("pipeline.tune.budget = 0 is out of range", Pipeline()),
            "--tune-budget = 0 is out of range");
}

TEST(FlagTermsTest, WholePathsOnlyAndUnknownTextUnchanged) {
  EXPECT_EQ(InFlagTerms("pipeline.steps_x: odd", Pipeline()), "pipeline.steps_x: odd");
  EXPECT_EQ(InFlagTerms("xpipeline.steps: odd", Pipeline()), "xpipeline.steps: odd");
  EXPECT_EQ(InFlagTerms("nothing to see", Distill()), "nothing to see");
  v1::JobSpec train;
  train.mutable_train()->set_env_id("CartPole-v1");
  EXPECT_EQ(InFlagTerms("train.config.n_steps = 0 is out of range", train),
            "--config key n_steps = 0 is out of range");
  EXPECT_EQ(InFlagTerms(absl::InvalidArgumentError("train.env_id: unknown"), train).message(),
            "--env: unknown");
  EXPECT_TRUE(InFlagTerms(absl::OkStatus(), train).ok());
}

}  // namespace
}  // namespace xrl::client
