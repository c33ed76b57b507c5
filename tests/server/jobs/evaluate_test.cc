// Evaluate jobs (server/jobs/evaluate.cc): defaults, the policy reference (and its teacher's),
// option ranges.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/server/jobs/job_kinds_fixture.h"

namespace xrl::server {
namespace {

using testing::ExpectRefused;
using ::testing::HasSubstr;
using EvaluateJobTest = testing::JobKindsTest;

TEST_F(EvaluateJobTest, EvaluateFillsItsDefaults) {
  AddReferences();
  const ValidatedSpec teacher = Valid(Evaluate(teacher_.id));
  const v1::EvaluateSpec& e = teacher.spec.evaluate();
  EXPECT_EQ(e.policy(), teacher_.id);
  EXPECT_EQ(e.episodes(), 100);
  EXPECT_EQ(e.seed(), 10000u);
  EXPECT_EQ(e.env_id(), "CartPole-v1");
  EXPECT_EQ(e.teacher(), "");
  EXPECT_EQ(teacher.refs, (std::vector<std::string>{teacher_.id}));

  // A distilled student is measured against its teacher, which it then refers to as well.
  const JobRecord student = AddSucceeded(Distill(dataset_.id, v1::STUDENT_TREE));
  const ValidatedSpec s = Valid(Evaluate(student.id, 3));
  EXPECT_EQ(s.spec.evaluate().episodes(), 3);
  EXPECT_EQ(s.spec.evaluate().teacher(), teacher_.id);
  EXPECT_EQ(s.spec.evaluate().env_id(), "CartPole-v1");
  EXPECT_THAT(s.refs, ::testing::UnorderedElementsAre(student.id, teacher_.id));
  // One distilled from an upload has no teacher.
  const JobRecord uploaded = AddSucceeded(Distill(upload_.id, v1::STUDENT_LOGREG));
  const v1::EvaluateSpec u = Valid(Evaluate(uploaded.id)).spec.evaluate();
  EXPECT_EQ(u.teacher(), "");
  EXPECT_EQ(u.env_id(), "Acrobot-v1");
}

TEST_F(EvaluateJobTest, ThePolicyReferenceIsCheckedWithTheFieldNamed) {
  AddReferences();
  ExpectRefused(Refusal(Evaluate("")), absl::StatusCode::kInvalidArgument, {"evaluate.policy"});
  ExpectRefused(Refusal(Evaluate(dataset_.id)), absl::StatusCode::kInvalidArgument,
                {"evaluate.policy", "train or import or distill"});
}

TEST_F(EvaluateJobTest, EvaluateOptionRangesNameTheProtoFieldPath) {
  AddReferences();
  v1::JobSpec spec = Evaluate(teacher_.id);
  spec.mutable_evaluate()->set_episodes(0);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument,
                {"evaluate", "episodes", "1..100000"});
  spec = Evaluate(teacher_.id);
  spec.mutable_evaluate()->set_episodes(0);
  EXPECT_THAT(std::string(Refusal(spec).message()), HasSubstr("evaluate.episodes"));
}

}  // namespace
}  // namespace xrl::server
