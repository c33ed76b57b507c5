// ChildJobs (server/jobs/child_jobs.h) on a real manager with fake kinds: each role submitted
// once, a matching child reused after a restart, a failed child an error naming its role,
// unfinished children cancelled.
#include "server/jobs/child_jobs.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/server/job_test_fixture.h"

namespace xrl::server {
namespace {

using testing::AwaitDone;
using testing::AwaitTrue;
using testing::FakeKind;
using testing::Gate;
using ::testing::HasSubstr;
using testing::TrainSpec;

class ChildJobsTest : public testing::JobTest {
 protected:
  void SetUp() override {
    testing::JobTest::SetUp();
    StartManager([this](JobKindRegistry* kinds, JobManager*) {
      // "train" children wait for the gate, then succeed with a train result; "collect" ones fail.
      kinds->Add(FakeKind(
          "train", [this](const JobRecord&, JobContext& ctx) -> absl::StatusOr<v1::JobResult> {
            if (!gate_.Wait(ctx.cancel)) return absl::CancelledError("cancelled");
            v1::JobResult r;
            r.mutable_train()->set_timesteps(1);
            return r;
          }));
      kinds->Add(
          FakeKind("collect", [](const JobRecord&, JobContext&) -> absl::StatusOr<v1::JobResult> {
            return absl::InternalError("no teacher today");
          }));
      // The parent: done at once (its children need only its id).
      kinds->Add(
          FakeKind("evaluate", [](const JobRecord&, JobContext&) -> absl::StatusOr<v1::JobResult> {
            v1::JobResult r;
            r.mutable_evaluate();
            return r;
          }));
    }).KeepUntilTearDown();
    v1::JobSpec parent;
    parent.mutable_evaluate()->set_policy("p");
    absl::StatusOr<JobRecord> submitted = manager().Submit(parent);
    ASSERT_TRUE(submitted.ok()) << submitted.status();
    parent_ = AwaitDone(manager(), submitted->id);
  }

  int ChildrenInStore() {
    JobFilter filter;
    filter.parent = parent_.id;
    absl::StatusOr<JobPage> page = manager().List(filter);
    EXPECT_TRUE(page.ok()) << page.status();
    return page.ok() ? static_cast<int>(page->jobs.size()) : -1;
  }

  Gate gate_;
  JobRecord parent_;
};

TEST_F(ChildJobsTest, EachRoleIsSubmittedOnceAndSeenToSucceed) {
  jobs::ChildJobs children(&manager(), parent_);
  ASSERT_TRUE(children.LoadPrevious().ok());
  ASSERT_TRUE(children.Ensure("a/train/teacher", "train", TrainSpec(1)).ok());
  ASSERT_TRUE(children.Ensure("a/train/teacher", "train", TrainSpec(1)).ok());
  EXPECT_EQ(ChildrenInStore(), 1);
  EXPECT_EQ(children.Succeeded("a/train/teacher"), nullptr);
  EXPECT_EQ(children.succeeded(), 0);
  gate_.Open();
  ASSERT_TRUE(AwaitTrue([&] {
    EXPECT_TRUE(children.Refresh().ok());
    return children.Succeeded("a/train/teacher") != nullptr;
  }));
  EXPECT_EQ(children.succeeded(), 1);
  EXPECT_EQ(children.Succeeded("a/train/teacher")->parent, parent_.id);
  v1::PipelineResult listed;
  children.AddTo(listed.mutable_children());
  ASSERT_EQ(listed.children_size(), 1);
  EXPECT_EQ(listed.children(0).role(), "a/train/teacher");
  EXPECT_EQ(listed.children(0).kind(), "train");
  EXPECT_EQ(listed.children(0).state(), v1::SUCCEEDED);
}

TEST_F(ChildJobsTest, AfterARestartAMatchingChildIsReused) {
  gate_.Open();
  std::string first_id;
  {
    jobs::ChildJobs before(&manager(), parent_);
    ASSERT_TRUE(before.Ensure("a/train/teacher", "train", TrainSpec(1)).ok());
    ASSERT_TRUE(AwaitTrue([&] {
      EXPECT_TRUE(before.Refresh().ok());
      return before.Succeeded("a/train/teacher") != nullptr;
    }));
    first_id = before.Succeeded("a/train/teacher")->id;
  }
  jobs::ChildJobs after(&manager(), parent_);
  ASSERT_TRUE(after.LoadPrevious().ok());
  ASSERT_TRUE(after.Ensure("a/train/teacher", "train", TrainSpec(1)).ok());
  ASSERT_NE(after.Succeeded("a/train/teacher"), nullptr);  // known at once: no new run
  EXPECT_EQ(after.Succeeded("a/train/teacher")->id, first_id);
  EXPECT_EQ(ChildrenInStore(), 1);
  // Another spec is another child.
  ASSERT_TRUE(after.Ensure("b/train/teacher", "train", TrainSpec(2)).ok());
  EXPECT_EQ(ChildrenInStore(), 2);
}

TEST_F(ChildJobsTest, AFailedChildIsAnErrorNamingItsRole) {
  jobs::ChildJobs children(&manager(), parent_);
  v1::JobSpec collect;
  collect.mutable_collect()->set_teacher("t");
  ASSERT_TRUE(children.Ensure("a/collect", "collect", collect).ok());
  absl::Status refreshed;
  ASSERT_TRUE(AwaitTrue([&] {
    refreshed = children.Refresh();
    return !refreshed.ok();
  }));
  EXPECT_EQ(refreshed.code(), absl::StatusCode::kAborted);
  EXPECT_THAT(std::string(refreshed.message()), HasSubstr("(a/collect) FAILED"));
  EXPECT_THAT(std::string(refreshed.message()), HasSubstr("no teacher today"));
}

TEST_F(ChildJobsTest, UnfinishedChildrenAreCancelled) {
  jobs::ChildJobs children(&manager(), parent_);
  ASSERT_TRUE(children.Ensure("a/train/teacher", "train", TrainSpec(1)).ok());
  ASSERT_TRUE(children.Ensure("b/train/teacher", "train", TrainSpec(2)).ok());
  ASSERT_TRUE(children.Refresh().ok());
  children.CancelUnfinished();
  JobFilter filter;
  filter.parent = parent_.id;
  absl::StatusOr<JobPage> page = manager().List(filter);
  ASSERT_TRUE(page.ok()) << page.status();
  ASSERT_EQ(page->jobs.size(), 2u);
  for (const JobRecord& j : page->jobs) {
    EXPECT_EQ(AwaitDone(manager(), j.id).state, v1::CANCELLED) << j.id;
  }
}

}  // namespace
}  // namespace xrl::server
