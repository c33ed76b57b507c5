#include "client/spec_builders.h"

#include <gtest/gtest.h>

#include <string>

#include "absl/strings/str_cat.h"
#include "tests/client/temp_dir.h"

namespace xrl::client {
namespace {

// Flag sets as the verbs fill them (designated initialisers would trip
// -Wmissing-field-initializers).
TrainFlags Train(const std::string& config_file = "") {
  TrainFlags f;
  f.env_id = "CartPole-v1";
  f.config_file = config_file;
  return f;
}

DistillFlags Distill(const std::string& student, const std::string& method = "bc",
                     const std::string& options_file = "") {
  DistillFlags f;
  f.dataset = "j1";
  f.student = student;
  f.method = method;
  f.options_file = options_file;
  return f;
}

PipelineFlags Pipeline(const std::string& env) {
  PipelineFlags f;
  f.envs = {env};
  return f;
}

TEST(BuildTrainSpecTest, LeavesUnsetFlagsUnset) {
  absl::StatusOr<v1::TrainSpec> spec = BuildTrainSpec(Train());
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->env_id(), "CartPole-v1");
  EXPECT_EQ(spec->seed(), 0u);
  EXPECT_FALSE(spec->has_timesteps()) << "unset means the preset's; 0 is never sent";
  EXPECT_FALSE(spec->has_config());
}

TEST(BuildTrainSpecTest, CarriesSeedAndTimesteps) {
  TrainFlags flags = Train();
  flags.seed = 18446744073709551615u;
  flags.timesteps = 5120;
  absl::StatusOr<v1::TrainSpec> spec = BuildTrainSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->seed(), 18446744073709551615u);
  ASSERT_TRUE(spec->has_timesteps());
  EXPECT_EQ(spec->timesteps(), 5120);
}

TEST(BuildTrainSpecTest, ReadsTheConfigAsTypedOverrides) {
  TempDir tmp;
  const std::string file = tmp.Write(
      "ppo.json",
      R"({"n_steps": 256, "learningRate": 0.0003, "hidden": [32, 32], "activation": "relu",
          "normalize_obs": false, "eval_seed": "18446744073709551615"})");
  absl::StatusOr<v1::TrainSpec> spec = BuildTrainSpec(Train(file));
  ASSERT_TRUE(spec.ok()) << spec.status();
  const v1::PpoOverrides& c = spec->config();
  EXPECT_EQ(c.n_steps(), 256);
  EXPECT_EQ(c.learning_rate(), 0.0003);
  EXPECT_EQ(c.hidden_size(), 2);
  EXPECT_EQ(c.activation(), "relu");
  ASSERT_TRUE(c.has_normalize_obs()) << "an explicit false is sent, not dropped";
  EXPECT_FALSE(c.normalize_obs());
  EXPECT_EQ(c.eval_seed(), 18446744073709551615u);
  EXPECT_FALSE(c.has_num_envs()) << "keys not in the file stay unset: the preset's";
}

// What a user gets for each kind of mistake: an error naming the flag, the file and the key.
TEST(BuildTrainSpecTest, RefusesAnUnknownOrMistypedKeyNamingIt) {
  TempDir tmp;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"n_steps": 64, "n_stepz": 3})", "n_stepz"},
      {R"({"num_envs": "eight"})", "num_envs"},
      {R"({"num_envs": 8.5})", "num_envs"},
      {R"({"num_envs": 99999999999})", "num_envs"},
      {R"({"hidden": [64, "x"]})", "hidden"},
      {R"({"eval_seed": -1})", "eval_seed"},
      {R"({"activation": 3})", "activation"},
  };
  for (const auto& [text, key] : cases) {
    const std::string file = tmp.Write("bad.json", text);
    absl::StatusOr<v1::TrainSpec> spec = BuildTrainSpec(Train(file));
    ASSERT_EQ(spec.status().code(), absl::StatusCode::kInvalidArgument) << text;
    const std::string message(spec.status().message());
    EXPECT_NE(message.find(key), std::string::npos) << text << " -> " << message;
    EXPECT_NE(message.find("--config"), std::string::npos) << message;
    EXPECT_NE(message.find(file), std::string::npos) << message;
  }
}

