// The dashboard's curve recorder over a real manager and store, with a fake train kind that
// reports timesteps step by step and waits until the recorder has seen each report.
#include "server/http/curve_recorder.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "tests/server/job_test_fixture.h"

namespace xrl::server::http {
namespace {

using server::testing::AwaitDone;
using server::testing::AwaitTrue;
using server::testing::FakeKind;
using server::testing::TrainSpec;

class CurveRecorderTest : public server::testing::JobTest {
 protected:
  // Train jobs report `seed` points, timesteps 10, 20, ... with mean return -timesteps, each
  // once the recorder holds the one before, then succeed. The first `silent` reports come before
  // any episode has ended (episodes 0, mean return 0); each later one has ended one more.
  void StartKindsAndRecorder(int silent = 0) {
    StartManager([this, silent](JobKindRegistry* kinds, JobManager*) {
      kinds->Add(FakeKind("train", [this, silent](const JobRecord& job, JobContext& ctx) {
        const int points = static_cast<int>(job.spec.train().seed());
        for (int i = 1; i <= points; ++i) {
          v1::JobMetrics metrics;
          metrics.mutable_train()->set_timesteps(10 * i);
          if (i <= silent) {
            ctx.report(static_cast<double>(i) / points, metrics);
            // Long enough for the recorder to sample it (every millisecond).
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
            continue;
          }
          metrics.mutable_train()->set_episodes(i - silent);
          metrics.mutable_train()->set_mean_return(-10.0 * i);
          ctx.report(static_cast<double>(i) / points, metrics);
          const bool seen = AwaitTrue([&] {
            const std::vector<v1::CurvePoint> curve = recorder_->Curve(job.id);
            return !curve.empty() && curve.back().timesteps() == 10 * i;
          });
          if (!seen) break;
        }
        v1::JobResult result;
        result.mutable_train()->set_teacher(job.id);
        return absl::StatusOr<v1::JobResult>(result);
      }));
    }).KeepUntilTearDown();
    recorder_ = std::make_unique<CurveRecorder>(&manager(), std::chrono::milliseconds(1));
    recorder_->Start();
  }
  void TearDown() override {
    if (recorder_ != nullptr) recorder_->Stop();
    StopManager();
    recorder_.reset();
    server::testing::JobTest::TearDown();
  }

  std::unique_ptr<CurveRecorder> recorder_;
};

TEST_F(CurveRecorderTest, RecordsEveryReportOfARunningTrainJobAndForgetsItWhenItEnds) {
  StartKindsAndRecorder();
  absl::StatusOr<JobRecord> job = manager().Submit(TrainSpec(5));
  ASSERT_TRUE(job.ok()) << job.status();
  std::vector<v1::CurvePoint> last;
  ASSERT_TRUE(AwaitTrue([&] {
    std::vector<v1::CurvePoint> curve = recorder_->Curve(job->id);
    if (curve.size() == 5) last = curve;
    return !last.empty() || manager().Get(job->id)->done();
  }));
  ASSERT_EQ(last.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(last[i].timesteps(), 10 * (i + 1));
    EXPECT_EQ(last[i].mean_return(), -10.0 * (i + 1));
  }
  EXPECT_EQ(AwaitDone(manager(), job->id).state, v1::SUCCEEDED);
  // Finished: the job's own curve is in its result; the recorder lets go of it.
  EXPECT_TRUE(AwaitTrue([&] { return recorder_->Curve(job->id).empty(); }));
  EXPECT_TRUE(recorder_->Curve("j0123456789abcdef").empty());
}

TEST_F(CurveRecorderTest, RecordsNothingUntilTheFirstEpisodeHasEnded) {
  // Three reports before any episode ends (MountainCar's first 200 steps): their mean return of
  // 0 is no figure, and a curve starting there would draw a false line from 0.
  StartKindsAndRecorder(/*silent=*/3);
  absl::StatusOr<JobRecord> job = manager().Submit(TrainSpec(6));
  ASSERT_TRUE(job.ok()) << job.status();
  std::vector<v1::CurvePoint> seen_first;
  std::vector<v1::CurvePoint> last;
  ASSERT_TRUE(AwaitTrue([&] {
    std::vector<v1::CurvePoint> curve = recorder_->Curve(job->id);
    if (!curve.empty() && seen_first.empty()) seen_first = curve;
    if (curve.size() == 3) last = curve;
    return !last.empty() || manager().Get(job->id)->done();
  }));
  ASSERT_FALSE(seen_first.empty());
  EXPECT_EQ(seen_first.front().timesteps(), 40);
  ASSERT_EQ(last.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(last[i].timesteps(), 10 * (i + 4));
    EXPECT_EQ(last[i].mean_return(), -10.0 * (i + 4));
  }
  EXPECT_EQ(AwaitDone(manager(), job->id).state, v1::SUCCEEDED);
}

TEST_F(CurveRecorderTest, ALongCurveIsThinnedKeepingItsFirstAndLatestPoints) {
  StartKindsAndRecorder();
  const int points = static_cast<int>(CurveRecorder::kMaxPoints) + 50;
  absl::StatusOr<JobRecord> job = manager().Submit(TrainSpec(points));
  ASSERT_TRUE(job.ok()) << job.status();
  size_t most = 0;
  std::vector<v1::CurvePoint> final_curve;
  ASSERT_TRUE(AwaitTrue(
      [&] {
        std::vector<v1::CurvePoint> curve = recorder_->Curve(job->id);
        most = std::max(most, curve.size());
        if (!curve.empty() && curve.back().timesteps() == 10 * points) final_curve = curve;
        return !final_curve.empty() || manager().Get(job->id)->done();
      },
      std::chrono::seconds(120)));
  ASSERT_FALSE(final_curve.empty());
  EXPECT_LE(most, CurveRecorder::kMaxPoints);
  EXPECT_LT(final_curve.size(), static_cast<size_t>(points));
  EXPECT_EQ(final_curve.front().timesteps(), 10);
  for (size_t i = 1; i < final_curve.size(); ++i) {
    EXPECT_LT(final_curve[i - 1].timesteps(), final_curve[i].timesteps()) << i;
  }
  EXPECT_EQ(AwaitDone(manager(), job->id).state, v1::SUCCEEDED);
}

}  // namespace
}  // namespace xrl::server::http
