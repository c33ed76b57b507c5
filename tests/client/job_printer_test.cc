#include "client/job_printer.h"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "client/agent_table.h"
#include "client/enum_names.h"
#include "client/explanation_printer.h"
#include "client/job_fields.h"
#include "client/proto_json.h"

namespace xrl::client {
namespace {

using google::protobuf::util::MessageDifferencer;

GlobalOptions Output(const std::string& format) {
  GlobalOptions global;
  global.output = format;
  return global;
}

// A finished depth-2 tree distillation with most fields set, as GetJob's full view has it.
v1::Job DistillJob() {
  v1::Job job;
  job.set_id("j00000000000000a1");
  job.set_kind("distill");
  job.set_state(v1::SUCCEEDED);
  job.set_done(true);
  job.set_progress(1.0);
  job.set_create_time_ms(1765000000000);
  job.set_end_time_ms(1765000000123);
  job.set_version(4);
  job.set_sequence(7);
  v1::DistillSpec* spec = job.mutable_spec()->mutable_distill();
  spec->set_dataset("j00000000000000a0");
  spec->set_student(v1::STUDENT_TREE);
  spec->set_method(v1::METHOD_DAGGER);
  spec->mutable_tree()->set_max_depth(2);
  spec->mutable_tree()->set_criterion("gini");
  spec->mutable_dagger()->set_iterations(3);
  spec->mutable_dagger()->set_rollout_seed(18446744073709551615u);
  spec->set_env_id("CartPole-v1");
  spec->set_teacher("j000000000000009f");
  v1::DistillResult* r = job.mutable_response()->mutable_distill();
  r->set_model(job.id());
  r->set_student(v1::STUDENT_TREE);
  r->set_method(v1::METHOD_DAGGER);
  r->set_train_accuracy(0.9253);
  r->set_fit_seconds(0.0125);
  for (double v : {0.0, 0.0, 0.75, 0.25}) r->add_feature_importances(v);
  v1::TreeModel* tree = r->mutable_tree();
  tree->set_env_id("CartPole-v1");
  tree->set_criterion("gini");
  tree->set_depth(2);
  tree->set_n_leaves(3);
  auto add_node = [tree](int feature, const std::string& name, int left, int right, int action) {
    v1::TreeNode* n = tree->add_nodes();
    n->set_feature(feature);
    n->set_feature_name(name);
    n->set_threshold(feature < 0 ? 0.0 : 0.1 * (feature + 1));
    n->set_left(left);
    n->set_right(right);
    n->set_action(action);
    n->add_value(10.0 + action);
    n->add_value(1.0 / 3.0);
  };
  add_node(2, "Pole Angle", 1, 2, 0);
  add_node(-1, "", -1, -1, 0);
  add_node(3, "Pole Angular Velocity", 3, 4, 1);
  add_node(-1, "", -1, -1, 0);
  add_node(-1, "", -1, -1, 1);
  for (int i = 0; i < 3; ++i) {
    v1::DaggerRound* round = r->add_rounds();
    round->set_iteration(i);
    round->set_beta(i == 0 ? 1.0 : 0.5);
    round->set_rows(800 * (i + 1));
    round->set_eval_mean_return(100.0 * (i + 1));
  }
  r->set_best_iteration(2);
  r->set_aggregated_rows(2400);
  return job;
}

std::string Print(const v1::Job& job, const std::string& format) {
  std::ostringstream out;
  PrintJob(job, Output(format), out);
  return out.str();
}

TEST(ProtoJsonTest, JobJsonRoundTripsThroughJsonStringToMessage) {
  const v1::Job job = DistillJob();
  const std::string json = Print(job, "json");
  ASSERT_EQ(json.back(), '\n');
  EXPECT_EQ(json.find('\n'), json.size() - 1) << "one line per message";
  v1::Job back;
  ASSERT_TRUE(JsonToMessage(json, &back).ok());
  std::string diff;
  MessageDifferencer differ;
  differ.ReportDifferencesToString(&diff);
  EXPECT_TRUE(differ.Compare(job, back)) << diff;
}

TEST(ProtoJsonTest, UsesProtoNamesEnumNamesAndStringInt64s) {
  const nlohmann::json j = nlohmann::json::parse(Print(DistillJob(), "json"));
  EXPECT_EQ(j["state"], "SUCCEEDED");
  EXPECT_EQ(j["sequence"], "7");
  EXPECT_EQ(j["create_time_ms"], "1765000000000");
  EXPECT_EQ(j["response"]["distill"]["tree"]["n_leaves"], 3);
  EXPECT_EQ(j["response"]["distill"]["train_accuracy"], 0.9253);
  EXPECT_EQ(j["response"]["distill"]["aggregated_rows"], "2400");
  EXPECT_EQ(j["response"]["distill"]["method"], "METHOD_DAGGER");
  EXPECT_EQ(j["spec"]["distill"]["dagger"]["rollout_seed"], "18446744073709551615");
  // Defaults are printed; unset optionals and unset messages are not.
  EXPECT_EQ(j["parent"], "");
  EXPECT_EQ(j["start_time_ms"], "0");
  EXPECT_FALSE(j["spec"]["distill"]["tree"].contains("min_samples_leaf"));
  EXPECT_FALSE(j.contains("metrics"));
  EXPECT_FALSE(j.contains("error"));
}

TEST(ProtoJsonTest, BasicViewHasNoResponse) {
  v1::Job job = DistillJob();
  job.clear_response();
  const nlohmann::json j = nlohmann::json::parse(Print(job, "json"));
  EXPECT_FALSE(j.contains("response"));
  EXPECT_EQ(j["state"], "SUCCEEDED");
  EXPECT_NE(Print(job, "table").find("--view full"), std::string::npos);
}

TEST(ProtoJsonTest, ListingIsOneListJobsResponse) {
  v1::ListJobsResponse list;
  *list.add_jobs() = DistillJob();
  list.add_jobs()->set_id("j2");
  std::ostringstream out;
  PrintJobList(list, Output("json"), out);
  v1::ListJobsResponse back;
  ASSERT_TRUE(JsonToMessage(out.str(), &back).ok()) << out.str();
  EXPECT_TRUE(MessageDifferencer::Equals(list, back));
  const nlohmann::json j = nlohmann::json::parse(out.str());
  EXPECT_EQ(j["jobs"].size(), 2u);
  EXPECT_EQ(j["next_page_token"], "");
}

TEST(JobTableTest, DistillShowsTheKeyFiguresWithFeatureNames) {
  const std::string table = Print(DistillJob(), "table");
  for (const std::string& want :
       {std::string("spec.student"), std::string("tree"), std::string("spec.tree"),
        std::string("max_depth=2 criterion=gini"), std::string("result.train_accuracy"),
        std::string("0.9253"), std::string("result.n_leaves"), std::string("result.depth"),
        std::string("Pole Angle 0.750, Pole Angular Velocity 0.250"), std::string("result.method"),
        std::string("dagger"), std::string("result.best_iteration"),
        std::string("result.aggregated_rows"), std::string("2400")}) {
    EXPECT_NE(table.find(want), std::string::npos) << want << " not in\n" << table;
  }
  EXPECT_EQ(table.find("{"), std::string::npos) << "no JSON in tables:\n" << table;
}

TEST(JobTableTest, EvaluateShowsReturnsSolvedAndFidelity) {
  v1::Job job;
  job.set_id("j3");
  job.set_kind("evaluate");
  job.set_state(v1::SUCCEEDED);
  job.set_done(true);
  v1::EvaluateResult* r = job.mutable_response()->mutable_evaluate();
  r->set_episodes(7);
  r->set_mean_return(187.25);
  r->set_std_return(3.5);
  r->set_min_return(180);
  r->set_max_return(195);
  r->set_solved(false);
  r->set_reward_threshold(475);
  r->set_fidelity(0.985);
  const FieldRows rows = ResultRows(job.response());
  const FieldRows want = {{"episodes", "7"},     {"mean_return", "187.25"},
                          {"std_return", "3.5"}, {"min_return", "180"},
                          {"max_return", "195"}, {"solved", "no (threshold 475)"},
                          {"fidelity", "0.985"}};
  EXPECT_EQ(rows, want);
  r->clear_fidelity();
  EXPECT_EQ(ResultRows(job.response()).size(), want.size() - 1) << "no fidelity for a teacher";
}

TEST(JobTableTest, TrainAndDatasetResults) {
  v1::JobResult result;
  v1::TrainResult* t = result.mutable_train();
  t->set_env_id("CartPole-v1");
  t->set_timesteps(5120);
  t->set_selected_timesteps(4096);
  t->set_mean_return(21.5);
  t->set_wall_seconds(1.25);
  EXPECT_EQ(ResultRows(result), (FieldRows{{"env_id", "CartPole-v1"},
                                           {"timesteps", "5120"},
                                           {"selected_timesteps", "4096"},
                                           {"mean_return", "21.5"},
                                           {"wall_seconds", "1.25"}}));
  v1::DatasetResult* d = result.mutable_upload();
  d->set_rows(10000);
  d->set_episodes(0);
  d->add_class_counts(4990);
  d->add_class_counts(5010);
  EXPECT_EQ(ResultRows(result),
            (FieldRows{{"rows", "10000"}, {"episodes", "0"}, {"class_counts", "4990, 5010"}}));
}

TEST(JobTableTest, SpecRowsPerKind) {
  v1::JobSpec spec;
  spec.mutable_train()->set_env_id("CartPole-v1");
  spec.mutable_train()->set_seed(3);
  EXPECT_EQ(SpecRows(spec),
            (FieldRows{{"env_id", "CartPole-v1"}, {"seed", "3"}, {"timesteps", "the preset's"}}));
  spec.mutable_train()->set_timesteps(5120);
  spec.mutable_train()->mutable_config()->set_n_steps(64);
  spec.mutable_train()->mutable_config()->add_hidden(32);
  spec.mutable_train()->mutable_config()->add_hidden(16);
  spec.mutable_train()->mutable_config()->set_linear_lr(false);
  EXPECT_EQ(SpecRows(spec).back(), (std::pair<std::string, std::string>{
                                       "config", "n_steps=64 linear_lr=false hidden=32,16"}));
  spec.mutable_pipeline()->add_env_ids("CartPole-v1");
  spec.mutable_pipeline()->add_env_ids("Acrobot-v1");
  spec.mutable_pipeline()->add_methods(v1::METHOD_BC);
  spec.mutable_pipeline()->add_methods(v1::METHOD_VIPER);
  spec.mutable_pipeline()->set_logreg(false);
  EXPECT_EQ(SpecEnv(spec), "CartPole-v1,Acrobot-v1");
  EXPECT_EQ(SpecRows(spec), (FieldRows{{"env_ids", "CartPole-v1, Acrobot-v1"},
                                       {"seed", "0"},
                                       {"timesteps", "each preset's"},
                                       {"methods", "bc, viper"},
                                       {"logreg", "false"}}));
}

TEST(JobTableTest, ProgressLineShowsTheMetrics) {
  v1::Job job;
  job.set_id("j4");
  job.set_kind("train");
  job.set_state(v1::RUNNING);
  job.set_progress(0.42);
  v1::TrainMetrics* m = job.mutable_metrics()->mutable_train();
  m->set_timesteps(43008);
  m->set_total_timesteps(102400);
  m->set_episodes(312);
  m->set_mean_return(187.3);
  m->set_steps_per_second(25000.4);
  EXPECT_EQ(ProgressLine(job),
            "j4 train RUNNING  42% timesteps=43008/102400 episodes=312 mean_return=187.3 "
            "steps_per_second=25000");
  EXPECT_NE(Print(job, "table").find("metrics.mean_return"), std::string::npos);
  job.set_state(v1::FAILED);
  job.mutable_error()->set_message("boom");
  EXPECT_NE(ProgressLine(job).find("FAILED"), std::string::npos);
  EXPECT_NE(ProgressLine(job).find("error: boom"), std::string::npos);
}

TEST(ProgressReporterTest, WithoutATerminalLogsStateChangesAndAtMostOneLineEveryFewSeconds) {
  std::ostringstream out;
  double now = 0;
  {
    ProgressReporter progress(/*terminal=*/false, out, [&now] { return now; });
    v1::Job job;
    job.set_id("j1");
    job.set_kind("train");
    job.set_state(v1::QUEUED);
    progress.Update(job);  // the first update: a line
    job.set_state(v1::RUNNING);
    progress.Update(job);  // a change of state: a line
    // 400 PPO iterations in 12 s: lines at 5 s and 10 s only.
    for (int k = 1; k <= 400; ++k) {
      now = 0.03 * k;
      job.set_progress(k / 400.0);
      progress.Update(job);
    }
    job.set_state(v1::SUCCEEDED);
    progress.Update(job);  // the end: a line, however soon
  }
  const std::string text = out.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 5) << text;
  EXPECT_NE(text.find("QUEUED"), std::string::npos);
  EXPECT_NE(text.find("SUCCEEDED"), std::string::npos);
  EXPECT_EQ(text.find('\r'), std::string::npos) << "no bar drawn without a terminal";
}

TEST(JobTableTest, ListingHasCreatedAndDurationColumns) {
  v1::ListJobsResponse list;
  v1::Job* done = list.add_jobs();
  done->set_id("j1");
  done->set_kind("train");
  done->set_state(v1::SUCCEEDED);
  done->set_create_time_ms(1000);
  done->set_start_time_ms(2000);
  done->set_end_time_ms(2000 + 245'000);
  v1::Job* running = list.add_jobs();
  running->set_id("j2");
  running->set_kind("collect");
  running->set_state(v1::RUNNING);
  running->set_create_time_ms(5000);
  running->set_start_time_ms(6000);
  v1::Job* queued = list.add_jobs();
  queued->set_id("j3");
  queued->set_kind("distill");
  queued->set_state(v1::QUEUED);
  std::ostringstream out;
  PrintJobList(list, Output("table"), out, /*now_ms=*/6000 + 1500);
  const std::string text = out.str();
  EXPECT_NE(text.find("CREATED"), std::string::npos) << text;
  EXPECT_NE(text.find("DURATION"), std::string::npos) << text;
  EXPECT_NE(text.find("4m05s"), std::string::npos) << text;
  EXPECT_NE(text.find("1.5s"), std::string::npos) << text;
  EXPECT_EQ(CreatedCell(1000, /*utc=*/true), "1970-01-01 00:00:01");
  EXPECT_EQ(CreatedCell(0), "-");
  EXPECT_EQ(DurationCell(*queued, 99999), "-");
  v1::Job long_job = *done;
  long_job.set_end_time_ms(2000 + (2 * 3600 + 3 * 60) * 1000);
  EXPECT_EQ(DurationCell(long_job, 0), "2h03m");
}

v1::AgentResult Agent(const std::string& env, const std::string& name, const std::string& label,
                      double mean, int leaves) {
  v1::AgentResult a;
  a.set_env_id(env);
  a.set_name(name);
  a.set_label(label);
  a.set_mean_return(mean);
  a.set_std_return(1.5);
  a.set_n_leaves(leaves);
  a.set_depth(leaves > 0 ? 3 : 0);
  a.set_fit_seconds(leaves > 0 ? 0.002 : 12.5);
  if (name != "teacher") a.set_fidelity(0.9876);
  return a;
}

TEST(AgentTableTest, PipelineJobPrintsItsResultsTable) {
  v1::Job job;
  job.set_id("j5");
  job.set_kind("pipeline");
  job.set_state(v1::SUCCEEDED);
  job.set_done(true);
  v1::PipelineResult* r = job.mutable_response()->mutable_pipeline();
  r->set_report("j5");
  r->add_files("index.html");
  r->set_wall_seconds(9.5);
  v1::PipelineEnvResult* env = r->add_envs();
  env->set_env_id("CartPole-v1");
  *env->add_agents() = Agent("CartPole-v1", "teacher", "PPO teacher", 500, 0);
  *env->add_agents() = Agent("", "tree-d3", "tree d3", 499.5, 8);
  const std::vector<v1::AgentResult> agents = AgentsOf(*r);
  ASSERT_EQ(agents.size(), 2u);
  EXPECT_EQ(agents[1].env_id(), "CartPole-v1");
  const std::string table = Print(job, "table");
  EXPECT_NE(table.find("result.files"), std::string::npos) << table;
  EXPECT_NE(table.find("FIDELITY"), std::string::npos) << table;
  EXPECT_NE(table.find("12.50 s"), std::string::npos) << "teacher fit time in seconds\n" << table;
  EXPECT_NE(table.find("2.00 ms"), std::string::npos) << "student fit time in ms\n" << table;
  EXPECT_NE(table.find("98.8%"), std::string::npos) << table;
  EXPECT_EQ(AgentLine(agents[1]),
            "CartPole-v1     tree d3              return    499.5 ±    1.5  fidelity 98.8%  "
            "leaves 8");
  EXPECT_EQ(AgentKey(agents[1]), "CartPole-v1/tree-d3");
}

TEST(AgentTableTest, ContinuousStudentsShowTheirDistanceNotAPercentage) {
  v1::AgentResult a;
  a.set_env_id("Pendulum-v1");
  a.set_name("tree-d2");
  a.set_label("tree d2");
  a.set_mean_return(-250.5);
  a.set_std_return(10.5);
  a.set_n_leaves(4);
  a.set_action_mae(0.12345);
  a.set_action_r_squared(0.875);
  EXPECT_EQ(AgentLine(a),
            "Pendulum-v1     tree d2              return   -250.5 ±   10.5  fidelity mae 0.1235 "
            "r2 0.875  leaves 4");
  std::ostringstream out;
  PrintAgentTable({a}, out);
  EXPECT_NE(out.str().find("mae 0.1235 r2 0.875"), std::string::npos) << out.str();
  EXPECT_EQ(out.str().find('%'), std::string::npos) << out.str();
}

TEST(ExplanationPrinterTest, TreePathNamesItsTests) {
  v1::Explanation e;
  e.set_env_id("CartPole-v1");
  e.set_action(1);
  e.set_action_name("Push cart to the right");
  e.add_probabilities(0.25);
  e.add_probabilities(0.75);
  v1::FeatureValue* f = e.add_observation();
  f->set_name("Pole Angle");
  f->set_value(0.03);
  v1::PathStep* step = e.mutable_tree()->add_path();
  step->set_text("Pole Angle = 0.03 > 0.02");
  e.mutable_tree()->set_leaf_node(2);
  e.mutable_tree()->set_leaf_samples(120);
  std::ostringstream out;
  PrintExplanation(e, out);
  EXPECT_NE(out.str().find("action: 1 (Push cart to the right), probability 0.75"),
            std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("because Pole Angle = 0.03 > 0.02"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("leaf node 2: 120"), std::string::npos) << out.str();
}

TEST(ExplanationPrinterTest, LinearAndTeacherExplanations) {
  v1::Explanation e;
  v1::ClassContribution* c = e.mutable_logreg()->add_contributions();
  c->set_action_name("Push cart to the left");
  c->set_logit(-1.5);
  v1::FeatureContribution* fc = c->add_features();
  fc->set_name("Cart Velocity");
  fc->set_contribution(-0.5);
  std::ostringstream out;
  PrintExplanation(e, out);
  EXPECT_NE(out.str().find("Cart Velocity"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("-1.5"), std::string::npos) << out.str();
  v1::Explanation t;
  t.mutable_teacher()->set_value(42.5);
  v1::FeatureSensitivity* s = t.mutable_teacher()->add_sensitivity();
  s->set_name("Pole Angle");
  s->set_d_log_prob(-3.25);
  out.str("");
  PrintExplanation(t, out);
  EXPECT_NE(out.str().find("value estimate (critic): 42.5"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("-3.25"), std::string::npos) << out.str();
  // An imported teacher: no critic, a margin, a sensitivity below the resolution.
  v1::Explanation imported;
  imported.mutable_teacher()->set_margin(12.5);
  s = imported.mutable_teacher()->add_sensitivity();
  s->set_name("Cart Position");
  s->set_d_log_prob(1e-12);
  s->set_resolution(1e-9);
  s->set_below_resolution(true);
  out.str("");
  PrintExplanation(imported, out);
  EXPECT_NE(out.str().find("value estimate: none (the teacher has no critic)"), std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("margin (logit of the action minus the best other): 12.5"),
            std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("(below resolution)"), std::string::npos) << out.str();
  // A continuous-action teacher: the action and a d action / d feature column per component.
  v1::Explanation continuous;
  continuous.add_action_values(-1.25);
  continuous.set_action_name("Torque = -1.25");
  s = continuous.mutable_teacher()->add_sensitivity();
  s->set_name("Angular Velocity");
  s->add_d_action(-2.0);
  s->set_resolution(1e-4);
  out.str("");
  PrintExplanation(continuous, out);
  EXPECT_NE(out.str().find("action: Torque = -1.25"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("sensitivities (d action / d feature, of the clipped action)"),
            std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("D ACTION[0]"), std::string::npos) << out.str();
  EXPECT_EQ(out.str().find("D LOG PROB"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("-2"), std::string::npos) << out.str();
}

TEST(EnumNamesTest, NamesRoundTrip) {
  for (const std::string& name : MethodNames()) EXPECT_EQ(MethodName(*ParseMethod(name)), name);
  for (const std::string& name : StudentNames()) EXPECT_EQ(StudentName(*ParseStudent(name)), name);
  for (const std::string& name : StateNames()) EXPECT_EQ(StateName(*ParseState(name)), name);
  for (const std::string& name : ViewNames()) EXPECT_EQ(ViewName(*ParseView(name)), name);
  EXPECT_EQ(MethodName(v1::METHOD_UNSPECIFIED), "-");
  EXPECT_EQ(ParseMethod("METHOD_BC").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(ParseView("medium").status().message().find("basic, full"), std::string::npos);
}

}  // namespace
}  // namespace xrl::client