TEST(BuildTrainSpecTest, AMisspeltKeySuggestsTheNearestAndListsTheValidOnes) {
  TempDir tmp;
  const std::string file = tmp.Write("typo.json", R"({"nsteps": 64})");
  absl::StatusOr<v1::TrainSpec> spec = BuildTrainSpec(Train(file));
  ASSERT_EQ(spec.status().code(), absl::StatusCode::kInvalidArgument);
  const std::string message(spec.status().message());
  EXPECT_NE(message.find("nsteps: unknown key (did you mean 'n_steps'?)"), std::string::npos)
      << message;
  EXPECT_NE(message.find("num_envs, n_steps, batch_size"), std::string::npos) << message;
  EXPECT_NE(message.find("eval_seed"), std::string::npos) << message;
  // Nothing close: no suggestion, still the list.
  const std::string far = tmp.Write("far.json", R"({"zzzzzzzzzzzz": 1})");
  const std::string far_message(BuildTrainSpec(Train(far)).status().message());
  EXPECT_EQ(far_message.find("did you mean"), std::string::npos) << far_message;
  EXPECT_NE(far_message.find("the keys are: num_envs"), std::string::npos) << far_message;
}

TEST(BuildDistillSpecTest, RefusesFlagsThatDoNotFitTheStudentOrMethodInFlagTerms) {
  auto flags_for = [](const std::string& student, const std::string& method) {
    DistillFlags flags;
    flags.dataset = "j1";
    flags.student = student;
    flags.method = method;
    return flags;
  };
  DistillFlags f = flags_for("logreg", "bc");
  f.max_depth = 3;
  EXPECT_EQ(BuildDistillSpec(f).status().message(),
            "--max-depth applies to --student tree or oblique only");
  f = flags_for("tree", "bc");
  f.iterations = 3;
  EXPECT_EQ(BuildDistillSpec(f).status().message(),
            "--iterations applies to --method dagger or viper only");
  f = flags_for("tree", "dagger");
  f.q_estimator = "rollout";
  EXPECT_EQ(BuildDistillSpec(f).status().message(), "--q-estimator applies to --method viper only");
  f = flags_for("tree", "bc");
  f.budget = 10;
  EXPECT_EQ(BuildDistillSpec(f).status().message(), "--budget applies to --method tune only");
  f = flags_for("logreg", "tune");
  EXPECT_EQ(BuildDistillSpec(f).status().code(), absl::StatusCode::kInvalidArgument);
  // What fits is sent.
  f = flags_for("tree", "viper");
  f.max_depth = 3;
  f.iterations = 2;
  f.q_estimator = "rollout";
  EXPECT_TRUE(BuildDistillSpec(f).ok());
}

TEST(BuildDistillSpecTest, AMisspeltNestedOptionKeyNamesItsPath) {
  TempDir tmp;
  DistillFlags flags;
  flags.dataset = "j1";
  flags.student = "tree";
  flags.options_file = tmp.Write("o.json", R"({"tree": {"max_dpeth": 4}})");
  const std::string message(BuildDistillSpec(flags).status().message());
  EXPECT_NE(message.find("tree.max_dpeth: unknown key (did you mean 'max_depth'?); the keys of "
                         "tree are: max_depth"),
            std::string::npos)
      << message;
}

TEST(BuildTrainSpecTest, RefusesWhatIsNotOneJsonObject) {
  TempDir tmp;
  for (const std::string text : {"[1]", "{\"n_steps\": 1", "n_steps: 1", ""}) {
    const std::string file = tmp.Write("bad.json", text);
    EXPECT_EQ(BuildTrainSpec(Train(file)).status().code(), absl::StatusCode::kInvalidArgument)
        << text;
  }
}

TEST(BuildTrainSpecTest, BoundsTheConfigFileSize) {
  TempDir tmp;
  // Valid JSON, just too large: the bound is checked, not the parser's patience.
  const std::string big = "{\"activation\": \"" + std::string(kMaxOptionsFileBytes, 'x') + "\"}";
  const std::string file = tmp.Write("big.json", big);
  absl::StatusOr<v1::TrainSpec> spec = BuildTrainSpec(Train(file));
  EXPECT_EQ(spec.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(spec.status().message().find("larger than 1 MiB"), std::string::npos) << spec.status();
}

TEST(BuildTrainSpecTest, AMissingConfigFileIsNotFound) {
  TempDir tmp;
  EXPECT_EQ(BuildTrainSpec(Train((tmp.path() / "no").string())).status().code(),
            absl::StatusCode::kNotFound);
}

TEST(BuildDistillSpecTest, MapsTheFlagsOntoTypedFields) {
  DistillFlags flags = Distill("tree", "viper");
  flags.max_depth = 2;
  flags.iterations = 3;
  flags.steps_per_iteration = 500;
  absl::StatusOr<v1::DistillSpec> spec = BuildDistillSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->dataset(), "j1");
  EXPECT_EQ(spec->student(), v1::STUDENT_TREE);
  EXPECT_EQ(spec->method(), v1::METHOD_VIPER);
  EXPECT_EQ(spec->tree().max_depth(), 2);
  EXPECT_EQ(spec->dagger().iterations(), 3);
  EXPECT_EQ(spec->dagger().steps_per_iteration(), 500);
  EXPECT_FALSE(spec->has_logreg());
}

