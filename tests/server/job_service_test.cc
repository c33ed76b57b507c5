// The job service over an in-process gRPC channel, on a real manager and store. The kinds validate
// for real; their runs are fakes that return typed results at once (or wait at a gate), so no
// test here trains anything.
#include "server/job_service.h"

#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <fstream>

#include "server/jobs/job_kinds.h"
#include "tests/server/job_test_fixture.h"

namespace xrl::server {
namespace {

using testing::AwaitDone;
using testing::AwaitTrue;
using testing::Gate;
using ::testing::HasSubstr;
using testing::TrainSpec;

// Train jobs with this seed wait until the gate opens (or they are cancelled).
constexpr uint64_t kBlockingSeed = 99;

// A typed result of the job's kind, as the real run would return (without doing the work).
v1::JobResult FakeResult(const JobRecord& job) {
  v1::JobResult result;
  if (job.kind == JobKindId::kTrain) {
    result.mutable_train()->set_teacher(job.id);
    result.mutable_train()->set_env_id(job.spec.train().env_id());
    result.mutable_train()->set_timesteps(job.spec.train().timesteps());
  } else if (job.kind == JobKindId::kCollect) {
    result.mutable_collect()->set_dataset(job.id);
    result.mutable_collect()->set_rows(job.spec.collect().steps());
  } else if (job.kind == JobKindId::kDistill) {
    result.mutable_distill()->set_model(job.id);
    result.mutable_distill()->set_student(job.spec.distill().student());
  } else if (job.kind == JobKindId::kEvaluate) {
    result.mutable_evaluate()->set_episodes(job.spec.evaluate().episodes());
  } else {
    result.mutable_pipeline()->set_report(job.id);
  }
  return result;
}

class JobServiceTest : public testing::JobTest {
 protected:
  void SetUp() override {
    testing::JobTest::SetUp();
    StartManager([this](JobKindRegistry* kinds, JobManager* m) {
      jobs::RegisterJobKinds(kinds, m, artifacts_.get(), {.tmp_dir = dir_.string()});
      for (JobKindId id : {JobKindId::kTrain, JobKindId::kCollect, JobKindId::kDistill,
                           JobKindId::kEvaluate, JobKindId::kPipeline}) {
        JobKind kind = *kinds->Find(id);
        kind.run = [this](const JobRecord& job, JobContext& ctx) -> absl::StatusOr<v1::JobResult> {
          v1::JobMetrics metrics;
          metrics.mutable_train()->set_timesteps(1);
          ctx.report(0.5, metrics);
          if (job.kind == JobKindId::kTrain && job.spec.train().seed() == kBlockingSeed &&
              !gate_.Wait(ctx.cancel)) {
            return absl::CancelledError("stopped");
          }
          return FakeResult(job);
        };
        kinds->Add(kind);
      }
    }).KeepUntilTearDown();
    StartServer(&auth_);
  }

  void TearDown() override {
    gate_.Open();
    StopServer();
    testing::JobTest::TearDown();
  }

  void StartServer(const TokenAuth* auth) {
    service_ = std::make_unique<JobServiceImpl>(&manager(), artifacts_.get(), auth);
    grpc::ServerBuilder builder;
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    stub_ = v1::JobService::NewStub(server_->InProcessChannel(grpc::ChannelArguments()));
  }
  void StopServer() {
    if (server_ != nullptr) {
      server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
    }
    stub_.reset();
    server_.reset();
    service_.reset();
  }

  grpc::Status Submit(const v1::JobSpec& spec, v1::Job* job) {
    grpc::ClientContext context;
    v1::SubmitJobRequest request;
    *request.mutable_spec() = spec;
    return stub_->SubmitJob(&context, request, job);
  }
  // Submits `spec`, which must be accepted, and waits until the job is done.
  v1::Job SubmitAndWait(const v1::JobSpec& spec) {
    v1::Job job;
    const grpc::Status s = Submit(spec, &job);
    EXPECT_TRUE(s.ok()) << s.error_message();
    if (!s.ok()) return job;
    AwaitDone(manager(), job.id());
    return Get(job.id());
  }
  grpc::Status GetJob(const std::string& id, v1::JobView view, v1::Job* job) {
    grpc::ClientContext context;
    v1::GetJobRequest request;
    request.set_id(id);
    request.set_view(view);
    return stub_->GetJob(&context, request, job);
  }
  v1::Job Get(const std::string& id, v1::JobView view = v1::JOB_VIEW_UNSPECIFIED) {
    v1::Job job;
    const grpc::Status s = GetJob(id, view, &job);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return job;
  }
  grpc::Status List(const v1::ListJobsRequest& request, v1::ListJobsResponse* response) {
    grpc::ClientContext context;
    return stub_->ListJobs(&context, request, response);
  }
  grpc::Status Cancel(const std::string& id, v1::Job* job) {
    grpc::ClientContext context;
    v1::CancelJobRequest request;
    request.set_id(id);
    return stub_->CancelJob(&context, request, job);
  }
  grpc::Status Delete(const std::string& id) {
    grpc::ClientContext context;
    v1::DeleteJobRequest request;
    request.set_id(id);
    v1::DeleteJobResponse response;
    return stub_->DeleteJob(&context, request, &response);
  }
  // Every message of WatchJob(id) until the stream ends, and how it ended.
  grpc::Status Watch(const std::string& id, std::vector<v1::Job>* seen,
                     const std::function<void(const v1::Job&)>& on_message = nullptr) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    v1::WatchJobRequest request;
    request.set_id(id);
    std::unique_ptr<grpc::ClientReader<v1::Job>> reader = stub_->WatchJob(&context, request);
    v1::Job job;
    while (reader->Read(&job)) {
      seen->push_back(job);
      if (on_message) on_message(job);
    }
    return reader->Finish();
  }

