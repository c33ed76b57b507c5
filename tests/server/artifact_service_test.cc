// xrl.v1.ArtifactService over an in-process gRPC channel, on a real manager, store and job kinds:
// every RPC's success and its documented error statuses. The jobs it reads are real (small
// trainings, collects and fits), so what the service returns is checked against what the jobs
// produced.
#include "server/artifact_service.h"

#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "server/jobs/job_kinds.h"
#include "tests/server/job_test_fixture.h"

namespace xrl::server {
namespace {

using testing::AwaitDone;
using ::testing::HasSubstr;
using testing::TrainSpec;

class ArtifactServiceTest : public testing::JobTest {
 protected:
  void SetUp() override {
    testing::JobTest::SetUp();
    StartManager([this](JobKindRegistry* kinds, JobManager* m) {
      jobs::RegisterJobKinds(kinds, m, artifacts_.get(), {.tmp_dir = dir_.string()});
    }).KeepUntilTearDown();
    AdmissionLimits limits;
    limits.max_upload_bytes = kMaxUploadBytes;
    StartService(limits);
  }
  void TearDown() override {
    StopService();
    testing::JobTest::TearDown();
  }
  // (Re)starts the service with `limits` on an in-process channel.
  void StartService(const AdmissionLimits& limits) {
    StopService();
    service_ = std::make_unique<ArtifactServiceImpl>(&manager(), artifacts_.get(), &auth_, limits);
    grpc::ServerBuilder builder;
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    stub_ = v1::ArtifactService::NewStub(server_->InProcessChannel(grpc::ChannelArguments()));
  }
  void StopService() {
    if (server_ != nullptr) {
      server_->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
    }
    stub_.reset();
    server_.reset();
    service_.reset();
  }
  // Every call carries "authorization: Bearer <bearer_>" when bearer_ is set.
  void Authorize(grpc::ClientContext* context) const {
    if (!bearer_.empty()) context->AddMetadata("authorization", "Bearer " + bearer_);
  }

  // A small teacher of `env_id` (a few PPO rollouts) and a dataset of `steps` rows from it.
  JobRecord Teacher(const std::string& env_id, int64_t timesteps) {
    v1::JobSpec train = TrainSpec(3, timesteps, env_id);
    v1::PpoOverrides* config = train.mutable_train()->mutable_config();
    config->set_num_envs(2);
    config->set_n_steps(64);
    config->set_n_epochs(2);
    config->set_batch_size(64);
    return Run(train);
  }
  JobRecord Collect(const std::string& teacher, int steps) {
    v1::JobSpec spec;
    spec.mutable_collect()->set_teacher(teacher);
    spec.mutable_collect()->set_steps(steps);
    return Run(spec);
  }
  JobRecord Distill(const std::string& dataset, v1::Student student) {
    v1::JobSpec spec;
    spec.mutable_distill()->set_dataset(dataset);
    spec.mutable_distill()->set_student(student);
    if (student == v1::STUDENT_TREE) spec.mutable_distill()->mutable_tree()->set_max_depth(2);
    return Run(spec);
  }

  // The discrete chain most tests read: a CartPole-v1 teacher, its dataset, a depth-2 tree and a
  // logistic regression.
  void MakeCartPoleChain() {
    teacher_ = Teacher("CartPole-v1", 512);
    dataset_ = Collect(teacher_.id, 300);
    tree_ = Distill(dataset_.id, v1::STUDENT_TREE);
    logreg_ = Distill(dataset_.id, v1::STUDENT_LOGREG);
  }