TEST(BuildDistillSpecTest, SendsNoOptionsForUnsetFlags) {
  absl::StatusOr<v1::DistillSpec> spec = BuildDistillSpec(Distill("logreg"));
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->student(), v1::STUDENT_LOGREG);
  EXPECT_EQ(spec->method(), v1::METHOD_BC);
  EXPECT_FALSE(spec->has_tree());
  EXPECT_FALSE(spec->has_logreg());
  EXPECT_FALSE(spec->has_dagger());
}

TEST(BuildDistillSpecTest, ReadsAnOptionsFileThatFlagsOverride) {
  TempDir tmp;
  const std::string file =
      tmp.Write("options.json", R"({"tree": {"max_depth": 4, "criterion": "entropy"},
                          "dagger": {"beta_decay": 0.25, "q_estimator": "Q_ESTIMATOR_ROLLOUT",
                                     "iterations": 9}})");
  DistillFlags flags = Distill("tree", "dagger", file);
  flags.max_depth = 2;
  absl::StatusOr<v1::DistillSpec> spec = BuildDistillSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->tree().max_depth(), 2) << "--max-depth wins over the file";
  EXPECT_EQ(spec->tree().criterion(), "entropy");
  EXPECT_EQ(spec->dagger().beta_decay(), 0.25);
  EXPECT_EQ(spec->dagger().q_estimator(), v1::Q_ESTIMATOR_ROLLOUT);
  EXPECT_EQ(spec->dagger().iterations(), 9);
  EXPECT_EQ(spec->method(), v1::METHOD_DAGGER);
}

TEST(BuildDistillSpecTest, QEstimatorFlagAndLowerCaseEnumNamesInTheOptionsFile) {
  DistillFlags flags = Distill("tree", "viper");
  flags.q_estimator = "rollout";
  absl::StatusOr<v1::DistillSpec> spec = BuildDistillSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->dagger().q_estimator(), v1::Q_ESTIMATOR_ROLLOUT);
  flags.q_estimator = "ROLLOUT";
  EXPECT_EQ(std::string(BuildDistillSpec(flags).status().message()),
            "--q-estimator: unknown q estimator 'ROLLOUT' (allowed: critic, rollout)");
  // In the file, the natural names work as well as the proto's.
  TempDir tmp;
  for (const char* name : {"rollout", "Rollout", "ROLLOUT", "Q_ESTIMATOR_ROLLOUT"}) {
    const std::string file =
        tmp.Write("options.json", absl::StrCat(R"({"dagger": {"q_estimator": ")", name, R"("}})"));
    spec = BuildDistillSpec(Distill("tree", "viper", file));
    ASSERT_TRUE(spec.ok()) << name << ": " << spec.status();
    EXPECT_EQ(spec->dagger().q_estimator(), v1::Q_ESTIMATOR_ROLLOUT) << name;
  }
  const std::string bad = tmp.Write("bad.json", R"({"dagger": {"q_estimator": "rolout"}})");
  EXPECT_NE(std::string(BuildDistillSpec(Distill("tree", "viper", bad)).status().message())
                .find("q_estimator"),
            std::string::npos);
}

TEST(BuildDistillSpecTest, MapsTheTuneFlagsOntoTuneOptions) {
  DistillFlags flags = Distill("tree", "tune");
  flags.budget = 40;
  flags.search_episodes = 10;
  flags.tune_seed = 7;
  flags.exhaustive_grid = 16;
  absl::StatusOr<v1::DistillSpec> spec = BuildDistillSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->method(), v1::METHOD_TUNE);
  EXPECT_EQ(spec->tune().budget(), 40);
  EXPECT_EQ(spec->tune().search_episodes(), 10);
  EXPECT_EQ(spec->tune().seed(), 7u);
  ASSERT_TRUE(spec->tune().has_exhaustive_grid());
  EXPECT_EQ(spec->tune().exhaustive_grid(), 16);

  // 0 turns the grid start off: sent as set, not left to the server's default (8).
  flags.exhaustive_grid = 0;
  spec = BuildDistillSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  ASSERT_TRUE(spec->tune().has_exhaustive_grid());
  EXPECT_EQ(spec->tune().exhaustive_grid(), 0);

  // Unset flags leave the fields unset.
  spec = BuildDistillSpec(Distill("tree", "tune"));
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_FALSE(spec->has_tune());
}