  v1::JobSpec Collect(const std::string& teacher) {
    v1::JobSpec spec;
    spec.mutable_collect()->set_teacher(teacher);
    return spec;
  }

  Gate gate_;
  TokenAuth auth_;  // no token: every call is allowed
  std::unique_ptr<JobServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<v1::JobService::Stub> stub_;
};

TEST_F(JobServiceTest, SubmitsEveryKindOfSpec) {
  v1::Job train;
  ASSERT_TRUE(Submit(TrainSpec(1), &train).ok());
  EXPECT_TRUE(ValidateJobId(train.id()).ok());
  EXPECT_EQ(train.kind(), "train");
  EXPECT_EQ(train.state(), v1::QUEUED);
  EXPECT_FALSE(train.done());
  EXPECT_EQ(train.spec().train().timesteps(), 100000);  // the normalised spec
  EXPECT_TRUE(train.spec().train().config().has_gamma());
  EXPECT_GT(train.sequence(), 0);
  EXPECT_GT(train.create_time_ms(), 0);
  AwaitDone(manager(), train.id());

  const v1::Job collect = SubmitAndWait(Collect(train.id()));
  EXPECT_EQ(collect.spec().collect().env_id(), "CartPole-v1");
  EXPECT_EQ(collect.response().collect().rows(), 10000);
  v1::JobSpec distill;
  distill.mutable_distill()->set_dataset(collect.id());
  distill.mutable_distill()->set_student(v1::STUDENT_TREE);
  const v1::Job tree = SubmitAndWait(distill);
  EXPECT_EQ(tree.spec().distill().tree().max_depth(), 3);
  EXPECT_EQ(tree.response().distill().model(), tree.id());
  v1::JobSpec evaluate;
  evaluate.mutable_evaluate()->set_policy(tree.id());
  const v1::Job eval = SubmitAndWait(evaluate);
  EXPECT_EQ(eval.spec().evaluate().teacher(), train.id());
  EXPECT_EQ(eval.response().evaluate().episodes(), 100);
  v1::JobSpec pipeline;
  pipeline.mutable_pipeline()->add_env_ids("CartPole-v1");
  const v1::Job p = SubmitAndWait(pipeline);
  EXPECT_EQ(p.kind(), "pipeline");
  EXPECT_EQ(p.state(), v1::SUCCEEDED);
  EXPECT_EQ(p.spec().pipeline().depths_size(), 4);

  // Refused: no spec, an upload, a bad field, a missing reference.
  v1::Job none;
  grpc::Status s = Submit(v1::JobSpec(), &none);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("spec"));
  v1::JobSpec upload;
  upload.mutable_upload()->set_env_id("CartPole-v1");
  s = Submit(upload, &none);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("upload"));
  s = Submit(TrainSpec(1, 0, "Pong-v5"), &none);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("train.env_id"));
  s = Submit(Collect("j0123456789abcdef"), &none);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_THAT(s.error_message(), HasSubstr("collect.teacher"));
}

