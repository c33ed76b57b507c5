// The /metrics exposition over a real manager and SQLite store, with fake kinds whose figures are
// known: every sample is checked against what the test put in the store or reported.
#include "server/metrics/server_metrics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "tests/server/job_test_fixture.h"

namespace xrl::server::metrics {
namespace {

using server::testing::AwaitDone;
using server::testing::AwaitTrue;
using server::testing::FakeKind;
using server::testing::Gate;
using server::testing::TrainSpec;
using ::testing::HasSubstr;
using ::testing::Not;

// The value of the sample whose name and labels read exactly `series` (e.g.
// `xrl_jobs{kind="train",state="QUEUED"}`); NaN when there is none.
double SampleValue(const std::string& text, const std::string& series) {
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(series + " ", 0) == 0) return std::stod(line.substr(series.size() + 1));
  }
  return std::nan("");
}

class ServerMetricsTest : public server::testing::JobTest {
 protected:
  // Train jobs succeed after reporting (0.5, timesteps = 1000 * seed, 250 steps/s, return 42)
  // and, for seed 99, waiting at the gate; collect jobs fail.
  void StartKinds() {
    StartManager([this](JobKindRegistry* kinds, JobManager*) {
      kinds->Add(FakeKind("train", [this](const JobRecord& job, JobContext& ctx) {
        v1::JobMetrics metrics;
        metrics.mutable_train()->set_timesteps(1000 *
                                               static_cast<int64_t>(job.spec.train().seed()));
        metrics.mutable_train()->set_steps_per_second(250);
        metrics.mutable_train()->set_mean_return(42.5);
        ctx.report(0.5, metrics);
        if (job.spec.train().seed() == 99 && !gate_.Wait(ctx.cancel)) {
          return absl::StatusOr<v1::JobResult>(absl::CancelledError("stopped"));
        }
        v1::JobResult result;
        result.mutable_train()->set_teacher(job.id);
        return absl::StatusOr<v1::JobResult>(result);
      }));
      kinds->Add(FakeKind("collect", [](const JobRecord&, JobContext&) {
        return absl::StatusOr<v1::JobResult>(absl::InternalError("no teacher"));
      }));
    }).KeepUntilTearDown();
  }
  std::string Render(ServerMetricsSources sources = {}) {
    sources.jobs = &manager();
    absl::StatusOr<std::string> text = ServerMetrics(sources).Render();
    EXPECT_TRUE(text.ok()) << text.status();
    return text.ok() ? *text : "";
  }
  JobRecord SubmitAndWait(const v1::JobSpec& spec) {
    absl::StatusOr<JobRecord> job = manager().Submit(spec);
    EXPECT_TRUE(job.ok()) << job.status();
    return job.ok() ? AwaitDone(manager(), job->id) : JobRecord{};
  }

  Gate gate_;
};