TEST(BuildDistillSpecTest, TheExhaustiveGridFlagOverridesTheOptionsFile) {
  TempDir tmp;
  const std::string file =
      tmp.Write("options.json", R"({"tune": {"exhaustive_grid": 32, "budget": 99}})");
  DistillFlags flags = Distill("tree", "tune", file);
  absl::StatusOr<v1::DistillSpec> spec = BuildDistillSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->tune().exhaustive_grid(), 32);
  flags.exhaustive_grid = 4;
  spec = BuildDistillSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->tune().exhaustive_grid(), 4) << "--exhaustive-grid wins over the file";
  EXPECT_EQ(spec->tune().budget(), 99);
}

TEST(BuildDistillSpecTest, RefusesOptionsFileKeysThatAreNotOptions) {
  TempDir tmp;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"dataset": "j2"})", "dataset"},
      {R"({"student": "STUDENT_LOGREG"})", "student"},
      {R"({"tree": {"depth": 2}})", "depth"},
      {R"({"trees": {}})", "trees"},
      {R"({"dagger": {"q_estimator": "Q_ESTIMATOR_MAGIC"}})", "q_estimator"},
  };
  for (const auto& [text, key] : cases) {
    const std::string file = tmp.Write("options.json", text);
    absl::StatusOr<v1::DistillSpec> spec = BuildDistillSpec(Distill("tree", "bc", file));
    ASSERT_EQ(spec.status().code(), absl::StatusCode::kInvalidArgument) << text;
    EXPECT_NE(spec.status().message().find(key), std::string::npos) << spec.status();
    EXPECT_NE(spec.status().message().find("--options"), std::string::npos) << spec.status();
  }
}

