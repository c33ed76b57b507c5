// The dashboard's JSON API over a real manager, store and job kinds (a small CartPole-v1 chain):
// each route's document is checked against the job it shows, and each refusal's HTTP status and
// the parameter it names.
#include "server/http/dashboard_api.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "server/jobs/job_kinds.h"
#include "tests/server/job_test_fixture.h"

namespace xrl::server::http {
namespace {

using server::testing::AwaitDone;
using server::testing::TrainSpec;
using ::testing::HasSubstr;

class DashboardApiTest : public server::testing::JobTest {
 protected:
  void SetUp() override {
    server::testing::JobTest::SetUp();
    StartManager([this](JobKindRegistry* kinds, JobManager* m) {
      jobs::RegisterJobKinds(kinds, m, artifacts_.get(), {.tmp_dir = dir_.string()});
    }).KeepUntilTearDown();
    curves_ = std::make_unique<CurveRecorder>(&manager());
    api_ =
        std::make_unique<DashboardApi>(&manager(), artifacts_.get(), curves_.get(), dir_.string());
    v1::JobSpec train = TrainSpec(5, 512);
    v1::PpoOverrides* config = train.mutable_train()->mutable_config();
    config->set_num_envs(2);
    config->set_n_steps(64);
    config->set_n_epochs(2);
    config->set_batch_size(64);
    teacher_ = Run(train);
    v1::JobSpec collect;
    collect.mutable_collect()->set_teacher(teacher_.id);
    collect.mutable_collect()->set_steps(300);
    dataset_ = Run(collect);
    v1::JobSpec distill;
    distill.mutable_distill()->set_dataset(dataset_.id);
    distill.mutable_distill()->set_student(v1::STUDENT_TREE);
    distill.mutable_distill()->mutable_tree()->set_max_depth(2);
    tree_ = Run(distill);
    distill.mutable_distill()->set_student(v1::STUDENT_LOGREG);
    distill.mutable_distill()->clear_tree();
    logreg_ = Run(distill);
  }
  void TearDown() override {
    api_.reset();
    curves_.reset();
    server::testing::JobTest::TearDown();
  }