TEST_F(JobServiceTest, GetJobDefaultsToTheFullView) {
  const v1::Job done = SubmitAndWait(TrainSpec(1));
  ASSERT_EQ(done.state(), v1::SUCCEEDED);
  EXPECT_TRUE(done.done());
  EXPECT_EQ(done.result_case(), v1::Job::kResponse);
  EXPECT_EQ(done.response().train().teacher(), done.id());
  EXPECT_TRUE(done.metrics().has_train());
  EXPECT_EQ(done.progress(), 1.0);
  const v1::Job basic = Get(done.id(), v1::JOB_VIEW_BASIC);
  EXPECT_EQ(basic.result_case(), v1::Job::RESULT_NOT_SET);
  EXPECT_FALSE(basic.has_metrics());
  EXPECT_TRUE(basic.done());
  EXPECT_EQ(basic.version(), done.version());
  EXPECT_EQ(Get(done.id(), v1::JOB_VIEW_FULL).result_case(), v1::Job::kResponse);

  v1::Job job;
  EXPECT_EQ(GetJob("j0123456789abcdef", v1::JOB_VIEW_FULL, &job).error_code(),
            grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(GetJob("../etc/passwd", v1::JOB_VIEW_FULL, &job).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(JobServiceTest, ListJobsPagesPastOnePage) {
  std::vector<std::string> ids;
  for (uint64_t seed = 1; seed <= 5; ++seed) ids.push_back(SubmitAndWait(TrainSpec(seed)).id());
  v1::ListJobsRequest request;
  request.set_page_size(2);
  std::vector<std::string> listed;
  int pages = 0;
  do {
    v1::ListJobsResponse response;
    const grpc::Status s = List(request, &response);
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_LE(response.jobs_size(), 2);
    for (const v1::Job& j : response.jobs()) listed.push_back(j.id());
    request.set_page_token(response.next_page_token());
    ++pages;
  } while (!request.page_token().empty() && pages < 10);
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(listed, ids);

  // page_size 0 is the default (100): one page.
  request.Clear();
  v1::ListJobsResponse all;
  ASSERT_TRUE(List(request, &all).ok());
  EXPECT_EQ(all.jobs_size(), 5);
  EXPECT_TRUE(all.next_page_token().empty());
  // Filters.
  request.set_kind("collect");
  v1::ListJobsResponse none;
  ASSERT_TRUE(List(request, &none).ok());
  EXPECT_EQ(none.jobs_size(), 0);
  request.set_kind("train");
  request.set_state(v1::SUCCEEDED);
  v1::ListJobsResponse trains;
  ASSERT_TRUE(List(request, &trains).ok());
  EXPECT_EQ(trains.jobs_size(), 5);
}

TEST_F(JobServiceTest, ListJobsRefusesBadPagingArguments) {
  SubmitAndWait(TrainSpec(1));
  for (const char* token : {"abc", "0", "-5", "12abc", "99999999999999999999999"}) {
    v1::ListJobsRequest request;
    request.set_page_token(token);
    v1::ListJobsResponse response;
    const grpc::Status s = List(request, &response);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << token;
    EXPECT_THAT(s.error_message(), HasSubstr("page_token")) << token;
  }
  for (const int size : {1001, -1}) {
    v1::ListJobsRequest request;
    request.set_page_size(size);
    v1::ListJobsResponse response;
    const grpc::Status s = List(request, &response);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << size;
    EXPECT_THAT(s.error_message(), HasSubstr("page_size")) << size;
  }
  v1::ListJobsRequest request;
  request.set_page_size(1000);
  request.set_state(static_cast<v1::JobState>(99));
  v1::ListJobsResponse response;
  EXPECT_EQ(List(request, &response).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // A token past the last job is an empty last page, not an error.
  request.clear_state();
  request.set_page_token("1000000");
  ASSERT_TRUE(List(request, &response).ok());
  EXPECT_EQ(response.jobs_size(), 0);
  EXPECT_TRUE(response.next_page_token().empty());
}

// Issue 25 item 9: these gave an empty OK page (the HTTP API says 400 for the same); tokens that
// SimpleAtoi takes but no response ever wrote were accepted.
TEST_F(JobServiceTest, ListJobsRefusesFiltersThatNameNothingAndForeignTokens) {
  const v1::Job job = SubmitAndWait(TrainSpec(1));
  const std::string huge(1 << 20, 'k');
  struct Case {
    std::string kind, parent, token;
    int view;
    const char* field;
  };
  for (const Case& c : std::vector<Case>{{"train' OR 1=1", "", "", 0, "kind: must be one of"},
                                         {huge, "", "", 0, "kind: must be one of"},
                                         {"", "../x", "", 0, "parent: not a job id"},
                                         {"", "", "", 99, "view: not a JobView value"},
                                         {"", "", "+1", 0, "page_token"},
                                         {"", "", " 1", 0, "page_token"},
                                         {"", "", "00001", 0, "page_token"},
                                         {"", "", "1 ", 0, "page_token"}}) {
    v1::ListJobsRequest request;
    request.set_kind(c.kind);
    request.set_parent(c.parent);
    request.set_page_token(c.token);
    request.set_view(static_cast<v1::JobView>(c.view));
    v1::ListJobsResponse response;
    const grpc::Status s = List(request, &response);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.field;
    EXPECT_THAT(s.error_message(), HasSubstr(c.field));
    EXPECT_LT(s.error_message().size(), 200u);  // the 1 MB kind is not echoed
  }
  // What the filters may name still works.
  v1::ListJobsRequest request;
  request.set_kind("train");
  request.set_parent("j0123456789abcdef");
  v1::ListJobsResponse response;
  ASSERT_TRUE(List(request, &response).ok());
  EXPECT_EQ(response.jobs_size(), 0);
  request.clear_parent();
  request.set_page_size(1);
  ASSERT_TRUE(List(request, &response).ok());
  ASSERT_EQ(response.jobs_size(), 1);
  EXPECT_EQ(response.jobs(0).id(), job.id());
  v1::Job bad_view;
  EXPECT_EQ(GetJob(job.id(), static_cast<v1::JobView>(7), &bad_view).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(JobServiceTest, ListJobsDefaultViewHasNoResponse) {
  SubmitAndWait(TrainSpec(1));
  v1::ListJobsRequest request;
  v1::ListJobsResponse basic;
  ASSERT_TRUE(List(request, &basic).ok());
  ASSERT_EQ(basic.jobs_size(), 1);
  EXPECT_TRUE(basic.jobs(0).done());
  EXPECT_EQ(basic.jobs(0).result_case(), v1::Job::RESULT_NOT_SET);
  EXPECT_FALSE(basic.jobs(0).has_metrics());
  EXPECT_TRUE(basic.jobs(0).spec().has_train());
  request.set_view(v1::JOB_VIEW_FULL);
  v1::ListJobsResponse full;
  ASSERT_TRUE(List(request, &full).ok());
  ASSERT_EQ(full.jobs_size(), 1);
  EXPECT_EQ(full.jobs(0).result_case(), v1::Job::kResponse);
  EXPECT_EQ(full.jobs(0).response().train().teacher(), full.jobs(0).id());
  EXPECT_TRUE(full.jobs(0).metrics().has_train());
}

TEST_F(JobServiceTest, DeleteIsRefusedForAJobAnotherOneRefersTo) {
  const v1::Job teacher = SubmitAndWait(TrainSpec(1));
  const v1::Job dataset = SubmitAndWait(Collect(teacher.id()));
  ASSERT_TRUE(artifacts_->Write(dataset.id(), R"({"rows": 3})").ok());
  grpc::Status s = Delete(teacher.id());
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(s.error_message(), HasSubstr(dataset.id()));
  EXPECT_EQ(Get(teacher.id()).state(), v1::SUCCEEDED);

  ASSERT_TRUE(Delete(dataset.id()).ok());
  EXPECT_EQ(artifacts_->ReadBytes(dataset.id()).status().code(), absl::StatusCode::kNotFound);
  ASSERT_TRUE(Delete(teacher.id()).ok());
  v1::Job gone;
  EXPECT_EQ(GetJob(teacher.id(), v1::JOB_VIEW_BASIC, &gone).error_code(),
            grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(Delete(teacher.id()).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(Delete("nope").error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  // A running job cannot go.
  v1::Job running;
  ASSERT_TRUE(Submit(TrainSpec(kBlockingSeed), &running).ok());
  ASSERT_TRUE(AwaitTrue([&] { return Get(running.id()).state() == v1::RUNNING; }));
  EXPECT_EQ(Delete(running.id()).error_code(), grpc::StatusCode::FAILED_PRECONDITION);
}

TEST_F(JobServiceTest, WatchJobStreamsUntilTheJobIsDone) {
  v1::Job job;
  ASSERT_TRUE(Submit(TrainSpec(kBlockingSeed), &job).ok());
  std::vector<v1::Job> seen;
  // Opens the gate once the watcher has seen the job run.
  const grpc::Status s = Watch(job.id(), &seen, [&](const v1::Job& j) {
    if (j.state() == v1::RUNNING) gate_.Open();
  });
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_GE(seen.size(), 2u);
  EXPECT_EQ(seen.back().state(), v1::SUCCEEDED);
  EXPECT_TRUE(seen.back().done());
  EXPECT_EQ(seen.back().response().train().teacher(), job.id());  // the full view
  for (size_t i = 0; i + 1 < seen.size(); ++i) {
    EXPECT_FALSE(seen[i].done());
    EXPECT_LT(seen[i].version(), seen[i + 1].version());
  }
  // A finished job's stream is one message.
  seen.clear();
  ASSERT_TRUE(Watch(job.id(), &seen).ok());
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].state(), v1::SUCCEEDED);
  // An unknown job's is an error.
  seen.clear();
  EXPECT_EQ(Watch("j0123456789abcdef", &seen).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(seen.empty());
}

TEST_F(JobServiceTest, WatchJobEndsWhenTheJobIsCancelled) {
  v1::Job job;
  ASSERT_TRUE(Submit(TrainSpec(kBlockingSeed), &job).ok());
  std::vector<v1::Job> seen;
  const grpc::Status s = Watch(job.id(), &seen, [&](const v1::Job& j) {
    if (j.state() != v1::RUNNING) return;
    v1::Job reply;
    EXPECT_TRUE(Cancel(j.id(), &reply).ok());
  });
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back().state(), v1::CANCELLED);
  ASSERT_EQ(seen.back().result_case(), v1::Job::kError);
  EXPECT_EQ(seen.back().error().code(), static_cast<int>(grpc::StatusCode::CANCELLED));
}

TEST_F(JobServiceTest, CancelJobOfAFinishedJobReturnsItUnchanged) {
  const v1::Job done = SubmitAndWait(TrainSpec(1));
  v1::Job reply;
  ASSERT_TRUE(Cancel(done.id(), &reply).ok());
  EXPECT_EQ(reply.state(), v1::SUCCEEDED);
  EXPECT_EQ(reply.version(), done.version());
  EXPECT_EQ(reply.response().train().teacher(), done.id());
  EXPECT_EQ(Get(done.id()).version(), done.version());
  // A queued job is cancelled at once.
  v1::Job blocking, queued;
  ASSERT_TRUE(Submit(TrainSpec(kBlockingSeed), &blocking).ok());
  ASSERT_TRUE(Submit(TrainSpec(kBlockingSeed), &blocking).ok());  // both workers busy
  ASSERT_TRUE(AwaitTrue([&] {
    v1::ListJobsRequest request;
    request.set_state(v1::RUNNING);
    v1::ListJobsResponse response;
    return List(request, &response).ok() && response.jobs_size() == 2;
  }));
  ASSERT_TRUE(Submit(TrainSpec(kBlockingSeed), &queued).ok());
  ASSERT_TRUE(Cancel(queued.id(), &reply).ok());
  EXPECT_EQ(reply.state(), v1::CANCELLED);
  EXPECT_TRUE(reply.done());
  EXPECT_EQ(Cancel("j0123456789abcdef", &reply).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(JobServiceTest, ATokenIsRequiredOnceOneIsConfigured) {
  const std::string path = (dir_ / "token").string();
  std::ofstream(path) << "  s3cret \nignored\n";
  // Issue 15: a token file others can read is refused, naming the fix.
  std::filesystem::permissions(path, std::filesystem::perms(0644));
  const absl::StatusOr<TokenAuth> exposed = TokenAuth::FromFile(path);
  EXPECT_EQ(exposed.status().code(), absl::StatusCode::kPermissionDenied);
  EXPECT_NE(exposed.status().message().find("run chmod 600"), std::string::npos);
  std::filesystem::permissions(path, std::filesystem::perms(0600));
  const absl::StatusOr<TokenAuth> auth = TokenAuth::FromFile(path);
  ASSERT_TRUE(auth.ok()) << auth.status();
  EXPECT_TRUE(auth->Allows("Bearer s3cret"));
  for (const char* wrong : {"", "Bearer s3cre", "Bearer s3cretX", "Bearer S3cret", "s3cret"}) {
    EXPECT_FALSE(auth->Allows(wrong)) << wrong;
  }
  StopServer();
  StartServer(&*auth);
  v1::Job job;
  {
    grpc::ClientContext context;
    v1::GetJobRequest request;
    request.set_id("j0123456789abcdef");
    EXPECT_EQ(stub_->GetJob(&context, request, &job).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
  }
  {
    grpc::ClientContext context;
    context.AddMetadata("authorization", "Bearer wrong");
    v1::SubmitJobRequest request;
    *request.mutable_spec() = TrainSpec(1);
    EXPECT_EQ(stub_->SubmitJob(&context, request, &job).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
  }
  {
    grpc::ClientContext context;
    context.AddMetadata("authorization", "Bearer s3cret");
    v1::GetJobRequest request;
    request.set_id("j0123456789abcdef");
    EXPECT_EQ(stub_->GetJob(&context, request, &job).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  EXPECT_TRUE(manager().List(JobFilter{})->jobs.empty());  // the refused submission stored nothing
  StopServer();                                            // before `auth` goes
}

}  // namespace
}  // namespace xrl::server