TEST(BuildDistillSpecTest, RefusesUnknownStudentOrMethodNames) {
  EXPECT_EQ(BuildDistillSpec(Distill("forest")).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BuildDistillSpec(Distill("tree", "boosting")).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(BuildPipelineSpecTest, ExpandsAllAndLeavesDefaultsToTheServer) {
  absl::StatusOr<v1::PipelineSpec> spec = BuildPipelineSpec(Pipeline("all"));
  ASSERT_TRUE(spec.ok()) << spec.status();
  ASSERT_EQ(spec->env_ids_size(), 3);
  EXPECT_EQ(spec->env_ids(0), "CartPole-v1");
  EXPECT_EQ(spec->env_ids(2), "Acrobot-v1");
  EXPECT_FALSE(spec->has_timesteps());
  EXPECT_FALSE(spec->has_steps());
  EXPECT_FALSE(spec->has_episodes());
  EXPECT_FALSE(spec->has_logreg()) << "logreg defaults to true on the server";
  EXPECT_EQ(spec->depths_size(), 0);
  EXPECT_EQ(spec->methods_size(), 0);
  EXPECT_EQ(spec->command(), "xrlctl pipeline --env all");
  EXPECT_FALSE(spec->has_tune());
}

TEST(BuildPipelineSpecTest, MapsTheTuneFlagsAndShowsThemInTheCommand) {
  PipelineFlags flags = Pipeline("MountainCar-v0");
  flags.methods = {"tune"};
  flags.tune_budget = 500;
  flags.tune_search_episodes = 50;
  flags.tune_seed = 3;
  flags.exhaustive_grid = 0;  // off: sent as set
  absl::StatusOr<v1::PipelineSpec> spec = BuildPipelineSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  ASSERT_TRUE(spec->has_tune());
  EXPECT_EQ(spec->tune().budget(), 500);
  EXPECT_EQ(spec->tune().search_episodes(), 50);
  EXPECT_EQ(spec->tune().seed(), 3u);
  ASSERT_TRUE(spec->tune().has_exhaustive_grid());
  EXPECT_EQ(spec->tune().exhaustive_grid(), 0);
  EXPECT_FALSE(spec->tune().has_initial_sigma()) << "unset flags stay unset";
  EXPECT_EQ(spec->command(),
            "xrlctl pipeline --env MountainCar-v0 --methods tune --tune-budget 500 "
            "--tune-search-episodes 50 --tune-seed 3 --exhaustive-grid 0");
}

TEST(BuildPipelineSpecTest, MapsTheQEstimatorAndShowsItInTheCommand) {
  PipelineFlags flags = Pipeline("CartPole-v1");
  flags.methods = {"viper"};
  flags.q_estimator = "rollout";
  absl::StatusOr<v1::PipelineSpec> spec = BuildPipelineSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->q_estimator(), v1::Q_ESTIMATOR_ROLLOUT);
  EXPECT_EQ(spec->command(),
            "xrlctl pipeline --env CartPole-v1 --methods viper --q-estimator rollout");
  EXPECT_EQ(BuildPipelineSpec(Pipeline("CartPole-v1"))->q_estimator(), v1::Q_ESTIMATOR_UNSPECIFIED);
}

TEST(BuildPipelineSpecTest, MapsTheTeachersAndShowsThemInTheCommand) {
  PipelineFlags flags;  // no --env: the server takes the teachers' environments
  flags.teachers = {"j0123456789abcdef", "jfedcba9876543210"};
  absl::StatusOr<v1::PipelineSpec> spec = BuildPipelineSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_TRUE(spec->env_ids().empty());
  EXPECT_EQ(std::vector<std::string>(spec->teachers().begin(), spec->teachers().end()),
            flags.teachers);
  EXPECT_EQ(spec->command(),
            "xrlctl pipeline --teacher j0123456789abcdef --teacher jfedcba9876543210");
  flags.envs = {"CartPole-v1"};
  EXPECT_EQ(BuildPipelineSpec(flags)->command(),
            "xrlctl pipeline --env CartPole-v1 --teacher j0123456789abcdef --teacher "
            "jfedcba9876543210");
  EXPECT_TRUE(BuildPipelineSpec(Pipeline("CartPole-v1"))->teachers().empty());
}

TEST(BuildPipelineSpecTest, MapsMethodsDepthsAndNoLogreg) {
  PipelineFlags flags = Pipeline("CartPole-v1");
  flags.seed = 18446744073709551615u;
  flags.timesteps = 20000;
  flags.depths = {1, 2};
  flags.methods = {"bc", "dagger", "viper"};
  flags.no_logreg = true;
  absl::StatusOr<v1::PipelineSpec> spec = BuildPipelineSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->seed(), 18446744073709551615u);
  EXPECT_EQ(spec->timesteps(), 20000);
  ASSERT_EQ(spec->methods_size(), 3);
  EXPECT_EQ(spec->methods(0), v1::METHOD_BC);
  EXPECT_EQ(spec->methods(1), v1::METHOD_DAGGER);
  EXPECT_EQ(spec->methods(2), v1::METHOD_VIPER);
  EXPECT_EQ(spec->depths_size(), 2);
  ASSERT_TRUE(spec->has_logreg());
  EXPECT_FALSE(spec->logreg());
  EXPECT_EQ(spec->command(),
            "xrlctl pipeline --env CartPole-v1 --seed 18446744073709551615 --timesteps 20000 "
            "--depths 1,2 --methods bc,dagger,viper --no-logreg");
}

TEST(BuildPipelineSpecTest, FrontierFillsOnlyWhatIsNotGiven) {
  PipelineFlags flags = Pipeline("CartPole-v1");
  flags.depths = {2};
  flags.frontier = true;
  absl::StatusOr<v1::PipelineSpec> spec = BuildPipelineSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->depths_size(), 1);
  EXPECT_EQ(spec->methods_size(), 3);
  flags.depths.clear();
  spec = BuildPipelineSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(spec->depths_size(), 6);
}

TEST(BuildPipelineSpecTest, EnvSetsExpandInOrderAndMixWithIds) {
  PipelineFlags flags = Pipeline("paper");
  flags.envs.push_back("continuous");
  absl::StatusOr<v1::PipelineSpec> spec = BuildPipelineSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  EXPECT_EQ(std::vector<std::string>(spec->env_ids().begin(), spec->env_ids().end()),
            (std::vector<std::string>{"CartPole-v1", "MountainCar-v0", "Acrobot-v1", "Pendulum-v1",
                                      "MountainCarContinuous-v0"}));
  EXPECT_EQ(spec->command(), "xrlctl pipeline --env paper,continuous");
  // With a continuous environment --frontier leaves viper out (the server refuses it there).
  flags = Pipeline("continuous");
  flags.frontier = true;
  spec = BuildPipelineSpec(flags);
  ASSERT_TRUE(spec.ok()) << spec.status();
  ASSERT_EQ(spec->methods_size(), 2);
  EXPECT_EQ(spec->methods(0), v1::METHOD_BC);
  EXPECT_EQ(spec->methods(1), v1::METHOD_DAGGER);
}

}  // namespace
}  // namespace xrl::client