TEST_F(ServerMetricsTest, JobsAreCountedByKindAndStateFromTheStore) {
  StartKinds();
  for (uint64_t seed : {1, 2, 3}) EXPECT_EQ(SubmitAndWait(TrainSpec(seed)).state, v1::SUCCEEDED);
  v1::JobSpec collect;
  collect.mutable_collect()->set_teacher("j0123456789abcdef");
  EXPECT_EQ(SubmitAndWait(collect).state, v1::FAILED);
  // A job's final state is stored before its worker lets go of it: wait for the pool to empty.
  EXPECT_TRUE(
      AwaitTrue([&] { return SampleValue(Render(), R"(xrl_workers_busy{pool="compute"})") == 0; }));

  const std::string text = Render();
  EXPECT_EQ(SampleValue(text, R"(xrl_jobs{kind="train",state="SUCCEEDED"})"), 3);
  EXPECT_EQ(SampleValue(text, R"(xrl_jobs{kind="collect",state="FAILED"})"), 1);
  // Every kind and state has its series before its first job.
  EXPECT_EQ(SampleValue(text, R"(xrl_jobs{kind="pipeline",state="QUEUED"})"), 0);
  EXPECT_EQ(SampleValue(text, R"(xrl_jobs{kind="upload",state="SUCCEEDED"})"), 0);
  EXPECT_EQ(SampleValue(text, "xrl_queue_length"), 0);
  // Durations of the jobs that ran: three trains, one collect; all fast (under 10 s).
  EXPECT_EQ(SampleValue(text, R"(xrl_job_duration_seconds_count{kind="train"})"), 3);
  EXPECT_EQ(SampleValue(text, R"(xrl_job_duration_seconds_count{kind="collect"})"), 1);
  EXPECT_EQ(SampleValue(text, R"(xrl_job_duration_seconds_bucket{kind="train",le="10"})"), 3);
  EXPECT_EQ(SampleValue(text, R"(xrl_job_duration_seconds_bucket{kind="train",le="+Inf"})"), 3);
  EXPECT_EQ(SampleValue(text, "xrl_jobs_scan_truncated"), 0);
  EXPECT_EQ(SampleValue(text, R"(xrl_workers{pool="compute"})"), 2);
  EXPECT_EQ(SampleValue(text, R"(xrl_workers_busy{pool="compute"})"), 0);
  EXPECT_EQ(SampleValue(text, "xrl_sessions_open"), 0);
  EXPECT_GT(SampleValue(text, "process_resident_memory_bytes"), 1e6);
  // No RPC source given: no RPC series, and no file sizes (none named).
  EXPECT_THAT(text, Not(HasSubstr("xrl_rpc_handled_total")));
  EXPECT_THAT(text, Not(HasSubstr("xrl_store_size_bytes")));
}

TEST_F(ServerMetricsTest, RunningTrainJobsShowTheirLatestReport) {
  StartKinds();
  absl::StatusOr<JobRecord> job = manager().Submit(TrainSpec(99));
  ASSERT_TRUE(job.ok()) << job.status();
  ASSERT_TRUE(AwaitTrue([&] {
    absl::StatusOr<JobRecord> now = manager().Get(job->id);
    return now.ok() && now->metrics.has_train();
  }));
  const std::string text = Render();
  const std::string labels = absl::StrCat(R"({job_id=")", job->id, R"(",env="CartPole-v1"})");
  EXPECT_EQ(SampleValue(text, "xrl_train_timesteps" + labels), 99000);
  EXPECT_EQ(SampleValue(text, "xrl_train_steps_per_second" + labels), 250);
  EXPECT_EQ(SampleValue(text, "xrl_train_recent_return" + labels), 42.5);
  EXPECT_EQ(SampleValue(text, absl::StrCat(R"(xrl_job_progress_ratio{job_id=")", job->id,
                                           R"(",kind="train"})")),
            0.5);
  EXPECT_EQ(SampleValue(text, R"(xrl_jobs{kind="train",state="RUNNING"})"), 1);
  EXPECT_EQ(SampleValue(text, R"(xrl_workers_busy{pool="compute"})"), 1);
  gate_.Open();
  EXPECT_EQ(AwaitDone(manager(), job->id).state, v1::SUCCEEDED);
  // A finished job has no live series any more.
  EXPECT_THAT(Render(), Not(HasSubstr(job->id)));
}

TEST_F(ServerMetricsTest, FileSizesAreTheFilesOnDisk) {
  StartKinds();
  const std::filesystem::path dir = dir_ / "sized";
  std::filesystem::create_directory(dir);
  std::ofstream(dir / "a.json") << std::string(1000, 'x');
  std::ofstream(dir / "b.json") << std::string(234, 'y');
  std::filesystem::create_directory(dir / "not-counted");
  std::ofstream(dir / "not-counted" / "c.json") << std::string(5000, 'z');
  ServerMetricsSources sources;
  sources.jobs_db = DbPath();
  sources.artifact_dir = dir.string();
  const std::string text = Render(sources);
  EXPECT_EQ(SampleValue(text, "xrl_artifacts_size_bytes"), 1234);
  std::error_code ec;
  const auto wal = std::filesystem::file_size(DbPath() + "-wal", ec);
  EXPECT_EQ(SampleValue(text, "xrl_store_size_bytes"),
            static_cast<double>(std::filesystem::file_size(DbPath()) + (ec ? 0 : wal)));
}

}  // namespace
}  // namespace xrl::server::metrics