  std::unique_ptr<CurveRecorder> curves_;
  std::unique_ptr<DashboardApi> api_;
  JobRecord teacher_, dataset_, tree_, logreg_;
};

// Expects a JSON error reply with `status`, the gRPC code's name and `part` in its message.
void ExpectError(const HttpReply& reply, int status, const std::string& code,
                 const std::string& part) {
  EXPECT_EQ(reply.status, status) << reply.body;
  EXPECT_EQ(reply.content_type, "application/json");
  const nlohmann::json body = nlohmann::json::parse(reply.body, nullptr, false);
  ASSERT_TRUE(body.is_object()) << reply.body;
  EXPECT_EQ(body.value("code", ""), code) << reply.body;
  EXPECT_THAT(body.value("message", ""), HasSubstr(part)) << reply.body;
}

TEST_F(DashboardApiTest, ListJobsFiltersAndPagesAsListJobsDoes) {
  const nlohmann::json all = nlohmann::json::parse(api_->ListJobs({}).body);
  ASSERT_EQ(all.at("jobs").size(), 4u);
  const nlohmann::json distills = nlohmann::json::parse(api_->ListJobs({{"kind", "distill"}}).body);
  ASSERT_EQ(distills.at("jobs").size(), 2u);
  for (const nlohmann::json& job : distills.at("jobs")) EXPECT_EQ(job.at("kind"), "distill");
  // Basic view by default: no result; the full view has it.
  EXPECT_FALSE(all.at("jobs")[0].contains("response"));
  const nlohmann::json full =
      nlohmann::json::parse(api_->ListJobs({{"kind", "train"}, {"view", "full"}}).body);
  EXPECT_EQ(full.at("jobs")[0].at("response").at("train").at("teacher"), teacher_.id);
  const nlohmann::json page = nlohmann::json::parse(api_->ListJobs({{"page_size", "3"}}).body);
  EXPECT_EQ(page.at("jobs").size(), 3u);
  EXPECT_FALSE(page.at("next_page_token").get<std::string>().empty());

  ExpectError(api_->ListJobs({{"kind", "train' OR 1=1"}}), 400, "INVALID_ARGUMENT", "kind");
  ExpectError(api_->ListJobs({{"state", "DONE"}}), 400, "INVALID_ARGUMENT", "state");
  ExpectError(api_->ListJobs({{"parent", "../x"}}), 400, "INVALID_ARGUMENT", "parent");
  ExpectError(api_->ListJobs({{"view", "99"}}), 400, "INVALID_ARGUMENT", "view");
  ExpectError(api_->ListJobs({{"page_size", "ten"}}), 400, "INVALID_ARGUMENT", "page_size");
  ExpectError(api_->ListJobs({{"colour", "red"}}), 400, "INVALID_ARGUMENT",
              "colour: unknown query parameter");
}

TEST_F(DashboardApiTest, GetJobAndCurveShowTheStoredJob) {
  const HttpReply reply = api_->GetJob(teacher_.id, {});
  ASSERT_EQ(reply.status, 200);
  const nlohmann::json job = nlohmann::json::parse(reply.body);
  EXPECT_EQ(job.at("id"), teacher_.id);
  EXPECT_EQ(job.at("state"), "SUCCEEDED");
  // The finished training's curve is its result's.
  const nlohmann::json curve = nlohmann::json::parse(api_->Curve(teacher_.id, {}).body);
  const auto& points = teacher_.result.train().curve();
  ASSERT_EQ(curve.at("curve").size(), static_cast<size_t>(points.size()));
  for (int i = 0; i < points.size(); ++i) {
    EXPECT_EQ(curve["curve"][i].at("timesteps"), points[i].timesteps());
    EXPECT_EQ(curve["curve"][i].at("mean_return"), points[i].mean_return());
  }
  // Other kinds have an empty curve.
  EXPECT_EQ(nlohmann::json::parse(api_->Curve(tree_.id, {}).body).at("curve").size(), 0u);

  ExpectError(api_->GetJob("j0123456789abcdef", {}), 404, "NOT_FOUND", "j0123456789abcdef");
  ExpectError(api_->GetJob("nope", {}), 400, "INVALID_ARGUMENT", "id");
  ExpectError(api_->GetJob(teacher_.id, {{"view", "all"}}), 400, "INVALID_ARGUMENT", "view");
  ExpectError(api_->Curve(teacher_.id, {{"x", "1"}}), 400, "INVALID_ARGUMENT", "x");
}

TEST_F(DashboardApiTest, AFinishedCurveStartsOnceAnEpisodeHasEnded) {
  // MountainCar-v0 with 2 envs and 64-step rollouts: no episode ends before each env's 200th
  // step (400 timesteps), so the first three iterations have no mean return to plot.
  v1::JobSpec train = TrainSpec(7, 1024, "MountainCar-v0");
  v1::PpoOverrides* config = train.mutable_train()->mutable_config();
  config->set_num_envs(2);
  config->set_n_steps(64);
  config->set_n_epochs(1);
  config->set_batch_size(64);
  const JobRecord done = Run(train);
  const nlohmann::json curve = nlohmann::json::parse(api_->Curve(done.id, {}).body).at("curve");
  ASSERT_FALSE(curve.empty());
  EXPECT_EQ(curve.front().at("timesteps"), 512) << curve.dump();
  for (const nlohmann::json& p : curve) EXPECT_LT(p.at("mean_return").get<double>(), -199.0);
}

TEST_F(DashboardApiTest, EnvsListsFeatureAndActionNames) {
  const HttpReply reply = api_->Envs({});
  ASSERT_EQ(reply.status, 200) << reply.body;
  const nlohmann::json body = nlohmann::json::parse(reply.body);
  bool found = false;
  for (const nlohmann::json& env : body.at("environments")) {
    if (env.at("id") != "CartPole-v1") continue;
    found = true;
    EXPECT_EQ(env.at("observation_names")[1], "Cart Velocity") << env.dump();
    EXPECT_EQ(env.at("action_names").size(), 2u);
  }
  EXPECT_TRUE(found) << reply.body;
  ExpectError(api_->Envs({{"x", "1"}}), 400, "INVALID_ARGUMENT", "x");
}

TEST_F(DashboardApiTest, RulesAndTreePicturesOfTrees) {
  const HttpReply text = api_->Rules(tree_.id, {{"format", "text"}});
  ASSERT_EQ(text.status, 200) << text.body;
  EXPECT_EQ(nlohmann::json::parse(text.body).at("format"), "text");
  const HttpReply svg = api_->TreeSvg(tree_.id, {});
  ASSERT_EQ(svg.status, 200) << svg.body;
  EXPECT_EQ(svg.content_type, "image/svg+xml");
  EXPECT_THAT(svg.body, HasSubstr("<svg"));
  ExpectError(api_->Rules(tree_.id, {{"format", "onnx"}}), 400, "INVALID_ARGUMENT", "format");
  ExpectError(api_->Rules(logreg_.id, {}), 409, "FAILED_PRECONDITION", "no rules");
  ExpectError(api_->TreeSvg(logreg_.id, {}), 409, "FAILED_PRECONDITION", "no rules");
  ExpectError(api_->Rules("j0123456789abcdef", {}), 404, "NOT_FOUND", "id");
}

TEST_F(DashboardApiTest, ReportIsOnlyForSucceededPipelines) {
  ExpectError(api_->Report(tree_.id, {}), 409, "FAILED_PRECONDITION", "not a SUCCEEDED pipeline");
  ExpectError(api_->Report("j0123456789abcdef", {}), 404, "NOT_FOUND", "j0123456789abcdef");
}

TEST_F(DashboardApiTest, ExplainTakesAnExplainRequestAsJson) {
  const std::string body = R"({"id": ")" + tree_.id + R"(", "observation": [0, 0.1, 0.02, -0.3]})";
  const HttpReply reply = api_->Explain(body);
  ASSERT_EQ(reply.status, 200) << reply.body;
  const nlohmann::json why = nlohmann::json::parse(reply.body);
  EXPECT_EQ(why.at("explanation").at("tree").at("path").size(),
            static_cast<size_t>(tree_.result.distill().tree().depth()));
  ExpectError(api_->Explain("{"), 400, "INVALID_ARGUMENT", "body");
  ExpectError(api_->Explain(R"({"id": "x", "colour": 1})"), 400, "INVALID_ARGUMENT", "body");
  ExpectError(api_->Explain(R"({"id": ")" + tree_.id + R"(", "observation": [1]})"), 400,
              "INVALID_ARGUMENT", "observation");
}

TEST(ErrorReplyTest, MapsEveryCodeItNamesToItsHttpStatus) {
  const std::pair<grpc::StatusCode, int> cases[] = {{grpc::StatusCode::INVALID_ARGUMENT, 400},
                                                    {grpc::StatusCode::OUT_OF_RANGE, 400},
                                                    {grpc::StatusCode::NOT_FOUND, 404},
                                                    {grpc::StatusCode::FAILED_PRECONDITION, 409},
                                                    {grpc::StatusCode::UNAUTHENTICATED, 401},
                                                    {grpc::StatusCode::PERMISSION_DENIED, 403},
                                                    {grpc::StatusCode::RESOURCE_EXHAUSTED, 429},
                                                    {grpc::StatusCode::UNAVAILABLE, 503},
                                                    {grpc::StatusCode::UNIMPLEMENTED, 501},
                                                    {grpc::StatusCode::DATA_LOSS, 500},
                                                    {grpc::StatusCode::INTERNAL, 500}};
  for (const auto& [code, http] : cases) {
    EXPECT_EQ(ErrorReply(grpc::Status(code, "m")).status, http) << code;
  }
  const HttpReply reply = ErrorReply(grpc::Status(grpc::StatusCode::DATA_LOSS, "bad \"row\""));
  EXPECT_EQ(nlohmann::json::parse(reply.body),
            nlohmann::json({{"code", "DATA_LOSS"}, {"message", "bad \"row\""}}));
}

}  // namespace
}  // namespace xrl::server::http