  template <typename Chunk>
  grpc::Status Upload(const std::vector<Chunk>& chunks, v1::Job* job) {
    grpc::ClientContext context;
    Authorize(&context);
    std::unique_ptr<grpc::ClientWriter<Chunk>> writer;
    if constexpr (std::is_same_v<Chunk, v1::UploadDatasetChunk>) {
      writer = stub_->UploadDataset(&context, job);
    } else {
      writer = stub_->ImportTeacher(&context, job);
    }
    for (const Chunk& c : chunks) {
      if (!writer->Write(c)) break;
    }
    writer->WritesDone();
    return writer->Finish();
  }
  grpc::Status UploadCsv(const std::string& env_id, const std::string& csv, v1::Job* job) {
    v1::UploadDatasetChunk first;
    first.set_env_id(env_id);
    first.set_data(csv.substr(0, csv.size() / 2));
    v1::UploadDatasetChunk second;
    second.set_data(csv.substr(csv.size() / 2));
    return Upload(std::vector<v1::UploadDatasetChunk>{first, second}, job);
  }
  grpc::Status Rules(const std::string& id, const std::string& format,
                     v1::GetRulesResponse* response, const std::string& c_name = "") {
    grpc::ClientContext context;
    Authorize(&context);
    v1::GetRulesRequest request;
    request.set_id(id);
    request.set_format(format);
    request.set_c_name(c_name);
    return stub_->GetRules(&context, request, response);
  }
  grpc::Status Explain(const std::string& id, const std::vector<float>& obs,
                       v1::ExplainResponse* response) {
    grpc::ClientContext context;
    Authorize(&context);
    v1::ExplainRequest request;
    request.set_id(id);
    for (float v : obs) request.add_observation(v);
    return stub_->Explain(&context, request, response);
  }
  grpc::Status Regions(const std::string& id, const std::string& where,
                       v1::QueryRegionsResponse* response, std::optional<int> action = {}) {
    grpc::ClientContext context;
    Authorize(&context);
    v1::QueryRegionsRequest request;
    request.set_id(id);
    request.set_where(where);
    if (action.has_value()) request.set_action(*action);
    return stub_->QueryRegions(&context, request, response);
  }
  // The whole artifact of `id` as DownloadArtifact streams it, and how the stream ended.
  grpc::Status Download(const std::string& id, std::string* bytes, int64_t* total_size) {
    grpc::ClientContext context;
    Authorize(&context);
    v1::DownloadArtifactRequest request;
    request.set_id(id);
    std::unique_ptr<grpc::ClientReader<v1::ArtifactChunk>> reader =
        stub_->DownloadArtifact(&context, request);
    v1::ArtifactChunk chunk;
    while (reader->Read(&chunk)) {
      if (chunk.total_size() > 0) *total_size = chunk.total_size();
      *bytes += chunk.data();
    }
    return reader->Finish();
  }

