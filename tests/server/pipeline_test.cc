// The pipeline kind through a real manager, with the real kinds on tiny budgets (some replaced by
// fakes to fail, block or count).
#include <gmock/gmock.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <atomic>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/export/teacher_export.h"
#include "core/rl/gaussian_ppo_teacher.h"
#include "core/rl/ppo_teacher.h"
#include "core/util/base64.h"
#include "server/jobs/job_kinds.h"
#include "server/upload_job.h"
#include "tests/server/job_test_fixture.h"

namespace xrl::server {
namespace {

using testing::AwaitDone;
using testing::AwaitTrue;
using ::testing::HasSubstr;

// One environment, tiny budgets: train, collect, the teacher's evaluation and three students
// (trees of depth 1 and 2, a logistic regression), each distilled and evaluated: 9 children.
v1::JobSpec TinyPipeline() {
  v1::JobSpec spec;
  v1::PipelineSpec* p = spec.mutable_pipeline();
  p->add_env_ids("CartPole-v1");
  p->set_seed(1);
  p->set_timesteps(2048);
  p->set_steps(400);
  p->set_episodes(3);
  p->add_depths(1);
  p->add_depths(2);
  return spec;
}

using RunFn = std::function<absl::StatusOr<JobOutput>(const JobRecord&, JobContext&)>;

class PipelineTest : public testing::JobTest {
 protected:
  // The real kinds, those in `fakes` replaced (each made anew for every manager started).
  using Fakes = std::map<std::string, std::function<JobKind()>>;
  // Hold the scope: fakes may use the test's locals.
  ManagerScope Start(Fakes fakes = {}) {
    return StartManager([this, fakes](JobKindRegistry* kinds, JobManager* m) {
      jobs::RegisterJobKinds(kinds, m, artifacts_.get(), {.tmp_dir = dir_.string()});
      for (const auto& [name, make] : fakes) kinds->Add(make());
    });
  }

  // The real kind `name` (its validation) with the run `wrap` makes of its real run.
  JobKind Wrapped(const std::string& name, const std::function<RunFn(RunFn)>& wrap) {
    JobKindRegistry real;
    jobs::RegisterJobKinds(&real, nullptr, artifacts_.get(), {});
    JobKind kind = *real.Find(*FindJobKind(name));
    kind.run = wrap(kind.run);
    return kind;
  }
  JobKind Replaced(const std::string& name, RunFn run) {
    return Wrapped(name, [run](const RunFn&) { return run; });
  }

  JobRecord Submit(const v1::JobSpec& spec) {
    absl::StatusOr<JobRecord> job = manager().Submit(spec);
    EXPECT_TRUE(job.ok()) << job.status();
    return job.ok() ? *job : JobRecord{};
  }

  // An "import" job of a teacher trained for `env_id` on `timesteps` steps and exported to ONNX
  // (TeacherToOnnx), as ArtifactService.ImportTeacher stores it.
  JobRecord ImportedTeacher(const std::string& env_id, int64_t timesteps) {
    v1::JobSpec train;
    train.mutable_train()->set_env_id(env_id);
    train.mutable_train()->set_timesteps(timesteps);
    const JobRecord trained = AwaitDone(manager(), Submit(train).id, std::chrono::seconds(60));
    EXPECT_EQ(trained.state, v1::SUCCEEDED) << trained.error;
    absl::StatusOr<nlohmann::json> saved = artifacts_->Read(trained.id);
    EXPECT_TRUE(saved.ok()) << saved.status();
    if (!saved.ok()) return {};
    absl::StatusOr<std::string> bytes =
        env_id == "Pendulum-v1" ? exports::TeacherToOnnx(*rl::GaussianPpoTeacher::FromJson(*saved))
                                : exports::TeacherToOnnx(*rl::PpoTeacher::FromJson(*saved));
    EXPECT_TRUE(bytes.ok()) << bytes.status();
    v1::ImportTeacherChunk first;
    first.set_env_id(env_id);
    absl::StatusOr<UploadJob> upload = TeacherImportJob(first, bytes.value_or(""));
    EXPECT_TRUE(upload.ok()) << upload.status();
    if (!upload.ok()) return {};
    absl::StatusOr<JobRecord> job = manager().AddFinished(upload->spec, upload->output);
    EXPECT_TRUE(job.ok()) << job.status();
    return job.value_or(JobRecord{});
  }

