// Collect jobs (server/jobs/collect.cc): defaults, the teacher reference, option ranges.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/server/jobs/job_kinds_fixture.h"

namespace xrl::server {
namespace {

using testing::ExpectRefused;
using ::testing::HasSubstr;
using CollectJobTest = testing::JobKindsTest;
using testing::TrainSpec;

TEST_F(CollectJobTest, CollectFillsItsDefaultsAndRefersToTheTeacher) {
  AddReferences();
  const ValidatedSpec v = Valid(Collect(teacher_.id));
  const v1::CollectSpec& c = v.spec.collect();
  EXPECT_EQ(c.teacher(), teacher_.id);
  EXPECT_EQ(c.steps(), 10000);
  EXPECT_EQ(c.seed(), 20000u);
  EXPECT_EQ(c.env_id(), "CartPole-v1");
  EXPECT_EQ(v.refs, (std::vector<std::string>{teacher_.id}));
  // Output-only fields of a submission are replaced.
  v1::JobSpec spec = Collect(teacher_.id, 5);
  spec.mutable_collect()->set_env_id("Acrobot-v1");
  spec.mutable_collect()->set_seed(0);
  const v1::CollectSpec given = Valid(spec).spec.collect();
  EXPECT_EQ(given.env_id(), "CartPole-v1");
  EXPECT_EQ(given.steps(), 5);
  EXPECT_TRUE(given.has_seed());
  EXPECT_EQ(given.seed(), 0u);  // a set seed is kept, even 0
}

TEST_F(CollectJobTest, TheTeacherReferenceIsCheckedWithTheFieldNamed) {
  AddReferences();
  ExpectRefused(Refusal(Collect("")), absl::StatusCode::kInvalidArgument,
                {"collect.teacher", "required"});
  ExpectRefused(Refusal(Collect("../../etc/passwd")), absl::StatusCode::kInvalidArgument,
                {"collect.teacher"});
  ExpectRefused(Refusal(Collect("j0123456789abcdef")), absl::StatusCode::kNotFound,
                {"collect.teacher"});
  ExpectRefused(Refusal(Collect(dataset_.id)), absl::StatusCode::kInvalidArgument,
                {"collect.teacher", "collect job"});
  // (Stored as RUNNING: a QUEUED one would be claimed and run.)
  const JobRecord running = Store(Valid(TrainSpec(9)), v1::RUNNING);
  ExpectRefused(Refusal(Collect(running.id)), absl::StatusCode::kFailedPrecondition,
                {"collect.teacher", "RUNNING"});
  const JobRecord failed = Store(Valid(TrainSpec(9)), v1::FAILED);
  ExpectRefused(Refusal(Collect(failed.id)), absl::StatusCode::kFailedPrecondition,
                {"collect.teacher", "FAILED"});
}

TEST_F(CollectJobTest, CollectOptionRangesNameTheProtoFieldPath) {
  AddReferences();
  ExpectRefused(Refusal(Collect(teacher_.id, -1)), absl::StatusCode::kInvalidArgument,
                {"collect", "steps", "1..10000000"});
  v1::JobSpec spec = Collect(teacher_.id, 10000001);
  ExpectRefused(Refusal(spec), absl::StatusCode::kInvalidArgument, {"collect", "steps"});
  EXPECT_THAT(std::string(Refusal(Collect(teacher_.id, -1)).message()), HasSubstr("collect.steps"));
}

}  // namespace
}  // namespace xrl::server