  static constexpr int64_t kMaxUploadBytes = 64 * 1024;
  TokenAuth auth_;      // no token: every call is allowed
  std::string bearer_;  // the token the calls send, if any
  std::unique_ptr<ArtifactServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<v1::ArtifactService::Stub> stub_;
  JobRecord teacher_, dataset_, tree_, logreg_;
};

// Expects `status` to be `code` with every one of `parts` in its message.
void ExpectStatus(const grpc::Status& status, grpc::StatusCode code,
                  std::initializer_list<const char*> parts) {
  EXPECT_EQ(status.error_code(), code) << status.error_message();
  for (const char* part : parts) {
    EXPECT_THAT(status.error_message(), HasSubstr(part));
  }
}

TEST_F(ArtifactServiceTest, UploadDatasetStoresTheRowsAsAnUploadJob) {
  const std::string csv =
      "obs_0,obs_1,obs_2,obs_3,action,episode\n"
      "0.1,0.2,0.3,0.4,1,0\n"
      "-0.1,0.0,0.5,-0.4,0,0\n"
      "0.0,0.0,0.0,0.0,1,1\n";
  v1::Job job;
  const grpc::Status s = UploadCsv("CartPole-v1", csv, &job);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(job.state(), v1::SUCCEEDED);
  EXPECT_EQ(job.kind(), "upload");
  EXPECT_EQ(job.response().upload().rows(), 3);
  EXPECT_EQ(job.response().upload().episodes(), 2);
  ASSERT_EQ(job.response().upload().class_counts_size(), 2);
  EXPECT_EQ(job.response().upload().class_counts(0), 1);
  EXPECT_EQ(job.response().upload().class_counts(1), 2);
  EXPECT_EQ(job.spec().upload().bytes(), static_cast<int64_t>(csv.size()));
  // The stored dataset is what a distill job then reads.
  const JobRecord tree = Distill(job.id(), v1::STUDENT_TREE);
  EXPECT_EQ(tree.result.distill().tree().env_id(), "CartPole-v1");

  // A continuous-action environment takes float actions.
  v1::Job pendulum;
  ASSERT_TRUE(
      UploadCsv("Pendulum-v1", "obs_0,obs_1,obs_2,action\n1,0,0.5,-1.25\n0,1,0,2\n", &pendulum)
          .ok());
  EXPECT_EQ(pendulum.response().upload().rows(), 2);
  EXPECT_EQ(pendulum.response().upload().class_counts_size(), 0);
}

TEST_F(ArtifactServiceTest, UploadDatasetRefusesBadInputNamingIt) {
  v1::Job job;
  ExpectStatus(UploadCsv("NoSuchEnv-v0", "obs_0,action\n0,0\n", &job),
               grpc::StatusCode::INVALID_ARGUMENT, {"env_id", "NoSuchEnv-v0", "CartPole-v1"});
  ExpectStatus(UploadCsv("", "obs_0,action\n0,0\n", &job), grpc::StatusCode::INVALID_ARGUMENT,
               {"env_id: required"});
  ExpectStatus(Upload(std::vector<v1::UploadDatasetChunk>{}, &job),
               grpc::StatusCode::INVALID_ARGUMENT, {"env_id: required"});
  ExpectStatus(UploadCsv("CartPole-v1", "obs_0,obs_1,obs_2,obs_3,action\n0,0,x,0,1\n", &job),
               grpc::StatusCode::INVALID_ARGUMENT, {"line 2"});
  ExpectStatus(UploadCsv("CartPole-v1", "obs_0,obs_1,obs_2,obs_3,action\n0,0,0,0,2\n", &job),
               grpc::StatusCode::INVALID_ARGUMENT, {"line 2"});
  // Past the upload limit the stream is refused as soon as the bytes arrive.
  std::string big = "obs_0,obs_1,obs_2,obs_3,action\n";
  while (static_cast<int64_t>(big.size()) <= kMaxUploadBytes) big += "0,0,0,0,1\n";
  ExpectStatus(UploadCsv("CartPole-v1", big, &job), grpc::StatusCode::RESOURCE_EXHAUSTED, {"data"});
  // Nothing was stored by the refusals.
  JobFilter all;
  all.limit = 100;
  EXPECT_TRUE(store_->List(all)->jobs.empty());
}

TEST_F(ArtifactServiceTest, GetRulesServesTreesInEveryFormatAndRefusesTheRest) {
  MakeCartPoleChain();
  v1::GetRulesResponse json;
  ASSERT_TRUE(Rules(tree_.id, "", &json).ok());  // json by default
  EXPECT_EQ(json.format(), "json");
  const nlohmann::json rules = nlohmann::json::parse(json.content());
  EXPECT_EQ(rules.at("env_id"), "CartPole-v1");
  v1::GetRulesResponse text;
  ASSERT_TRUE(Rules(tree_.id, "text", &text).ok());
  EXPECT_THAT(text.content(), HasSubstr("class: "));
  v1::GetRulesResponse dot;
  ASSERT_TRUE(Rules(tree_.id, "dot", &dot).ok());
  EXPECT_THAT(dot.content(), HasSubstr("digraph"));
  for (const JobRecord* student : {&tree_, &logreg_}) {
    v1::GetRulesResponse onnx;
    ASSERT_TRUE(Rules(student->id, "onnx", &onnx).ok()) << student->id;
    EXPECT_FALSE(onnx.data().empty());
    v1::GetRulesResponse c;
    ASSERT_TRUE(Rules(student->id, "c", &c, "my_policy").ok()) << student->id;
    EXPECT_THAT(c.content(), HasSubstr("my_policy("));
  }
  // The teacher exports as ONNX only.
  v1::GetRulesResponse teacher;
  ASSERT_TRUE(Rules(teacher_.id, "onnx", &teacher).ok());
  EXPECT_FALSE(teacher.data().empty());

  v1::GetRulesResponse none;
  ExpectStatus(Rules(tree_.id, "yaml", &none), grpc::StatusCode::INVALID_ARGUMENT,
               {"format", "yaml", "json, text, dot, onnx, c"});
  ExpectStatus(Rules(tree_.id, "json", &none, "f"), grpc::StatusCode::INVALID_ARGUMENT,
               {"c_name", "only for format 'c'"});
  ExpectStatus(Rules(tree_.id, "c", &none, "bad-name"), grpc::StatusCode::INVALID_ARGUMENT,
               {"c_name"});
  ExpectStatus(Rules(logreg_.id, "json", &none), grpc::StatusCode::FAILED_PRECONDITION,
               {logreg_.id.c_str(), "no rules"});
  ExpectStatus(Rules(teacher_.id, "json", &none), grpc::StatusCode::INVALID_ARGUMENT,
               {"id", "train"});
  ExpectStatus(Rules("j0123456789abcdef", "json", &none), grpc::StatusCode::NOT_FOUND, {"id"});
  ExpectStatus(Rules("", "json", &none), grpc::StatusCode::INVALID_ARGUMENT, {"id"});
}

TEST_F(ArtifactServiceTest, ExplainAnswersForTeachersAndStudents) {
  MakeCartPoleChain();
  const std::vector<float> obs = {0.01f, -0.2f, 0.03f, 0.3f};
  for (const JobRecord* job : {&teacher_, &tree_, &logreg_}) {
    v1::ExplainResponse why;
    const grpc::Status s = Explain(job->id, obs, &why);
    ASSERT_TRUE(s.ok()) << job->id << ": " << s.error_message();
    EXPECT_GE(why.explanation().action(), 0);
    EXPECT_LT(why.explanation().action(), 2);
    EXPECT_FALSE(why.explanation().action_name().empty());
  }
  v1::ExplainResponse tree;
  ASSERT_TRUE(Explain(tree_.id, obs, &tree).ok());
  ASSERT_TRUE(tree.explanation().has_tree());
  EXPECT_EQ(tree.explanation().tree().path_size(), tree_.result.distill().tree().depth());

  v1::ExplainResponse none;
  ExpectStatus(Explain(tree_.id, {0.0f, 0.0f}, &none), grpc::StatusCode::INVALID_ARGUMENT,
               {"observation"});
  ExpectStatus(Explain(tree_.id, {0.0f, 0.0f, NAN, 0.0f}, &none),
               grpc::StatusCode::INVALID_ARGUMENT, {"observation"});
  ExpectStatus(Explain(dataset_.id, obs, &none), grpc::StatusCode::INVALID_ARGUMENT,
               {"id", "collect"});
  ExpectStatus(Explain("j0123456789abcdef", obs, &none), grpc::StatusCode::NOT_FOUND, {"id"});
}

TEST_F(ArtifactServiceTest, AnImportedTeacherIsExplainedWithItsOwnEnvironment) {
  // The teacher's own ONNX export, imported back: an "import" job, whose environment is in its
  // teacher_import spec (not in a distill spec).
  teacher_ = Teacher("CartPole-v1", 256);
  v1::GetRulesResponse onnx;
  ASSERT_TRUE(Rules(teacher_.id, "onnx", &onnx).ok());
  v1::ImportTeacherChunk chunk;
  chunk.set_env_id("CartPole-v1");
  chunk.set_data(onnx.data());
  v1::Job imported;
  const grpc::Status s = Upload(std::vector<v1::ImportTeacherChunk>{chunk}, &imported);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(imported.kind(), "import");
  EXPECT_EQ(imported.state(), v1::SUCCEEDED);

  const std::vector<float> obs = {0.01f, -0.2f, 0.03f, 0.3f};
  v1::ExplainResponse own;
  v1::ExplainResponse theirs;
  ASSERT_TRUE(Explain(teacher_.id, obs, &own).ok());
  const grpc::Status e = Explain(imported.id(), obs, &theirs);
  ASSERT_TRUE(e.ok()) << e.error_message();
  EXPECT_EQ(theirs.explanation().action(), own.explanation().action());
  ExpectStatus(Explain(imported.id(), {0.0f, 0.0f, 0.0f}, &theirs),
               grpc::StatusCode::INVALID_ARGUMENT, {"observation"});

  chunk.set_data("not an onnx model");
  v1::Job refused;
  ExpectStatus(Upload(std::vector<v1::ImportTeacherChunk>{chunk}, &refused),
               grpc::StatusCode::INVALID_ARGUMENT, {});
  chunk.set_env_id("NoSuchEnv-v0");
  ExpectStatus(Upload(std::vector<v1::ImportTeacherChunk>{chunk}, &refused),
               grpc::StatusCode::INVALID_ARGUMENT, {"env_id", "NoSuchEnv-v0"});
}

TEST_F(ArtifactServiceTest, QueryRegionsAnswersForClassificationTreesOnly) {
  MakeCartPoleChain();
  v1::QueryRegionsResponse all;
  ASSERT_TRUE(Regions(tree_.id, "", &all, 1).ok());
  const int leaves = tree_.result.distill().tree().n_leaves();
  EXPECT_EQ(all.regions_size(), leaves);  // an empty query is the whole space
  int states = 0;
  bool any_pushes_right = false;
  for (const v1::LeafRegion& r : all.regions()) {
    states += r.states_in_leaf();
    any_pushes_right = any_pushes_right || r.action() == 1;
  }
  EXPECT_EQ(states, 300);  // every state of the tree's dataset is in one leaf
  EXPECT_EQ(all.chooses_action(), any_pushes_right);

  v1::QueryRegionsResponse none;
  ExpectStatus(Regions(tree_.id, "Nope > 1", &none), grpc::StatusCode::INVALID_ARGUMENT, {"where"});
  ExpectStatus(Regions(tree_.id, "", &none, 7), grpc::StatusCode::INVALID_ARGUMENT, {"action"});
  ExpectStatus(Regions(logreg_.id, "", &none), grpc::StatusCode::FAILED_PRECONDITION,
               {"regions are a tree's leaves"});
  ExpectStatus(Regions(teacher_.id, "", &none), grpc::StatusCode::INVALID_ARGUMENT, {"id"});

  // A regression tree (continuous actions) has no classification leaves: FAILED_PRECONDITION as
  // artifacts.proto promises, not DATA_LOSS (d8034cd read it as a classification tree).
  const JobRecord pendulum = Teacher("Pendulum-v1", 128);
  const JobRecord regression = Distill(Collect(pendulum.id, 200).id, v1::STUDENT_TREE);
  ExpectStatus(Regions(regression.id, "", &none), grpc::StatusCode::FAILED_PRECONDITION,
               {"regression tree"});
}

TEST_F(ArtifactServiceTest, DownloadArtifactStreamsTheStoredFile) {
  MakeCartPoleChain();
  for (const JobRecord* job : {&teacher_, &dataset_, &tree_}) {
    std::string bytes;
    int64_t total = -1;
    ASSERT_TRUE(Download(job->id, &bytes, &total).ok()) << job->id;
    absl::StatusOr<std::string> stored = artifacts_->ReadBytes(job->id);
    ASSERT_TRUE(stored.ok());
    EXPECT_EQ(bytes, *stored);
    EXPECT_EQ(total, static_cast<int64_t>(stored->size()));
  }
  std::string bytes;
  int64_t total = 0;
  ExpectStatus(Download("j0123456789abcdef", &bytes, &total), grpc::StatusCode::NOT_FOUND, {});
  ExpectStatus(Download("../etc/passwd", &bytes, &total), grpc::StatusCode::INVALID_ARGUMENT,
               {"id"});
}

// The token "s3cret", read as xrld reads --auth-token-file.
TokenAuth SecretAuth(const std::filesystem::path& dir) {
  const std::filesystem::path token = dir / "token";
  {
    std::ofstream out(token);
    out << "s3cret\n";
  }
  std::filesystem::permissions(
      token, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  absl::StatusOr<TokenAuth> auth = TokenAuth::FromFile(token.string());
  EXPECT_TRUE(auth.ok()) << auth.status();
  return auth.ok() ? *auth : TokenAuth();
}

TEST_F(ArtifactServiceTest, EveryRpcNeedsTheTokenWhenOneIsSet) {
  auth_ = SecretAuth(dir_);
  ASSERT_TRUE(auth_.enabled());
  bearer_ = "not the token";
  v1::GetRulesResponse rules;
  EXPECT_EQ(Rules("j0123456789abcdef", "json", &rules).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  v1::ExplainResponse why;
  EXPECT_EQ(Explain("j0123456789abcdef", {0.0f}, &why).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  v1::QueryRegionsResponse regions;
  EXPECT_EQ(Regions("j0123456789abcdef", "", &regions).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  std::string bytes;
  int64_t total = 0;
  EXPECT_EQ(Download("j0123456789abcdef", &bytes, &total).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  v1::Job job;
  EXPECT_EQ(
      UploadCsv("CartPole-v1", "obs_0,obs_1,obs_2,obs_3,action\n0,0,0,0,1\n", &job).error_code(),
      grpc::StatusCode::UNAUTHENTICATED);
  v1::ImportTeacherChunk chunk;
  chunk.set_env_id("CartPole-v1");
  EXPECT_EQ(Upload(std::vector<v1::ImportTeacherChunk>{chunk}, &job).error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
}

TEST_F(ArtifactServiceTest, WithoutATokenOrWithTheRightOneCallsGetThrough) {
  auth_ = SecretAuth(dir_);
  ASSERT_TRUE(auth_.enabled());
  v1::GetRulesResponse rules;
  // No authorization header at all.
  ExpectStatus(Rules("j0123456789abcdef", "json", &rules), grpc::StatusCode::UNAUTHENTICATED,
               {"bearer token"});
  // The right token: the call reaches the handler, which answers for the (unknown) job.
  bearer_ = "s3cret";
  ExpectStatus(Rules("j0123456789abcdef", "json", &rules), grpc::StatusCode::NOT_FOUND, {"id"});
  v1::ExplainResponse why;
  ExpectStatus(Explain("j0123456789abcdef", {0.0f}, &why), grpc::StatusCode::NOT_FOUND, {"id"});
  v1::QueryRegionsResponse regions;
  ExpectStatus(Regions("j0123456789abcdef", "", &regions), grpc::StatusCode::NOT_FOUND, {"id"});
  std::string bytes;
  int64_t total = 0;
  ExpectStatus(Download("j0123456789abcdef", &bytes, &total), grpc::StatusCode::NOT_FOUND, {});
  v1::Job job;
  ASSERT_TRUE(UploadCsv("CartPole-v1", "obs_0,obs_1,obs_2,obs_3,action\n0,0,0,0,1\n", &job).ok());
  EXPECT_EQ(job.kind(), "upload");
  v1::ImportTeacherChunk chunk;
  chunk.set_env_id("CartPole-v1");
  chunk.set_data("not an onnx model");
  ExpectStatus(Upload(std::vector<v1::ImportTeacherChunk>{chunk}, &job),
               grpc::StatusCode::INVALID_ARGUMENT, {});
}

TEST_F(ArtifactServiceTest, UploadDatasetStopsAtTheRowLimit) {
  AdmissionLimits limits;
  limits.max_upload_bytes = kMaxUploadBytes;
  limits.max_dataset_rows = 2;
  StartService(limits);
  v1::Job job;
  ASSERT_TRUE(
      UploadCsv("CartPole-v1", "obs_0,obs_1,obs_2,obs_3,action\n0,0,0,0,1\n0,0,0,0,0\n", &job)
          .ok());
  EXPECT_EQ(job.response().upload().rows(), 2);
  ExpectStatus(UploadCsv("CartPole-v1",
                         "obs_0,obs_1,obs_2,obs_3,action\n0,0,0,0,1\n0,0,0,0,0\n0,0,0,0,1\n", &job),
               grpc::StatusCode::RESOURCE_EXHAUSTED, {"data"});
  // Continuous actions are held to the same limit.
  ExpectStatus(
      UploadCsv("Pendulum-v1", "obs_0,obs_1,obs_2,action\n1,0,0,1\n0,1,0,2\n1,1,0,0\n", &job),
      grpc::StatusCode::RESOURCE_EXHAUSTED, {"data"});
  // A continuous-action dataset needs float actions in range: refused naming the line.
  ExpectStatus(UploadCsv("Pendulum-v1", "obs_0,obs_1,obs_2,action\n1,0,0,x\n", &job),
               grpc::StatusCode::INVALID_ARGUMENT, {"line 2"});
}

TEST_F(ArtifactServiceTest, ImportTeacherRefusesBadStreamsNamingTheField) {
  v1::Job job;
  ExpectStatus(Upload(std::vector<v1::ImportTeacherChunk>{}, &job),
               grpc::StatusCode::INVALID_ARGUMENT, {"env_id: required"});
  v1::ImportTeacherChunk chunk;
  chunk.set_data("x");
  ExpectStatus(Upload(std::vector<v1::ImportTeacherChunk>{chunk}, &job),
               grpc::StatusCode::INVALID_ARGUMENT, {"env_id: required"});
  // Past the upload limit the stream stops at the chunk that passes it.
  chunk.set_env_id("CartPole-v1");
  chunk.set_data(std::string(kMaxUploadBytes / 2 + 1, 'x'));
  v1::ImportTeacherChunk more;
  more.set_data(chunk.data());
  ExpectStatus(Upload(std::vector<v1::ImportTeacherChunk>{chunk, more}, &job),
               grpc::StatusCode::RESOURCE_EXHAUSTED, {"data"});
  // The output kind is one of a closed set.
  teacher_ = Teacher("CartPole-v1", 256);
  v1::GetRulesResponse onnx;
  ASSERT_TRUE(Rules(teacher_.id, "onnx", &onnx).ok());
  chunk.set_data(onnx.data());
  chunk.set_output_kind("histogram");
  ExpectStatus(Upload(std::vector<v1::ImportTeacherChunk>{chunk}, &job),
               grpc::StatusCode::INVALID_ARGUMENT, {"histogram"});
  // Nothing was stored by the refusals but the teacher.
  JobFilter all;
  all.limit = 100;
  EXPECT_EQ(store_->List(all)->jobs.size(), 1u);
}

TEST_F(ArtifactServiceTest, ARegressionTreeHasRulesButNoModelFiles) {
  const JobRecord pendulum = Teacher("Pendulum-v1", 128);
  const JobRecord dataset = Collect(pendulum.id, 200);
  const JobRecord tree = Distill(dataset.id, v1::STUDENT_TREE);
  v1::GetRulesResponse json;
  ASSERT_TRUE(Rules(tree.id, "json", &json).ok());
  EXPECT_EQ(json.format(), "json");
  EXPECT_EQ(nlohmann::json::parse(json.content()).at("env_id"), "Pendulum-v1");
  v1::GetRulesResponse text;
  ASSERT_TRUE(Rules(tree.id, "text", &text).ok());
  EXPECT_FALSE(text.content().empty());
  v1::GetRulesResponse dot;
  ASSERT_TRUE(Rules(tree.id, "dot", &dot).ok());
  EXPECT_THAT(dot.content(), HasSubstr("digraph"));
  EXPECT_TRUE(dot.data().empty());
  v1::GetRulesResponse none;
  for (const char* format : {"onnx", "c"}) {
    ExpectStatus(Rules(tree.id, format, &none), grpc::StatusCode::FAILED_PRECONDITION,
                 {"format", format, "continuous actions", "json, text and dot"});
  }
  // A linear student is refused for its format too (not for having no rules).
  const JobRecord linear = Distill(dataset.id, v1::STUDENT_LINEAR);
  ExpectStatus(Rules(linear.id, "onnx", &none), grpc::StatusCode::FAILED_PRECONDITION,
               {"format", "onnx", "linear", "continuous actions"});
  // A dataset has no rules.
  ExpectStatus(Rules(dataset.id, "onnx", &none), grpc::StatusCode::INVALID_ARGUMENT,
               {"id", "collect", "distill"});
}

TEST_F(ArtifactServiceTest, AGaussianTeacherExportsToOnnxAndImportsBack) {
  const JobRecord pendulum = Teacher("Pendulum-v1", 128);
  v1::GetRulesResponse onnx;
  const grpc::Status r = Rules(pendulum.id, "onnx", &onnx);
  ASSERT_TRUE(r.ok()) << r.error_message();
  EXPECT_EQ(onnx.format(), "onnx");
  ASSERT_FALSE(onnx.data().empty());
  v1::ImportTeacherChunk chunk;
  chunk.set_env_id("Pendulum-v1");
  chunk.set_data(onnx.data());
  v1::Job imported;
  const grpc::Status s = Upload(std::vector<v1::ImportTeacherChunk>{chunk}, &imported);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(imported.spec().teacher_import().output(), "action");
  EXPECT_EQ(imported.spec().teacher_import().output_kind(), "action");
  // The imported export explains the same torque as the teacher.
  const std::vector<float> obs = {0.6f, -0.8f, 1.5f};
  v1::ExplainResponse own;
  v1::ExplainResponse theirs;
  ASSERT_TRUE(Explain(pendulum.id, obs, &own).ok());
  const grpc::Status e = Explain(imported.id(), obs, &theirs);
  ASSERT_TRUE(e.ok()) << e.error_message();
  ASSERT_EQ(own.explanation().action_values_size(), 1);
  ASSERT_EQ(theirs.explanation().action_values_size(), 1);
  EXPECT_NEAR(theirs.explanation().action_values(0), own.explanation().action_values(0), 1e-5);
}

TEST_F(ArtifactServiceTest, ExplainAnswersForContinuousTeachersAndRegressionTrees) {
  const JobRecord pendulum = Teacher("Pendulum-v1", 128);
  const JobRecord tree = Distill(Collect(pendulum.id, 200).id, v1::STUDENT_TREE);
  const std::vector<float> obs = {1.0f, 0.0f, 0.5f};
  v1::ExplainResponse teacher;
  const grpc::Status t = Explain(pendulum.id, obs, &teacher);
  ASSERT_TRUE(t.ok()) << t.error_message();
  v1::ExplainResponse student;
  const grpc::Status s = Explain(tree.id, obs, &student);
  ASSERT_TRUE(s.ok()) << s.error_message();
  // The tree's answer is its path to a leaf; continuous actions have no counterfactuals.
  EXPECT_EQ(teacher.explanation().action_values_size(), 1);  // Pendulum's torque
  ASSERT_TRUE(student.explanation().has_tree());
  EXPECT_LE(student.explanation().tree().path_size(), tree.result.distill().tree().depth());
  EXPECT_EQ(student.explanation().action_values_size(), 1);
  EXPECT_EQ(student.explanation().counterfactuals_size(), 0);
  v1::ExplainResponse none;
  ExpectStatus(Explain(tree.id, {1.0f, 0.0f}, &none), grpc::StatusCode::INVALID_ARGUMENT,
               {"observation"});
  ExpectStatus(Explain(pendulum.id, {1.0f, NAN, 0.0f}, &none), grpc::StatusCode::INVALID_ARGUMENT,
               {"observation"});
}

TEST_F(ArtifactServiceTest, DownloadArtifactOfAJobWithoutOneIsNotFoundNamingWhy) {
  teacher_ = Teacher("CartPole-v1", 256);
  v1::JobSpec spec;
  spec.mutable_evaluate()->set_policy(teacher_.id);
  spec.mutable_evaluate()->set_episodes(1);
  const JobRecord evaluation = Run(spec);
  std::string bytes;
  int64_t total = 0;
  ExpectStatus(Download(evaluation.id, &bytes, &total), grpc::StatusCode::NOT_FOUND,
               {"evaluate, SUCCEEDED", "has no artifact"});
  EXPECT_TRUE(bytes.empty());
}

}  // namespace
}  // namespace xrl::server