  std::vector<JobRecord> Children(const std::string& parent) {
    JobFilter filter;
    filter.parent = parent;
    filter.full = true;
    filter.limit = 1000;
    absl::StatusOr<JobPage> page = manager().List(filter);
    EXPECT_TRUE(page.ok()) << page.status();
    return page.ok() ? page->jobs : std::vector<JobRecord>{};
  }
};

TEST_F(PipelineTest, TheSpecGetsItsDefaults) {
  const auto manager_scope = Start();
  v1::JobSpec spec;
  spec.mutable_pipeline()->add_env_ids("Acrobot-v1");
  const absl::StatusOr<ValidatedSpec> v = manager().Validate(spec);
  ASSERT_TRUE(v.ok()) << v.status();
  const v1::PipelineSpec& p = v->spec.pipeline();
  EXPECT_EQ(std::vector<int>(p.depths().begin(), p.depths().end()), (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(p.steps(), 10000);
  EXPECT_EQ(p.episodes(), 100);
  EXPECT_FALSE(p.has_timesteps());  // each preset's
  EXPECT_TRUE(p.has_logreg());
  EXPECT_TRUE(p.logreg());
  ASSERT_EQ(p.methods_size(), 1);
  EXPECT_EQ(p.methods(0), v1::METHOD_BC);
  EXPECT_TRUE(v->refs.empty());
  // METHOD_UNSPECIFIED is stored as the method it means.
  spec.mutable_pipeline()->add_methods(v1::METHOD_UNSPECIFIED);
  spec.mutable_pipeline()->add_methods(v1::METHOD_VIPER);
  const v1::PipelineSpec q = manager().Validate(spec)->spec.pipeline();
  ASSERT_EQ(q.methods_size(), 2);
  EXPECT_EQ(q.methods(0), v1::METHOD_BC);
  EXPECT_EQ(q.methods(1), v1::METHOD_VIPER);
}

TEST_F(PipelineTest, BadSpecsNameTheField) {
  const auto manager_scope = Start();
  std::vector<std::pair<std::function<void(v1::PipelineSpec*)>, std::string>> cases = {
      {[](v1::PipelineSpec* p) { p->clear_env_ids(); }, "pipeline.env_ids"},
      {[](v1::PipelineSpec* p) { p->add_env_ids("Pong-v5"); }, "pipeline.env_ids"},
      {[](v1::PipelineSpec* p) { p->add_env_ids("CartPole-v1"); }, "listed twice"},
      {[](v1::PipelineSpec* p) { p->add_depths(0); }, "pipeline.depths"},
      {[](v1::PipelineSpec* p) { p->add_depths(33); }, "pipeline.depths"},
      {[](v1::PipelineSpec* p) { p->add_depths(2); }, "pipeline.depths"},
      {[](v1::PipelineSpec* p) { p->set_episodes(0); }, "pipeline.episodes"},
      {[](v1::PipelineSpec* p) { p->set_steps(0); }, "pipeline.steps"},
      {[](v1::PipelineSpec* p) { p->set_timesteps(0); }, "pipeline.timesteps"},
      {[](v1::PipelineSpec* p) { p->set_command(std::string(1001, 'x')); }, "pipeline.command"},
      {[](v1::PipelineSpec* p) {
         p->add_methods(v1::METHOD_BC);
         p->add_methods(v1::METHOD_UNSPECIFIED);
       },
       "pipeline.methods"},
      {[](v1::PipelineSpec* p) { p->add_methods(static_cast<v1::Method>(42)); },
       "pipeline.methods"},
  };
  for (const auto& [change, field] : cases) {
    v1::JobSpec spec = TinyPipeline();
    change(spec.mutable_pipeline());
    const absl::Status s = manager().Validate(spec).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << field << ": " << s;
    EXPECT_THAT(std::string(s.message()), HasSubstr(field)) << s;
  }
}

TEST_F(PipelineTest, RunsEveryChildAndStoresTheReport) {
  const auto manager_scope = Start();
  const JobRecord pipeline = AwaitDone(manager(), Submit(TinyPipeline()).id);
  ASSERT_EQ(pipeline.state, v1::SUCCEEDED) << pipeline.error;
  EXPECT_EQ(pipeline.progress, 1.0);

  const std::vector<JobRecord> children = Children(pipeline.id);
  ASSERT_EQ(children.size(), 9u);
  std::map<std::string, int> kinds;
  std::map<std::string, std::string> kind_of;
  for (const JobRecord& c : children) {
    EXPECT_EQ(c.state, v1::SUCCEEDED) << c.id;
    EXPECT_EQ(c.parent, pipeline.id);
    ++kinds[JobKindName(c.kind)];
    kind_of[c.id] = JobKindName(c.kind);
  }
  EXPECT_EQ(kinds, (std::map<std::string, int>{
                       {"train", 1}, {"collect", 1}, {"distill", 3}, {"evaluate", 4}}));

  const v1::PipelineResult& r = pipeline.result.pipeline();
  EXPECT_EQ(r.report(), pipeline.id);
  ASSERT_FALSE(r.files().empty());
  EXPECT_EQ(r.files(0), "index.html");
  EXPECT_GT(r.wall_seconds(), 0.0);
  ASSERT_EQ(r.children_size(), 9);
  for (const v1::PipelineChild& c : r.children()) {
    EXPECT_EQ(c.state(), v1::SUCCEEDED);
    EXPECT_EQ(kind_of[c.id()], c.kind()) << c.role();
    EXPECT_THAT(c.role(), ::testing::StartsWith("CartPole-v1/" + c.kind()));
  }
  ASSERT_EQ(r.envs_size(), 1);
  const v1::PipelineEnvResult& env = r.envs(0);
  EXPECT_EQ(env.env_id(), "CartPole-v1");
  EXPECT_EQ(env.teacher_timesteps(), 2048);
  EXPECT_EQ(env.dataset_rows(), 400);
  ASSERT_EQ(env.agents_size(), 4);
  const std::vector<std::string> names = {"teacher", "tree-d1", "tree-d2", "logreg"};
  for (int i = 0; i < 4; ++i) {
    const v1::AgentResult& a = env.agents(i);
    EXPECT_EQ(a.name(), names[i]);
    EXPECT_EQ(a.env_id(), "CartPole-v1");
    EXPECT_EQ(a.episodes(), 3);
    EXPECT_GE(a.mean_return(), 8.0);  // a CartPole episode never ends before step 8
    EXPECT_LE(a.mean_return(), 500.0);
    EXPECT_EQ(kind_of[a.model_job()], i == 0 ? "train" : "distill") << a.name();
    EXPECT_EQ(kind_of[a.evaluate_job()], "evaluate") << a.name();
    EXPECT_EQ(a.has_fidelity(), i > 0) << a.name();
    EXPECT_EQ(a.method(), i == 0 ? v1::METHOD_UNSPECIFIED : v1::METHOD_BC);
  }
  EXPECT_EQ(env.agents(0).label(), "PPO teacher");
  EXPECT_EQ(env.agents(1).max_depth(), 1);
  EXPECT_LE(env.agents(1).n_leaves(), 2);
  EXPECT_GE(env.agents(1).n_leaves(), 1);
  EXPECT_EQ(env.agents(2).max_depth(), 2);
  EXPECT_LE(env.agents(2).n_leaves(), 4);
  EXPECT_EQ(pipeline.metrics.pipeline().agents_size(), 4);

  // The report bundle is the pipeline's artifact.
  absl::StatusOr<nlohmann::json> bundle = artifacts_->Read(pipeline.id);
  ASSERT_TRUE(bundle.ok()) << bundle.status();
  EXPECT_EQ((*bundle)["format"], "xrl.report_bundle");
  ASSERT_EQ((*bundle)["files"].size(), static_cast<size_t>(r.files_size()));
  ASSERT_EQ((*bundle)["files"][0]["path"], "index.html");
  const absl::StatusOr<std::string> html =
      util::Base64Decode((*bundle)["files"][0]["base64"].get<std::string>());
  ASSERT_TRUE(html.ok());
  EXPECT_THAT(*html, HasSubstr("CartPole-v1"));
  // The children's artifacts are still needed by one another: the teacher cannot go.
  EXPECT_EQ(manager().Delete(env.agents(0).model_job()).code(),
            absl::StatusCode::kFailedPrecondition);
}

// MountainCar-v0 at depth 2 by bc and tune, small tuning budgets: the tuned tree's rows, both of
// its starts (the exhaustive grid applies at depth 2), the gap in the report, and the same tree
// from the same distill spec again.
TEST_F(PipelineTest, TunedTreesGetTheirRowsStartsAndGap) {
  const auto manager_scope = Start();
  v1::JobSpec spec;
  v1::PipelineSpec* p = spec.mutable_pipeline();
  p->add_env_ids("MountainCar-v0");
  p->set_timesteps(2048);
  p->set_steps(400);
  p->set_episodes(3);
  p->add_depths(2);
  p->set_logreg(false);
  p->add_methods(v1::METHOD_BC);
  p->add_methods(v1::METHOD_TUNE);
  p->mutable_tune()->set_search_episodes(4);
  p->mutable_tune()->set_budget(30);
  p->mutable_tune()->set_exhaustive_grid(4);
  const JobRecord pipeline = AwaitDone(manager(), Submit(spec).id, std::chrono::seconds(120));
  ASSERT_EQ(pipeline.state, v1::SUCCEEDED) << pipeline.error;
  const v1::TuneOptions& stored = pipeline.spec.pipeline().tune();
  EXPECT_EQ(stored.budget(), 30);
  EXPECT_EQ(stored.exhaustive_grid(), 4);
  EXPECT_TRUE(stored.has_round_digits());  // every field set

  const std::vector<JobRecord> children = Children(pipeline.id);
  EXPECT_EQ(children.size(), 7u);  // train, collect, 2 distill, 3 evaluate
  const JobRecord* tuned_job = nullptr;
  for (const JobRecord& c : children) {
    if (c.kind == JobKindId::kDistill && c.spec.distill().method() == v1::METHOD_TUNE)
      tuned_job = &c;
  }
  ASSERT_NE(tuned_job, nullptr);
  EXPECT_TRUE(
      google::protobuf::util::MessageDifferencer::Equals(tuned_job->spec.distill().tune(), stored));
  const v1::TuneFigures& figures = tuned_job->result.distill().tune();
  ASSERT_EQ(figures.starts_size(), 2);
  EXPECT_EQ(figures.starts(0).kind(), "imitation");
  EXPECT_EQ(figures.starts(1).kind(), "exhaustive_grid");
  bool winner_listed = false;
  for (const v1::TuneStart& s : figures.starts()) {
    EXPECT_LE(s.evaluations(), 30);
    EXPECT_GE(s.search_return(), s.start_search_return());
    EXPECT_LE(s.search_return(), figures.search_return());
    winner_listed = winner_listed ||
                    (s.kind() == figures.start() && s.search_return() == figures.search_return());
  }
  EXPECT_TRUE(winner_listed) << figures.start();
  EXPECT_GT(figures.start_tree().nodes_size(), 0);

  const v1::PipelineEnvResult& env = pipeline.result.pipeline().envs(0);
  const v1::AgentResult* tuned = nullptr;
  std::vector<std::string> names;
  for (const v1::AgentResult& a : env.agents()) {
    names.push_back(a.name());
    if (a.name() == "tune-tree-d2") tuned = &a;
  }
  EXPECT_EQ(names, (std::vector<std::string>{"teacher", "tree-d2", "tune-tree-d2"}));
  ASSERT_NE(tuned, nullptr);
  EXPECT_EQ(tuned->method(), v1::METHOD_TUNE);
  EXPECT_EQ(tuned->model_job(), tuned_job->id);
  ASSERT_TRUE(tuned->has_search_return());
  EXPECT_EQ(tuned->search_return(), figures.search_return());
  EXPECT_EQ(tuned->episodes(), 3);

  // The report's "Return tuning" table shows the gap, search - evaluation.
  absl::StatusOr<nlohmann::json> bundle = artifacts_->Read(pipeline.id);
  ASSERT_TRUE(bundle.ok()) << bundle.status();
  const absl::StatusOr<std::string> html =
      util::Base64Decode((*bundle)["files"][0]["base64"].get<std::string>());
  ASSERT_TRUE(html.ok());
  EXPECT_THAT(*html, HasSubstr("<h3>Return tuning</h3>"));
  EXPECT_THAT(*html, HasSubstr("gap (search - evaluation)"));
  const bool from_grid = figures.start() == "exhaustive_grid";
  EXPECT_EQ(
      html->find("started instead from the exhaustive depth-2 grid search") != std::string::npos,
      from_grid);
  EXPECT_THAT(*html, HasSubstr(absl::StrFormat("<td class=\"num\">%.1f</td>",
                                               tuned->search_return() - tuned->mean_return())));
  // The winning start and its search return before tuning, from the tune's own figures.
  EXPECT_THAT(*html, HasSubstr(absl::StrFormat("<td>%s</td><td class=\"num\">%.1f</td>",
                                               from_grid ? "exhaustive grid" : "bc tree",
                                               figures.start_search_return())));
  EXPECT_THAT(*html, HasSubstr("bc tree (evaluation)"));

  // Determinism: the same distill spec gives the same tree and the same winning start.
  v1::JobSpec again;
  *again.mutable_distill() = tuned_job->spec.distill();
  again.mutable_distill()->clear_env_id();
  again.mutable_distill()->clear_teacher();
  const JobRecord repeat = AwaitDone(manager(), Submit(again).id);
  ASSERT_EQ(repeat.state, v1::SUCCEEDED) << repeat.error;
  EXPECT_EQ(repeat.result.distill().tune().start(), figures.start());
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(
      repeat.result.distill().tree(), tuned_job->result.distill().tree()));

  // pipeline.tune is checked, and only allowed with METHOD_TUNE.
  v1::JobSpec bad = spec;
  bad.mutable_pipeline()->mutable_tune()->set_budget(0);
  absl::StatusOr<ValidatedSpec> v = manager().Validate(bad);
  ASSERT_EQ(v.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(v.status().message(), HasSubstr("pipeline.tune"));
  EXPECT_THAT(v.status().message(), HasSubstr("budget"));
  bad = spec;
  bad.mutable_pipeline()->clear_methods();
  v = manager().Validate(bad);
  ASSERT_EQ(v.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(v.status().message(), HasSubstr("pipeline.tune"));
}

TEST_F(PipelineTest, QEstimatorIsOnlyForViperChildren) {
  const auto manager_scope = Start();
  v1::JobSpec spec = TinyPipeline();
  spec.mutable_pipeline()->set_q_estimator(v1::Q_ESTIMATOR_ROLLOUT);
  absl::StatusOr<ValidatedSpec> v = manager().Validate(spec);
  ASSERT_EQ(v.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(v.status().message(), HasSubstr("pipeline.q_estimator"));
  EXPECT_THAT(v.status().message(), HasSubstr("METHOD_VIPER"));
  spec.mutable_pipeline()->add_methods(v1::METHOD_VIPER);
  v = manager().Validate(spec);
  ASSERT_TRUE(v.ok()) << v.status();
  spec.mutable_pipeline()->set_q_estimator(static_cast<v1::QEstimator>(42));
  v = manager().Validate(spec);
  ASSERT_EQ(v.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(v.status().message(), HasSubstr("pipeline.q_estimator: unknown value 42"));
}

TEST_F(PipelineTest, AFailedChildFailsThePipelineAndNamesItsRole) {
  const auto manager_scope =
      Start({{"evaluate", [this] {
                return Replaced("evaluate", [](const JobRecord&, JobContext&) {
                  return absl::StatusOr<v1::JobResult>(absl::InternalError("evaluation exploded"));
                });
              }}});
  const JobRecord pipeline = AwaitDone(manager(), Submit(TinyPipeline()).id);
  EXPECT_EQ(pipeline.state, v1::FAILED);
  EXPECT_THAT(pipeline.error, HasSubstr("CartPole-v1/evaluate/"));
  EXPECT_THAT(pipeline.error, HasSubstr("evaluation exploded"));
  // Nothing is left waiting in the queue or running.
  for (const JobRecord& c : Children(pipeline.id)) {
    EXPECT_TRUE(AwaitDone(manager(), c.id).done()) << c.id;
  }
}

TEST_F(PipelineTest, CancellingThePipelineCancelsItsChildren) {
  std::atomic<int> training{0};
  const auto manager_scope =
      Start({{"train", [&] {
                return Replaced("train", [&](const JobRecord&, JobContext& ctx) {
                  ++training;
                  while (!ctx.cancel.cancelled()) {
                    std::this_thread::sleep_for(std::chrono::milliseconds(2));
                  }
                  return absl::StatusOr<v1::JobResult>(absl::CancelledError("stopped"));
                });
              }}});
  v1::JobSpec spec;
  for (const char* env : {"CartPole-v1", "MountainCar-v0", "Acrobot-v1"}) {
    spec.mutable_pipeline()->add_env_ids(env);
  }
  const std::string id = Submit(spec).id;
  // Three trainings submitted, two of them running (two workers), one queued.
  ASSERT_TRUE(AwaitTrue([&] { return training.load() == 2 && Children(id).size() == 3; }));
  ASSERT_TRUE(manager().Cancel(id).ok());
  EXPECT_EQ(AwaitDone(manager(), id).state, v1::CANCELLED);
  const std::vector<JobRecord> children = Children(id);
  ASSERT_EQ(children.size(), 3u);
  for (const JobRecord& c : children) {
    EXPECT_EQ(c.kind, JobKindId::kTrain);
    EXPECT_EQ(AwaitDone(manager(), c.id).state, v1::CANCELLED) << c.id;
  }
  EXPECT_EQ(training.load(), 2);  // the queued one never started
}

TEST_F(PipelineTest, AfterARestartItReusesTheChildrenItHad) {
  std::atomic<int> trainings{0};
  std::atomic<bool> hold_collect{true};
  const auto manager_scope =
      Start({{"train",
              [&] {
                return Wrapped("train", [&](RunFn real) -> RunFn {
                  return [&trainings, real](const JobRecord& job, JobContext& ctx) {
                    ++trainings;
                    return real(job, ctx);
                  };
                });
              }},
             {"collect", [&] {
                return Wrapped("collect", [&](RunFn real) -> RunFn {
                  return [&hold_collect, real](const JobRecord& job,
                                               JobContext& ctx) -> absl::StatusOr<JobOutput> {
                    while (hold_collect.load()) {
                      if (ctx.cancel.cancelled()) return absl::CancelledError("stopped");
                      std::this_thread::sleep_for(std::chrono::milliseconds(2));
                    }
                    return real(job, ctx);
                  };
                });
              }}});
  const std::string id = Submit(TinyPipeline()).id;
  // Once the teacher is trained and the dataset is being collected, the server stops.
  std::string train_id, collect_id;
  ASSERT_TRUE(AwaitTrue([&] {
    for (const JobRecord& c : Children(id)) {
      if (c.kind == JobKindId::kTrain && c.state == v1::SUCCEEDED) train_id = c.id;
      if (c.kind == JobKindId::kCollect && c.state == v1::RUNNING) collect_id = c.id;
    }
    return !train_id.empty() && !collect_id.empty();
  }));
  StopManager();
  EXPECT_EQ(store_->Get(id, false)->state, v1::RUNNING);  // to be resumed
  EXPECT_EQ(store_->Get(collect_id, false)->state, v1::RUNNING);

  // The collect runs again only once the resumed pipeline has looked at its children (see
  // JobManagerTest.AFinishedJobIsNeverReadAsRunningAgain for why it must not end meanwhile).
  Restart();
  ASSERT_TRUE(AwaitTrue([&] {
    const absl::StatusOr<JobRecord> p = manager().Get(id);
    return p.ok() && p->state == v1::RUNNING && p->metrics.pipeline().children_size() >= 2;
  }));
  hold_collect = false;
  const JobRecord pipeline = AwaitDone(manager(), id);
  ASSERT_EQ(pipeline.state, v1::SUCCEEDED) << pipeline.error;
  EXPECT_EQ(trainings.load(), 1);  // the teacher was not trained again
  const v1::PipelineEnvResult& env = pipeline.result.pipeline().envs(0);
  EXPECT_EQ(env.agents(0).model_job(), train_id);
  const std::vector<JobRecord> children = Children(id);
  EXPECT_EQ(children.size(), 9u);
  int collects = 0;
  for (const JobRecord& c : children) {
    if (c.kind != JobKindId::kCollect) continue;
    ++collects;
    EXPECT_EQ(c.id, collect_id);  // the interrupted one ran again under its id
    EXPECT_EQ(c.lease_epoch, 2);
  }
  EXPECT_EQ(collects, 1);
}

// Continuous-action environments beside a discrete one, by bc and DAgger, on tiny budgets:
// regression trees and the linear student, compared with the teacher by action MAE and R^2 (no
// agreement rate), and the report's continuous table and policy maps.
TEST_F(PipelineTest, ContinuousEnvironmentsMixWithDiscreteOnes) {
  const auto manager_scope = Start();
  v1::JobSpec spec;
  v1::PipelineSpec* p = spec.mutable_pipeline();
  for (const char* env : {"MountainCar-v0", "Pendulum-v1", "MountainCarContinuous-v0"}) {
    p->add_env_ids(env);
  }
  p->set_timesteps(2048);
  p->set_steps(400);
  p->set_episodes(2);
  p->add_depths(1);
  p->add_depths(2);
  p->add_methods(v1::METHOD_BC);
  p->add_methods(v1::METHOD_DAGGER);
  const JobRecord pipeline = AwaitDone(manager(), Submit(spec).id, std::chrono::seconds(120));
  ASSERT_EQ(pipeline.state, v1::SUCCEEDED) << pipeline.error;
  // Per environment: train, collect, the teacher's evaluation, and 6 students (trees d1, d2 and
  // the linear model, by each method) distilled and evaluated.
  EXPECT_EQ(Children(pipeline.id).size(), 3u * 15u);

  const v1::PipelineResult& r = pipeline.result.pipeline();
  ASSERT_EQ(r.envs_size(), 3);
  const std::vector<std::string> discrete = {"teacher",      "tree-d1",        "tree-d2",
                                             "logreg",       "dagger-tree-d1", "dagger-tree-d2",
                                             "dagger-logreg"};
  for (const v1::PipelineEnvResult& env : r.envs()) {
    const bool continuous = env.env_id() != "MountainCar-v0";
    ASSERT_EQ(env.agents_size(), 7) << env.env_id();
    for (int i = 0; i < 7; ++i) {
      const v1::AgentResult& a = env.agents(i);
      std::string name = discrete[i];
      if (continuous && name.ends_with("logreg")) name.replace(name.size() - 6, 6, "linear");
      EXPECT_EQ(a.name(), name) << env.env_id();
      if (i == 0) {
        EXPECT_FALSE(a.has_fidelity() || a.has_action_mae()) << env.env_id();
        continue;
      }
      EXPECT_EQ(a.has_fidelity(), !continuous) << env.env_id() << " " << name;
      EXPECT_EQ(a.has_train_accuracy(), !continuous) << env.env_id() << " " << name;
      EXPECT_EQ(a.has_action_mae(), continuous) << env.env_id() << " " << name;
      EXPECT_EQ(a.has_train_mae(), continuous) << env.env_id() << " " << name;
      if (continuous) {
        EXPECT_GE(a.action_mae(), 0.0) << name;
        EXPECT_LE(a.action_mae(), 4.0) << name;  // Pendulum's torque spans 4 N m
        EXPECT_LE(a.action_r_squared(), 1.0) << name;
        EXPECT_LE(a.train_r_squared(), 1.0) << name;
      }
      if (name.find("tree-d") != std::string::npos) {
        EXPECT_GE(a.n_leaves(), 1) << name;
        EXPECT_LE(a.n_leaves(), 1 << a.max_depth()) << name;
      }
    }
    EXPECT_EQ(env.agents(3).label(), continuous ? "linear regression" : "logistic regression");
    EXPECT_EQ(env.agents(6).label(),
              continuous ? "DAgger linear regression" : "DAgger logistic regression");
  }

  // The report: a continuous table per continuous environment, policy maps, regression rules.
  absl::StatusOr<nlohmann::json> bundle = artifacts_->Read(pipeline.id);
  ASSERT_TRUE(bundle.ok()) << bundle.status();
  std::map<std::string, std::string> files;
  for (const nlohmann::json& f : (*bundle)["files"]) {
    absl::StatusOr<std::string> content = util::Base64Decode(f["base64"].get<std::string>());
    ASSERT_TRUE(content.ok());
    files[f["path"].get<std::string>()] = *std::move(content);
  }
  for (const char* slug : {"mountaincar-v0", "pendulum-v1", "mountaincarcontinuous-v0"}) {
    for (const char* method : {"bc", "dagger"}) {
      for (const char* ext : {".svg", ".png", ".gp"}) {
        const std::string path = absl::StrCat("figures/", slug, "-policy-map-", method, ext);
        ASSERT_TRUE(files.contains(path)) << path;
        EXPECT_GT(files[path].size(), 1000u) << path;
      }
    }
  }
  EXPECT_THAT(files["figures/pendulum-v1-policy-map-bc.gp"], HasSubstr("tree d2"));
  EXPECT_THAT(files["rules/pendulum-v1-tree-d2.txt"], HasSubstr("Torque = "));
  EXPECT_THAT(files["rules/mountaincarcontinuous-v0-tree-d1.txt"], HasSubstr("Force = "));
  EXPECT_TRUE(files.contains("figures/pendulum-v1-linear-weights.svg"));
  const std::string& html = files["index.html"];
  const size_t pendulum = html.find("<section id=\"pendulum-v1\">");
  ASSERT_NE(pendulum, std::string::npos);
  const std::string section = html.substr(pendulum, html.find("</section>", pendulum) - pendulum);
  EXPECT_THAT(section, HasSubstr("action MAE (on-policy)"));
  EXPECT_THAT(section, HasSubstr("No solved threshold"));
  EXPECT_THAT(section, ::testing::Not(HasSubstr("fidelity (on-policy)")));
  EXPECT_THAT(section,
              ::testing::Not(HasSubstr("%</td>")));  // no percentage where it is a distance
  EXPECT_THAT(section, HasSubstr("fig-pendulum-v1-policy-map-bc"));
  const size_t car = html.find("<section id=\"mountaincar-v0\">");
  ASSERT_NE(car, std::string::npos);
  EXPECT_THAT(html.substr(car, html.find("</section>", car) - car),
              HasSubstr("fidelity (on-policy)"));
  // results.csv: the continuous students' distances in the last columns.
  const std::string& csv = files["results.csv"];
  EXPECT_THAT(csv.substr(0, csv.find('\n')),
              ::testing::EndsWith(",action_mae,action_r_squared,train_mae,train_r_squared"));
  EXPECT_THAT(csv, ::testing::ContainsRegex("\nPendulum-v1,linear,[^\n]*,[0-9.e-]+,[0-9.e-]+,"
                                            "[0-9.e-]+,[0-9.e-]+\n"));
}

TEST_F(PipelineTest, MethodsThatNeedDiscreteActionsAreRefusedForContinuousOnes) {
  const auto manager_scope = Start();
  for (const v1::Method method : {v1::METHOD_TUNE}) {
    v1::JobSpec spec = TinyPipeline();
    spec.mutable_pipeline()->add_env_ids("Pendulum-v1");
    spec.mutable_pipeline()->add_methods(method);
    const absl::Status s = manager().Validate(spec).status();
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
    EXPECT_THAT(std::string(s.message()), HasSubstr("pipeline.methods")) << s;
    EXPECT_THAT(std::string(s.message()), HasSubstr(v1::Method_Name(method))) << s;
    EXPECT_THAT(std::string(s.message()), HasSubstr("Pendulum-v1")) << s;
  }
  // Without them a continuous environment is accepted, with the presets' own timesteps check.
  v1::JobSpec spec = TinyPipeline();
  spec.mutable_pipeline()->add_env_ids("MountainCarContinuous-v0");
  spec.mutable_pipeline()->add_methods(v1::METHOD_DAGGER);
  spec.mutable_pipeline()->add_methods(v1::METHOD_VIPER);
  EXPECT_TRUE(manager().Validate(spec).ok()) << manager().Validate(spec).status();
  spec.mutable_pipeline()->set_timesteps(0);
  EXPECT_THAT(std::string(manager().Validate(spec).status().message()),
              HasSubstr("pipeline.timesteps"));
}

TEST_F(PipelineTest, ImportedTeachersAreUsedInsteadOfTraining) {
  const auto manager_scope = Start();
  const JobRecord cartpole = ImportedTeacher("CartPole-v1", 2048);
  const JobRecord pendulum = ImportedTeacher("Pendulum-v1", 4096);  // one rollout
  ASSERT_EQ(cartpole.kind, JobKindId::kImport);
  ASSERT_EQ(pendulum.kind, JobKindId::kImport);
  v1::JobSpec spec;
  v1::PipelineSpec* p = spec.mutable_pipeline();
  // No env_ids: the teachers' environments, in their order.
  p->add_teachers(pendulum.id);
  p->add_teachers(cartpole.id);
  p->set_steps(300);
  p->set_episodes(2);
  p->add_depths(1);
  const absl::StatusOr<ValidatedSpec> v = manager().Validate(spec);
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_EQ(std::vector<std::string>(v->spec.pipeline().env_ids().begin(),
                                     v->spec.pipeline().env_ids().end()),
            (std::vector<std::string>{"Pendulum-v1", "CartPole-v1"}));
  EXPECT_EQ(v->refs, (std::vector<std::string>{cartpole.id, pendulum.id}));

  const JobRecord pipeline = AwaitDone(manager(), Submit(spec).id, std::chrono::seconds(120));
  ASSERT_EQ(pipeline.state, v1::SUCCEEDED) << pipeline.error;
  EXPECT_EQ(pipeline.progress, 1.0);
  // Per environment: collect, the teacher's evaluation, a d1 tree and the linear model, each
  // distilled and evaluated; no train child.
  const std::vector<JobRecord> children = Children(pipeline.id);
  EXPECT_EQ(children.size(), 12u);
  for (const JobRecord& c : children) {
    EXPECT_NE(c.kind, JobKindId::kTrain) << c.id;
    if (c.kind == JobKindId::kCollect) {
      const std::string& teacher = c.spec.collect().teacher();
      EXPECT_EQ(teacher, c.spec.collect().env_id() == "CartPole-v1" ? cartpole.id : pendulum.id);
    }
  }
  const v1::PipelineResult& r = pipeline.result.pipeline();
  ASSERT_EQ(r.envs_size(), 2);
  for (const v1::PipelineEnvResult& env : r.envs()) {
    const bool continuous = env.env_id() == "Pendulum-v1";
    EXPECT_EQ(env.teacher_timesteps(), 0) << env.env_id();
    EXPECT_EQ(env.dataset_rows(), 300) << env.env_id();
    ASSERT_EQ(env.agents_size(), 3) << env.env_id();
    const v1::AgentResult& teacher = env.agents(0);
    EXPECT_EQ(teacher.name(), "teacher");
    EXPECT_EQ(teacher.label(), "imported teacher");
    EXPECT_EQ(teacher.model_job(), continuous ? pendulum.id : cartpole.id);
    EXPECT_EQ(teacher.episodes(), 2);
    EXPECT_EQ(env.agents(1).name(), "tree-d1");
    EXPECT_EQ(env.agents(2).name(), continuous ? "linear" : "logreg");
    // The students are compared with the imported teacher.
    EXPECT_EQ(env.agents(1).has_action_mae(), continuous) << env.env_id();
    EXPECT_EQ(env.agents(1).has_fidelity(), !continuous) << env.env_id();
  }
  absl::StatusOr<nlohmann::json> bundle = artifacts_->Read(pipeline.id);
  ASSERT_TRUE(bundle.ok()) << bundle.status();
  const absl::StatusOr<std::string> html =
      util::Base64Decode((*bundle)["files"][0]["base64"].get<std::string>());
  ASSERT_TRUE(html.ok());
  EXPECT_THAT(*html, HasSubstr(absl::StrCat("imported (ONNX) as job ", cartpole.id)));
  EXPECT_THAT(*html, ::testing::Not(HasSubstr("trained for 0 environment steps")));
  // The pipeline refers to its teachers: they cannot be deleted.
  EXPECT_EQ(manager().Delete(cartpole.id).code(), absl::StatusCode::kFailedPrecondition);
}

TEST_F(PipelineTest, AGivenTeacherMixesWithATrainedOneAndBadTeachersNameTheField) {
  const auto manager_scope = Start();
  const JobRecord imported = ImportedTeacher("CartPole-v1", 2048);
  v1::JobSpec spec = TinyPipeline();  // CartPole-v1
  spec.mutable_pipeline()->add_env_ids("Acrobot-v1");
  spec.mutable_pipeline()->add_teachers(imported.id);
  const absl::StatusOr<ValidatedSpec> v = manager().Validate(spec);
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_EQ(v->refs, (std::vector<std::string>{imported.id}));

  // Another job kind, an environment not listed, an unknown or malformed id, two teachers of one
  // environment, one listed twice.
  v1::JobSpec collect;
  collect.mutable_collect()->set_teacher(imported.id);
  collect.mutable_collect()->set_steps(50);
  const JobRecord dataset = AwaitDone(manager(), Submit(collect).id);
  ASSERT_EQ(dataset.state, v1::SUCCEEDED) << dataset.error;
  const JobRecord other = ImportedTeacher("CartPole-v1", 2048);
  struct Case {
    std::vector<std::string> teachers;
    std::vector<std::string> envs;
    absl::StatusCode code;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{dataset.id}, {"CartPole-v1"}, absl::StatusCode::kInvalidArgument, "collect job"},
      {{imported.id},
       {"Acrobot-v1"},
       absl::StatusCode::kInvalidArgument,
       "not in pipeline.env_ids"},
      {{"j0123456789abcdef"}, {"CartPole-v1"}, absl::StatusCode::kNotFound, "j0123456789abcdef"},
      {{"nope"}, {"CartPole-v1"}, absl::StatusCode::kInvalidArgument, "not a job id"},
      {{imported.id, other.id},
       {"CartPole-v1"},
       absl::StatusCode::kInvalidArgument,
       "at most one per environment"},
      {{imported.id, imported.id},
       {"CartPole-v1"},
       absl::StatusCode::kInvalidArgument,
       "listed twice"},
  };
  for (const Case& c : cases) {
    v1::JobSpec bad = TinyPipeline();
    bad.mutable_pipeline()->clear_env_ids();
    for (const std::string& e : c.envs) bad.mutable_pipeline()->add_env_ids(e);
    for (const std::string& t : c.teachers) bad.mutable_pipeline()->add_teachers(t);
    const absl::Status s = manager().Validate(bad).status();
    EXPECT_EQ(s.code(), c.code) << c.says << ": " << s;
    EXPECT_THAT(std::string(s.message()), HasSubstr("pipeline.teachers")) << s;
    EXPECT_THAT(std::string(s.message()), HasSubstr(c.says)) << s;
  }

  // VIPER on the import needs the rollout estimator (it has no critic).
  v1::JobSpec viper = spec;
  viper.mutable_pipeline()->add_methods(v1::METHOD_VIPER);
  const absl::Status critic = manager().Validate(viper).status();
  EXPECT_EQ(critic.code(), absl::StatusCode::kInvalidArgument) << critic;
  EXPECT_THAT(std::string(critic.message()), HasSubstr("pipeline.q_estimator")) << critic;
  EXPECT_THAT(std::string(critic.message()), HasSubstr(imported.id)) << critic;
  viper.mutable_pipeline()->set_q_estimator(v1::Q_ESTIMATOR_ROLLOUT);
  EXPECT_TRUE(manager().Validate(viper).ok()) << manager().Validate(viper).status();

  // CartPole-v1 uses the import, Acrobot-v1 trains: one train child, for Acrobot-v1 only.
  spec.mutable_pipeline()->set_timesteps(512);
  spec.mutable_pipeline()->clear_depths();
  spec.mutable_pipeline()->add_depths(1);
  spec.mutable_pipeline()->set_logreg(false);
  const JobRecord pipeline = AwaitDone(manager(), Submit(spec).id, std::chrono::seconds(120));
  ASSERT_EQ(pipeline.state, v1::SUCCEEDED) << pipeline.error;
  int trains = 0;
  for (const JobRecord& c : Children(pipeline.id)) {
    if (c.kind != JobKindId::kTrain) continue;
    ++trains;
    EXPECT_EQ(c.spec.train().env_id(), "Acrobot-v1");
  }
  EXPECT_EQ(trains, 1);
  const v1::PipelineResult& r = pipeline.result.pipeline();
  ASSERT_EQ(r.envs_size(), 2);
  EXPECT_EQ(r.envs(0).agents(0).label(), "imported teacher");
  EXPECT_EQ(r.envs(0).agents(0).model_job(), imported.id);
  EXPECT_EQ(r.envs(1).agents(0).label(), "PPO teacher");
  EXPECT_GE(r.envs(1).teacher_timesteps(), 512);
}

}  // namespace
}  // namespace xrl::server
