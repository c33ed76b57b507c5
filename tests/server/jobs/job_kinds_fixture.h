// The fixture of the job-kind tests (tests/server/jobs/<kind>_test.cc): the real job kinds
// (server/jobs/) registered on a real manager over a temp SQLite store, with helpers that build,
// validate, store and run specs.
#ifndef XRL_TESTS_SERVER_JOBS_JOB_KINDS_FIXTURE_H_
#define XRL_TESTS_SERVER_JOBS_JOB_KINDS_FIXTURE_H_

#include <gmock/gmock.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "server/jobs/job_kinds.h"
#include "tests/server/job_test_fixture.h"

namespace xrl::server::testing {

class JobKindsTest : public JobTest {
 protected:
  void SetUp() override {
    JobTest::SetUp();
    StartManager([this](JobKindRegistry* kinds, JobManager* m) {
      jobs::RegisterJobKinds(kinds, m, artifacts_.get(), {.tmp_dir = dir_.string()});
    }).KeepUntilTearDown();
  }

  // The spec as its kind normalises it; the test fails if it is refused.
  ValidatedSpec Valid(const v1::JobSpec& spec) {
    absl::StatusOr<ValidatedSpec> v = manager().Validate(spec);
    EXPECT_TRUE(v.ok()) << v.status() << "\n" << spec.DebugString();
    return v.ok() ? *v : ValidatedSpec{};
  }
  // A SUCCEEDED job with the normalised `spec` (and no artifact), for references to it.
  JobRecord AddSucceeded(const v1::JobSpec& spec) {
    return Store(spec.has_upload() ? ValidatedSpec{spec, {}} : Valid(spec), v1::SUCCEEDED);
  }
  JobRecord Store(const ValidatedSpec& spec, v1::JobState state) {
    JobRecord job;
    job.id = NewJobId();
    job.kind = *JobKindOf(spec.spec);
    job.spec = spec.spec;
    job.state = state;
    job.version = 1;
    absl::StatusOr<JobRecord> stored = store_->Insert(job, spec.refs, 0, std::nullopt);
    EXPECT_TRUE(stored.ok()) << stored.status();
    return stored.ok() ? *stored : JobRecord{};
  }
  // The status of validating `spec` (OK when accepted).
  absl::Status Refusal(const v1::JobSpec& spec) { return manager().Validate(spec).status(); }

  // A train job (its spec normalised with the teacher's gamma overridden to 0.97), its collect job
  // (1234 steps, seed 777), and an upload.
  void AddReferences() {
    v1::JobSpec train = TrainSpec(3);
    train.mutable_train()->mutable_config()->set_gamma(0.97);
    teacher_ = AddSucceeded(train);
    v1::JobSpec collect;
    collect.mutable_collect()->set_teacher(teacher_.id);
    collect.mutable_collect()->set_steps(1234);
    collect.mutable_collect()->set_seed(777);
    dataset_ = AddSucceeded(collect);
    v1::JobSpec upload;
    upload.mutable_upload()->set_env_id("Acrobot-v1");
    upload.mutable_upload()->set_bytes(100);
    upload_ = AddSucceeded(upload);
  }

  v1::JobSpec Distill(const std::string& dataset, v1::Student student,
                      v1::Method method = v1::METHOD_UNSPECIFIED) {
    v1::JobSpec spec;
    spec.mutable_distill()->set_dataset(dataset);
    spec.mutable_distill()->set_student(student);
    spec.mutable_distill()->set_method(method);
    return spec;
  }
  v1::JobSpec Evaluate(const std::string& policy, int episodes = 0) {
    v1::JobSpec spec;
    spec.mutable_evaluate()->set_policy(policy);
    if (episodes > 0) spec.mutable_evaluate()->set_episodes(episodes);
    return spec;
  }
  v1::JobSpec Collect(const std::string& teacher, std::optional<int> steps = std::nullopt) {
    v1::JobSpec spec;
    spec.mutable_collect()->set_teacher(teacher);
    if (steps.has_value()) spec.mutable_collect()->set_steps(*steps);
    return spec;
  }

  JobRecord teacher_, dataset_, upload_;
};

// Expects `status` to be `code` with every one of `parts` in its message.
inline void ExpectRefused(const absl::Status& status, absl::StatusCode code,
                          std::initializer_list<const char*> parts) {
  EXPECT_EQ(status.code(), code) << status;
  for (const char* part : parts) {
    EXPECT_THAT(std::string(status.message()), ::testing::HasSubstr(part)) << status;
  }
}

// Equal results, except for ids and timings.
inline ::testing::AssertionResult SameResult(const v1::JobResult& a, const v1::JobResult& b) {
  google::protobuf::util::MessageDifferencer diff;
  std::string report;
  diff.ReportDifferencesToString(&report);
  const google::protobuf::Descriptor* train = v1::TrainResult::descriptor();
  const google::protobuf::Descriptor* data = v1::DatasetResult::descriptor();
  const google::protobuf::Descriptor* distill = v1::DistillResult::descriptor();
  for (const google::protobuf::FieldDescriptor* f :
       {train->FindFieldByName("teacher"), train->FindFieldByName("wall_seconds"),
        data->FindFieldByName("dataset"), distill->FindFieldByName("model"),
        distill->FindFieldByName("fit_seconds"),
        v1::TuneFigures::descriptor()->FindFieldByName("wall_seconds"),
        v1::TuneStart::descriptor()->FindFieldByName("seconds")}) {
    diff.IgnoreField(f);
  }
  if (diff.Compare(a, b)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << report;
}

}  // namespace xrl::server::testing

#endif  // XRL_TESTS_SERVER_JOBS_JOB_KINDS_FIXTURE_H_
