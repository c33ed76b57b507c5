// The proto <-> core conversions, field by field: every field of a core struct set to a distinct
// value, converted, and every proto field checked.
#include "server/proto_convert.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <span>

#include "core/envs/registry.h"
#include "core/explain/decision_explanation.h"
#include "core/rl/continuous_policy.h"
#include "tests/server/job_test_fixture.h"

namespace xrl::server {
namespace {

using testing::ProtoEquals;

const envs::EnvSpec& Env(const std::string& id) { return **envs::FindEnv(id); }

TEST(ProtoConvertTest, MethodAndStudentNames) {
  EXPECT_EQ(MethodName(v1::METHOD_BC), "bc");
  EXPECT_EQ(MethodName(v1::METHOD_DAGGER), "dagger");
  EXPECT_EQ(MethodName(v1::METHOD_VIPER), "viper");
  EXPECT_EQ(MethodName(v1::METHOD_TUNE), "tune");
  EXPECT_EQ(MethodName(v1::METHOD_UNSPECIFIED), "bc");
  EXPECT_EQ(StudentName(v1::STUDENT_TREE), "tree");
  EXPECT_EQ(StudentName(v1::STUDENT_LOGREG), "logreg");
  EXPECT_EQ(StudentName(v1::STUDENT_LINEAR), "linear");
  EXPECT_EQ(StudentName(v1::STUDENT_UNSPECIFIED), "");
}

// Every hyperparameter differs from the defaults (and, where the type allows, from the others).
rl::PpoConfig DistinctPpoConfig() {
  rl::PpoConfig c;
  c.env_id = "Acrobot-v1";
  c.total_timesteps = 4242;
  c.seed = 99;
  c.num_envs = 3;
  c.n_steps = 5;
  c.batch_size = 7;
  c.n_epochs = 11;
  c.gamma = 0.913;
  c.gae_lambda = 0.817;
  c.learning_rate = 0.00123;
  c.linear_lr = false;
  c.clip_range = 0.271;
  c.linear_clip = false;
  c.ent_coef = 0.031;
  c.vf_coef = 0.61;
  c.max_grad_norm = 0.73;
  c.normalize_advantage = false;
  c.normalize_obs = true;
  c.normalize_reward = true;
  c.clip_obs = 8.5;
  c.clip_reward = 9.5;
  c.hidden = {17, 19, 23};
  c.activation = "relu";
  c.adam_epsilon = 3e-7;
  c.threads = 2;
  c.eval_interval = 12345;
  c.eval_episodes = 13;
  c.eval_seed = 777;
  return c;
}

TEST(ProtoConvertTest, PpoConfigToProtoSetsEveryField) {
  const rl::PpoConfig c = DistinctPpoConfig();
  const v1::PpoOverrides p = ToProto(c);
  EXPECT_EQ(p.num_envs(), 3);
  EXPECT_EQ(p.n_steps(), 5);
  EXPECT_EQ(p.batch_size(), 7);
  EXPECT_EQ(p.n_epochs(), 11);
  EXPECT_EQ(p.gamma(), 0.913);
  EXPECT_EQ(p.gae_lambda(), 0.817);
  EXPECT_EQ(p.learning_rate(), 0.00123);
  EXPECT_FALSE(p.linear_lr());
  EXPECT_EQ(p.clip_range(), 0.271);
  EXPECT_FALSE(p.linear_clip());
  EXPECT_EQ(p.ent_coef(), 0.031);
  EXPECT_EQ(p.vf_coef(), 0.61);
  EXPECT_EQ(p.max_grad_norm(), 0.73);
  EXPECT_FALSE(p.normalize_advantage());
  EXPECT_TRUE(p.normalize_obs());
  EXPECT_TRUE(p.normalize_reward());
  EXPECT_EQ(p.clip_obs(), 8.5);
  EXPECT_EQ(p.clip_reward(), 9.5);
  EXPECT_EQ(std::vector<int>(p.hidden().begin(), p.hidden().end()), (std::vector<int>{17, 19, 23}));
  EXPECT_EQ(p.activation(), "relu");
  EXPECT_EQ(p.adam_epsilon(), 3e-7);
  EXPECT_EQ(p.threads(), 2);
  EXPECT_EQ(p.eval_interval(), 12345);
  EXPECT_EQ(p.eval_episodes(), 13);
  EXPECT_EQ(p.eval_seed(), 777u);
  // A normalised spec: every optional field is present, even those equal to proto defaults;
  // the Gaussian-only ones (26 and up) are absent from a discrete configuration and present in a
  // Gaussian one.
  const v1::PpoOverrides defaults = ToProto(rl::PpoConfig{});
  const v1::PpoOverrides gaussian = ToProto(*rl::GaussianPpoPreset("Pendulum-v1"));
  const google::protobuf::Descriptor* d = v1::PpoOverrides::descriptor();
  const google::protobuf::Reflection* r = v1::PpoOverrides::GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const google::protobuf::FieldDescriptor* f = d->field(i);
    if (f->is_repeated()) {
      EXPECT_GT(r->FieldSize(defaults, f), 0) << f->name();
    } else {
      EXPECT_EQ(r->HasField(defaults, f), f->number() < 26) << f->name();
      EXPECT_TRUE(r->HasField(gaussian, f)) << f->name();
    }
  }
  EXPECT_EQ(FirstGaussianOverride(defaults), "");
  EXPECT_EQ(FirstGaussianOverride(gaussian), "log_std_init");
}

TEST(ProtoConvertTest, GaussianOverridesOntoAnotherConfigGiveTheOriginal) {
  const rl::GaussianPpoConfig original = *rl::GaussianPpoPreset("MountainCarContinuous-v0");
  rl::GaussianPpoConfig other = *rl::GaussianPpoPreset("Pendulum-v1");
  other.ppo.env_id = original.ppo.env_id;
  other.ppo.total_timesteps = original.ppo.total_timesteps;
  other.ppo.seed = original.ppo.seed;
  ASSERT_NE(rl::ToJson(other), rl::ToJson(original));
  ApplyOverrides(ToProto(original), &other);
  EXPECT_EQ(rl::ToJson(other), rl::ToJson(original));
}

TEST(ProtoConvertTest, PpoOverridesOntoAnotherConfigGiveTheOriginal) {
  const rl::PpoConfig original = DistinctPpoConfig();
  rl::PpoConfig other = *rl::PpoPreset("MountainCar-v0");
  // Not hyperparameters: TrainSpec's own fields.
  other.env_id = original.env_id;
  other.total_timesteps = original.total_timesteps;
  other.seed = original.seed;
  ASSERT_NE(rl::ToJson(other), rl::ToJson(original));
  ApplyOverrides(ToProto(original), &other);
  EXPECT_EQ(rl::ToJson(other), rl::ToJson(original));
}

TEST(ProtoConvertTest, UnsetOverridesKeepTheBase) {
  const rl::PpoConfig base = DistinctPpoConfig();
  rl::PpoConfig c = base;
  ApplyOverrides(v1::PpoOverrides(), &c);
  EXPECT_EQ(rl::ToJson(c), rl::ToJson(base));
  // One set field changes that field only; an empty hidden list keeps the base's layers.
  v1::PpoOverrides one;
  one.set_gamma(0.5);
  one.set_linear_lr(true);
  ApplyOverrides(one, &c);
  rl::PpoConfig expected = base;
  expected.gamma = 0.5;
  expected.linear_lr = true;
  EXPECT_EQ(rl::ToJson(c), rl::ToJson(expected));
  EXPECT_EQ(c.hidden, base.hidden);
}

TEST(ProtoConvertTest, CartOptionsBothWays) {
  students::CartOptions o;
  o.max_depth = 7;
  o.min_samples_split = 9;
  o.min_samples_leaf = 4;
  o.criterion = "entropy";
  o.merge_same_action_leaves = true;
  o.random_state = 4294967295;
  const v1::TreeOptions p = ToProto(o);
  EXPECT_EQ(p.max_depth(), 7);
  EXPECT_EQ(p.min_samples_split(), 9);
  EXPECT_EQ(p.min_samples_leaf(), 4);
  EXPECT_EQ(p.criterion(), "entropy");
  EXPECT_TRUE(p.merge_same_action_leaves());
  EXPECT_EQ(p.random_state(), 4294967295);
  EXPECT_EQ(students::ToJson(CartOptionsFrom(p)), students::ToJson(o));

  // Unset fields keep the base (the core defaults unless given); set ones override.
  EXPECT_EQ(students::ToJson(CartOptionsFrom(v1::TreeOptions())),
            students::ToJson(students::CartOptions{}));
  EXPECT_EQ(students::ToJson(CartOptionsFrom(v1::TreeOptions(), o)), students::ToJson(o));
  v1::TreeOptions depth;
  depth.set_max_depth(2);
  depth.set_merge_same_action_leaves(false);
  students::CartOptions expected = o;
  expected.max_depth = 2;
  expected.merge_same_action_leaves = false;
  EXPECT_EQ(students::ToJson(CartOptionsFrom(depth, o)), students::ToJson(expected));
}

TEST(ProtoConvertTest, RegressionTreeOptionsKeepTheRandomState) {
  students::CartOptions o = students::RegressionCartDefaults();
  o.max_depth = 5;
  o.random_state = 42;
  const v1::TreeOptions p = ToProto(o);
  EXPECT_EQ(p.random_state(), 42);
  EXPECT_EQ(p.criterion(), "squared_error");
  EXPECT_EQ(CartOptionsFrom(p), o);
  // Unset fields keep the base; a set random_state overrides it.
  EXPECT_EQ(CartOptionsFrom(v1::TreeOptions(), o), o);
  v1::TreeOptions seed;
  seed.set_random_state(7);
  students::CartOptions expected = o;
  expected.random_state = 7;
  EXPECT_EQ(CartOptionsFrom(seed, o), expected);
}

TEST(ProtoConvertTest, LogRegOptionsBothWays) {
  students::LogRegOptions o;
  o.C = 0.25;
  o.standardize = true;
  o.max_iter = 37;
  o.tol = 1e-6;
  const v1::LogRegOptions p = ToProto(o);
  EXPECT_EQ(p.c(), 0.25);
  EXPECT_TRUE(p.standardize());
  EXPECT_EQ(p.max_iter(), 37);
  EXPECT_EQ(p.tol(), 1e-6);
  EXPECT_EQ(students::ToJson(LogRegOptionsFrom(p)), students::ToJson(o));
  EXPECT_EQ(students::ToJson(LogRegOptionsFrom(v1::LogRegOptions())),
            students::ToJson(students::LogRegOptions{}));
  EXPECT_EQ(students::ToJson(LogRegOptionsFrom(v1::LogRegOptions(), o)), students::ToJson(o));
  v1::LogRegOptions c;
  c.set_c(4.0);
  c.set_standardize(false);
  students::LogRegOptions expected = o;
  expected.C = 4.0;
  expected.standardize = false;
  EXPECT_EQ(students::ToJson(LogRegOptionsFrom(c, o)), students::ToJson(expected));
}

imitation::DaggerOptions DistinctDaggerOptions() {
  imitation::DaggerOptions o;
  o.iterations = 7;
  o.steps_per_iteration = 333;
  o.beta_decay = 0.37;
  o.rollout_seed = 444;
  o.eval_episodes = 55;
  o.eval_seed = 666;
  o.seed = 888;
  o.viper = true;
  o.q.estimator = imitation::QEstimator::kRollout;
  o.q.gamma = 0.93;
  o.q.horizon = 17;
  return o;
}

TEST(ProtoConvertTest, DaggerOptionsBothWays) {
  const imitation::DaggerOptions o = DistinctDaggerOptions();
  const v1::DaggerOptions p = ToProto(o);
  EXPECT_EQ(p.iterations(), 7);
  EXPECT_EQ(p.steps_per_iteration(), 333);
  EXPECT_EQ(p.beta_decay(), 0.37);
  EXPECT_EQ(p.rollout_seed(), 444u);
  EXPECT_EQ(p.eval_episodes(), 55);
  EXPECT_EQ(p.eval_seed(), 666u);
  EXPECT_EQ(p.seed(), 888u);
  EXPECT_EQ(p.q_estimator(), v1::Q_ESTIMATOR_ROLLOUT);
  EXPECT_EQ(p.gamma(), 0.93);
  EXPECT_EQ(p.horizon(), 17);
  EXPECT_EQ(ToProto(imitation::DaggerOptions{}).q_estimator(), v1::Q_ESTIMATOR_CRITIC);

  // `viper` is the method's, kept from the base.
  imitation::DaggerOptions base;
  base.viper = false;
  imitation::DaggerOptions back = DaggerOptionsFrom(p, base);
  EXPECT_FALSE(back.viper);
  back.viper = true;
  EXPECT_EQ(imitation::ToJson(back), imitation::ToJson(o));

  // Unset fields (and an unspecified estimator) keep the base.
  EXPECT_EQ(imitation::ToJson(DaggerOptionsFrom(v1::DaggerOptions(), o)), imitation::ToJson(o));
  v1::DaggerOptions some;
  some.set_iterations(2);
  some.set_q_estimator(v1::Q_ESTIMATOR_CRITIC);
  imitation::DaggerOptions expected = o;
  expected.iterations = 2;
  expected.q.estimator = imitation::QEstimator::kCritic;
  EXPECT_EQ(imitation::ToJson(DaggerOptionsFrom(some, o)), imitation::ToJson(expected));
}

TEST(ProtoConvertTest, TuneOptionsBothWays) {
  tune::TuneOptions o;
  o.search_episodes = 21;
  o.search_seed = 71234;
  o.budget = 456;
  o.seed = 9;
  o.initial_sigma = 0.35;
  o.tune_leaf_actions = false;
  o.tune_split_features = true;
  o.round_digits = 3;
  const v1::TuneOptions p = ToProto(o);
  EXPECT_EQ(p.search_episodes(), 21);
  EXPECT_EQ(p.search_seed(), 71234u);
  EXPECT_EQ(p.budget(), 456);
  EXPECT_EQ(p.seed(), 9u);
  EXPECT_EQ(p.initial_sigma(), 0.35);
  EXPECT_FALSE(p.tune_leaf_actions());
  EXPECT_TRUE(p.tune_split_features());
  EXPECT_EQ(p.round_digits(), 3);
  EXPECT_EQ(TuneOptionsFrom(p), o);
  // Every field is present in a normalised spec, even one equal to the proto default.
  const v1::TuneOptions defaults = ToProto(tune::TuneOptions{});
  EXPECT_TRUE(defaults.has_seed());
  EXPECT_TRUE(defaults.has_round_digits());
  EXPECT_TRUE(defaults.has_tune_split_features());

  EXPECT_EQ(TuneOptionsFrom(v1::TuneOptions()), tune::TuneOptions{});
  EXPECT_EQ(TuneOptionsFrom(v1::TuneOptions(), o), o);
  v1::TuneOptions some;
  some.set_budget(10);
  some.set_tune_split_features(false);
  tune::TuneOptions expected = o;
  expected.budget = 10;
  expected.tune_split_features = false;
  EXPECT_EQ(TuneOptionsFrom(some, o), expected);
}

TEST(ProtoConvertTest, TuneResultFiguresToProto) {
  tune::TuneResult r;
  r.start_search_return = 120.5;
  r.search_return = 480.25;
  r.evaluations = 2999;
  r.wall_seconds = 3.75;
  r.rounded = true;
  r.cmaes_runs = 4;
  r.leaf_changes = 2;
  r.feature_changes = 1;
  const v1::TuneFigures p = ToProto(r);
  EXPECT_EQ(p.start_search_return(), 120.5);
  EXPECT_EQ(p.search_return(), 480.25);
  EXPECT_EQ(p.evaluations(), 2999);
  EXPECT_EQ(p.wall_seconds(), 3.75);
  EXPECT_TRUE(p.rounded());
  EXPECT_EQ(p.cmaes_runs(), 4);
  EXPECT_EQ(p.leaf_changes(), 2);
  EXPECT_EQ(p.feature_changes(), 1);
  EXPECT_FALSE(p.has_start_tree());  // the caller adds the start tree
}

TEST(ProtoConvertTest, TrainProgressToMetrics) {
  rl::TrainProgress t;
  t.iteration = 3;
  t.timesteps = 768;
  t.total_timesteps = 2048;
  t.episodes = 21;
  t.mean_return = 35.5;
  t.mean_length = 36.5;
  t.policy_loss = -0.011;
  t.value_loss = 12.25;
  t.entropy = 0.68;
  t.approx_kl = 0.0042;
  t.clip_fraction = 0.125;
  t.learning_rate = 0.0009;
  t.clip_range = 0.18;
  t.steps_per_second = 5120.5;
  const v1::TrainMetrics m = ToProto(t);
  EXPECT_EQ(m.timesteps(), 768);
  EXPECT_EQ(m.total_timesteps(), 2048);
  EXPECT_EQ(m.episodes(), 21);
  EXPECT_EQ(m.mean_return(), 35.5);
  EXPECT_EQ(m.mean_length(), 36.5);
  EXPECT_EQ(m.policy_loss(), -0.011);
  EXPECT_EQ(m.value_loss(), 12.25);
  EXPECT_EQ(m.entropy(), 0.68);
  EXPECT_EQ(m.approx_kl(), 0.0042);
  EXPECT_EQ(m.clip_fraction(), 0.125);
  EXPECT_EQ(m.steps_per_second(), 5120.5);
}

TEST(ProtoConvertTest, DaggerRoundToProto) {
  imitation::DaggerRound r;
  r.iteration = 4;
  r.beta = 0.0625;
  r.rows = 5000;
  r.teacher_share = 0.07;
  r.eval_mean_return = 480.5;
  r.eval_std_return = 12.5;
  r.train_accuracy = 0.955;
  r.mean_weight = 3.25;
  const v1::DaggerRound p = ToProto(r);
  EXPECT_EQ(p.iteration(), 4);
  EXPECT_EQ(p.beta(), 0.0625);
  EXPECT_EQ(p.rows(), 5000);
  EXPECT_EQ(p.teacher_share(), 0.07);
  EXPECT_EQ(p.eval_mean_return(), 480.5);
  EXPECT_EQ(p.eval_std_return(), 12.5);
  EXPECT_EQ(p.train_accuracy(), 0.955);
  EXPECT_EQ(p.mean_weight(), 3.25);
}

// Issue 24: continuous VIPER rounds compute their mean weight, but the converter wrote 1.0.
TEST(ProtoConvertTest, ContinuousDaggerRoundToProtoKeepsTheMeanWeight) {
  imitation::ContinuousDaggerRound r;
  r.iteration = 2;
  r.beta = 0.25;
  r.rows = 3000;
  r.teacher_share = 0.3;
  r.eval_mean_return = -160.5;
  r.eval_std_return = 20.25;
  r.train_r_squared = 0.875;
  r.mean_weight = 0.4375;
  const v1::DaggerRound p = ToProto(r);
  EXPECT_EQ(p.iteration(), 2);
  EXPECT_EQ(p.beta(), 0.25);
  EXPECT_EQ(p.rows(), 3000);
  EXPECT_EQ(p.teacher_share(), 0.3);
  EXPECT_EQ(p.eval_mean_return(), -160.5);
  EXPECT_EQ(p.eval_std_return(), 20.25);
  EXPECT_EQ(p.train_r_squared(), 0.875);
  EXPECT_EQ(p.mean_weight(), 0.4375);
  // DAgger rounds (no weights) report 1, as the discrete ones do.
  EXPECT_EQ(ToProto(imitation::ContinuousDaggerRound{}).mean_weight(), 1.0);
}

TEST(ProtoConvertTest, EvalResultToProto) {
  eval::EvalResult e;
  e.returns = {10.0, 20.0, 31.0};
  e.lengths = {10, 20, 31};
  e.mean = 20.25;
  e.std = 8.5;
  e.min = 10.0;
  e.max = 31.0;
  e.reward_threshold = 475.0;
  e.solved = true;
  const v1::EvaluateResult p = ToProto(e);
  EXPECT_EQ(p.episodes(), 3);
  EXPECT_EQ(p.mean_return(), 20.25);
  EXPECT_EQ(p.std_return(), 8.5);
  EXPECT_EQ(p.min_return(), 10.0);
  EXPECT_EQ(p.max_return(), 31.0);
  EXPECT_EQ(std::vector<double>(p.returns().begin(), p.returns().end()), e.returns);
  EXPECT_EQ(std::vector<int>(p.lengths().begin(), p.lengths().end()), e.lengths);
  EXPECT_TRUE(p.solved());
  EXPECT_EQ(p.reward_threshold(), 475.0);
  EXPECT_FALSE(p.has_fidelity());  // only a student's evaluation against its teacher has one
}

// Root: pole angle (feature 2) <= 0.0125 goes left to "push left", else right to "push right".
students::DecisionTree SmallTree(const std::string& env_id) {
  std::vector<students::TreeNode> nodes(3);
  nodes[0] = {.feature = 2,
              .threshold = 0.0125,
              .left = 1,
              .right = 2,
              .samples = 10,
              .weighted_samples = 12.5,
              .impurity = 0.48,
              .value = {6.0, 6.5},
              .action = 1};
  nodes[1] = {.samples = 4, .weighted_samples = 5.0, .impurity = 0.32, .value = {4.0, 1.0}};
  nodes[2] = {
      .samples = 6, .weighted_samples = 7.5, .impurity = 0.1, .value = {2.0, 5.5}, .action = 1};
  return students::DecisionTree(env_id, 4, 2, nodes, "entropy");
}

TEST(ProtoConvertTest, TreeModelHasEveryNodeWithTheRegistryNames) {
  const envs::EnvSpec& cartpole = Env("CartPole-v1");
  const v1::TreeModel p = ToProto(SmallTree("CartPole-v1"));
  EXPECT_EQ(p.env_id(), "CartPole-v1");
  EXPECT_EQ(p.criterion(), "entropy");
  EXPECT_EQ(p.depth(), 1);
  EXPECT_EQ(p.n_leaves(), 2);
  ASSERT_EQ(p.nodes_size(), 3);
  const v1::TreeNode& root = p.nodes(0);
  EXPECT_EQ(root.feature(), 2);
  EXPECT_EQ(root.feature_name(), cartpole.observation_names[2]);
  EXPECT_FALSE(root.feature_name().empty());
  EXPECT_EQ(root.threshold(), 0.0125);
  EXPECT_EQ(root.left(), 1);
  EXPECT_EQ(root.right(), 2);
  EXPECT_EQ(root.samples(), 10);
  EXPECT_EQ(root.weighted_samples(), 12.5);
  EXPECT_EQ(root.impurity(), 0.48);
  EXPECT_EQ(std::vector<double>(root.value().begin(), root.value().end()),
            (std::vector<double>{6.0, 6.5}));
  EXPECT_EQ(root.action(), 1);
  EXPECT_EQ(root.action_name(), cartpole.action_names[1]);
  const v1::TreeNode& left = p.nodes(1);
  EXPECT_EQ(left.feature(), -1);
  EXPECT_EQ(left.feature_name(), "");
  EXPECT_EQ(left.left(), -1);
  EXPECT_EQ(left.right(), -1);
  EXPECT_EQ(left.samples(), 4);
  EXPECT_EQ(left.weighted_samples(), 5.0);
  EXPECT_EQ(left.impurity(), 0.32);
  EXPECT_EQ(left.action(), 0);
  EXPECT_EQ(left.action_name(), cartpole.action_names[0]);
  EXPECT_NE(left.action_name(), root.action_name());
  EXPECT_EQ(p.nodes(2).impurity(), 0.1);
  EXPECT_EQ(p.nodes(2).value(1), 5.5);

  // An environment the registry does not know has no names (and nothing breaks).
  const v1::TreeModel unknown = ToProto(SmallTree("Unknown-v9"));
  EXPECT_EQ(unknown.nodes(0).feature_name(), "");
  EXPECT_EQ(unknown.nodes(0).action_name(), "");
  EXPECT_EQ(unknown.nodes(0).feature(), 2);
}

// A regression tree's summary: its criterion, each node's mean action as value, action 0 and the
// action components' names.
TEST(ProtoConvertTest, RegressionTreeModelNamesTheActionComponents) {
  std::vector<students::TreeNode> nodes(3);
  nodes[0] = {.feature = 1,
              .threshold = -0.5,
              .left = 1,
              .right = 2,
              .samples = 8,
              .weighted_samples = 8.0,
              .impurity = 0.75,
              .value = {0.25}};
  nodes[1] = {.samples = 3, .weighted_samples = 3.0, .impurity = 0.5, .value = {-1.5}};
  nodes[2] = {.samples = 5, .weighted_samples = 5.0, .impurity = 0.125, .value = {1.25}};
  const students::RegressionTree tree("Pendulum-v1", 3, {-2.0f}, {2.0f}, nodes);
  const v1::TreeModel p = ToProto(tree);
  EXPECT_EQ(p.env_id(), "Pendulum-v1");
  EXPECT_EQ(p.criterion(), "squared_error");
  EXPECT_EQ(p.depth(), 1);
  EXPECT_EQ(p.n_leaves(), 2);
  ASSERT_EQ(p.nodes_size(), 3);
  EXPECT_EQ(p.nodes(0).feature_name(), Env("Pendulum-v1").observation_names[1]);
  EXPECT_EQ(p.nodes(1).feature_name(), "");
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(p.nodes(i).action(), 0);
    EXPECT_EQ(p.nodes(i).action_name(), "Torque");
    ASSERT_EQ(p.nodes(i).value_size(), 1);
    EXPECT_EQ(p.nodes(i).value(0), nodes[i].value[0]);
    EXPECT_EQ(p.nodes(i).impurity(), nodes[i].impurity);
    EXPECT_EQ(p.nodes(i).samples(), nodes[i].samples);
  }
  EXPECT_EQ(p.nodes(0).threshold(), -0.5);
}

TEST(ProtoConvertTest, TreeFromProtoGivesTheTreeBack) {
  const students::DecisionTree tree = SmallTree("CartPole-v1");
  const absl::StatusOr<students::DecisionTree> back = TreeFromProto(ToProto(tree));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->Equal(tree));
  EXPECT_EQ(back->criterion(), "entropy");
  EXPECT_EQ(back->env_id(), "CartPole-v1");

  v1::TreeModel malformed = ToProto(tree);
  malformed.mutable_nodes(0)->set_left(7);  // no such node
  EXPECT_EQ(TreeFromProto(malformed).status().code(), absl::StatusCode::kDataLoss);
  malformed = ToProto(tree);
  malformed.mutable_nodes(0)->set_feature(4);  // CartPole has features 0..3
  EXPECT_EQ(TreeFromProto(malformed).status().code(), absl::StatusCode::kDataLoss);
  EXPECT_FALSE(TreeFromProto(ToProto(SmallTree("Unknown-v9"))).ok());
}

// MountainCar-v0 (2 features, 3 actions) states labelled with the given actions by position.
data::Dataset MountainCarData(const std::vector<int>& labels) {
  data::Dataset d;
  d.env_id = "MountainCar-v0";
  d.obs_dim = 2;
  d.num_actions = 3;
  const int n = 60;
  for (int i = 0; i < n; ++i) {
    const float position = -1.1f + 1.6f * static_cast<float>(i) / n;
    const float velocity = 0.001f * static_cast<float>((i * 7) % 11 - 5);
    d.obs.push_back(position);
    d.obs.push_back(velocity);
    // Bands of positions, with every fifth row mislabelled so the fit stays finite.
    const size_t band = static_cast<size_t>(i) * labels.size() / n;
    d.actions.push_back(labels[i % 5 == 0 ? (band + 1) % labels.size() : band]);
  }
  return d;
}

TEST(ProtoConvertTest, TwoClassLogisticModelHasOneRowForTheHigherClass) {
  const envs::EnvSpec& car = Env("MountainCar-v0");
  const absl::StatusOr<students::LogisticRegression> m =
      students::FitLogisticRegression(MountainCarData({0, 2}), {});
  ASSERT_TRUE(m.ok()) << m.status();
  ASSERT_EQ(m->classes(), (std::vector<int>{0, 2}));
  const v1::LogisticModel p = ToProto(*m);
  EXPECT_EQ(p.env_id(), "MountainCar-v0");
  EXPECT_EQ(std::vector<std::string>(p.feature_names().begin(), p.feature_names().end()),
            car.observation_names);
  ASSERT_EQ(p.rows_size(), 1);
  EXPECT_EQ(p.rows(0).action(), 2);
  EXPECT_EQ(p.rows(0).action_name(), car.action_names[2]);
  ASSERT_EQ(p.rows(0).weights_size(), 2);
  EXPECT_EQ(p.rows(0).weights(0), m->coef()(0, 0));
  EXPECT_EQ(p.rows(0).weights(1), m->coef()(0, 1));
  EXPECT_NE(p.rows(0).weights(0), 0.0);
  EXPECT_EQ(p.rows(0).intercept(), m->intercept()(0));
  EXPECT_FALSE(p.standardized());
  EXPECT_EQ(p.feature_mean_size(), 0);
  EXPECT_EQ(p.feature_scale_size(), 0);
  EXPECT_EQ(p.iterations(), m->iterations());
  EXPECT_GT(p.iterations(), 0);
}

TEST(ProtoConvertTest, MulticlassLogisticModelHasARowPerClass) {
  const envs::EnvSpec& car = Env("MountainCar-v0");
  students::LogRegOptions options;
  options.standardize = true;
  const absl::StatusOr<students::LogisticRegression> m =
      students::FitLogisticRegression(MountainCarData({0, 1, 2}), options);
  ASSERT_TRUE(m.ok()) << m.status();
  const v1::LogisticModel p = ToProto(*m);
  ASSERT_EQ(p.rows_size(), 3);
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(p.rows(r).action(), r);
    EXPECT_EQ(p.rows(r).action_name(), car.action_names[r]);
    EXPECT_EQ(p.rows(r).weights(1), m->coef()(r, 1));
    EXPECT_EQ(p.rows(r).intercept(), m->intercept()(r));
  }
  EXPECT_TRUE(p.standardized());
  ASSERT_EQ(p.feature_mean_size(), 2);
  ASSERT_EQ(p.feature_scale_size(), 2);
  EXPECT_EQ(p.feature_mean(0), m->feature_mean()[0]);
  EXPECT_EQ(p.feature_scale(1), m->feature_scale()[1]);
}

explain::DecisionExplanation BaseExplanation() {
  explain::DecisionExplanation e;
  e.env_id = "CartPole-v1";
  e.model = "decision_tree";
  e.observation = {{.feature = 0, .name = "Cart Position", .value = 0.5},
                   {.feature = 1, .name = "Cart Velocity", .value = -1.5}};
  e.action = 1;
  e.action_name = "Push cart to the right";
  e.probabilities = {0.25, 0.75};
  return e;
}

TEST(ProtoConvertTest, TreeExplanationToProto) {
  explain::DecisionExplanation e = BaseExplanation();
  e.tree = explain::TreeDecision{.path = {{.node = 0,
                                           .feature = 1,
                                           .name = "Cart Velocity",
                                           .value = -1.5,
                                           .threshold = 0.25,
                                           .went_left = true,
                                           .text = "Cart Velocity = -1.5 <= 0.25"},
                                          {.node = 1,
                                           .feature = 0,
                                           .name = "Cart Position",
                                           .value = 0.5,
                                           .threshold = 0.125,
                                           .went_left = false,
                                           .text = "Cart Position = 0.5 > 0.125"}},
                                 .leaf_node = 4,
                                 .leaf_samples = 17,
                                 .leaf_value = {3.0, 14.0}};
  const v1::Explanation p = ToProto(e);
  EXPECT_EQ(p.env_id(), "CartPole-v1");
  ASSERT_EQ(p.observation_size(), 2);
  EXPECT_EQ(p.observation(1).feature(), 1);
  EXPECT_EQ(p.observation(1).name(), "Cart Velocity");
  EXPECT_EQ(p.observation(1).value(), -1.5);
  EXPECT_EQ(p.action(), 1);
  EXPECT_EQ(p.action_name(), "Push cart to the right");
  EXPECT_EQ(std::vector<double>(p.probabilities().begin(), p.probabilities().end()),
            e.probabilities);
  ASSERT_EQ(p.model_case(), v1::Explanation::kTree);
  ASSERT_EQ(p.tree().path_size(), 2);
  const v1::PathStep& first = p.tree().path(0);
  EXPECT_EQ(first.node(), 0);
  EXPECT_EQ(first.feature(), 1);
  EXPECT_EQ(first.name(), "Cart Velocity");
  EXPECT_EQ(first.value(), -1.5);
  EXPECT_EQ(first.threshold(), 0.25);
  EXPECT_EQ(first.op(), "<=");
  EXPECT_EQ(first.text(), "Cart Velocity = -1.5 <= 0.25");
  EXPECT_EQ(p.tree().path(1).op(), ">");
  EXPECT_EQ(p.tree().path(1).node(), 1);
  EXPECT_EQ(p.tree().leaf_node(), 4);
  EXPECT_EQ(p.tree().leaf_samples(), 17);
  EXPECT_EQ(std::vector<double>(p.tree().leaf_value().begin(), p.tree().leaf_value().end()),
            (std::vector<double>{3.0, 14.0}));
}

TEST(ProtoConvertTest, LinearAndTeacherExplanationsToProto) {
  explain::DecisionExplanation e = BaseExplanation();
  e.logreg = explain::LinearDecision{
      .contributions =
          {{.action = 1,
            .action_name = "Push cart to the right",
            .logit = 1.75,
            .intercept = 0.25,
            .features = {{.feature = 0, .name = "Cart Position", .contribution = 0.5},
                         {.feature = 1, .name = "Cart Velocity", .contribution = 1.0}}}},
      .standardized = true};
  v1::Explanation p = ToProto(e);
  ASSERT_EQ(p.model_case(), v1::Explanation::kLogreg);
  EXPECT_TRUE(p.logreg().standardized());
  ASSERT_EQ(p.logreg().contributions_size(), 1);
  const v1::ClassContribution& c = p.logreg().contributions(0);
  EXPECT_EQ(c.action(), 1);
  EXPECT_EQ(c.action_name(), "Push cart to the right");
  EXPECT_EQ(c.logit(), 1.75);
  EXPECT_EQ(c.intercept(), 0.25);
  ASSERT_EQ(c.features_size(), 2);
  EXPECT_EQ(c.features(1).feature(), 1);
  EXPECT_EQ(c.features(1).name(), "Cart Velocity");
  EXPECT_EQ(c.features(1).contribution(), 1.0);
  EXPECT_EQ(c.features(0).contribution(), 0.5);

  e.logreg.reset();
  e.teacher = explain::TeacherDecision{.value = 42.5,
                                       .sensitivity = {{.feature = 3,
                                                        .name = "Pole Angular Velocity",
                                                        .d_log_prob = -0.375,
                                                        .resolution = 1e-6,
                                                        .below_resolution = false}},
                                       .margin = 2.5};
  p = ToProto(e);
  ASSERT_EQ(p.model_case(), v1::Explanation::kTeacher);
  EXPECT_EQ(p.teacher().value(), 42.5);
  EXPECT_EQ(p.teacher().margin(), 2.5);
  EXPECT_EQ(p.teacher().sensitivity(0).resolution(), 1e-6);
  // An imported teacher: no critic, so no value.
  explain::DecisionExplanation imported = e;
  imported.teacher->value.reset();
  EXPECT_FALSE(ToProto(imported).teacher().has_value());
  ASSERT_EQ(p.teacher().sensitivity_size(), 1);
  EXPECT_EQ(p.teacher().sensitivity(0).feature(), 3);
  EXPECT_EQ(p.teacher().sensitivity(0).name(), "Pole Angular Velocity");
  EXPECT_EQ(p.teacher().sensitivity(0).d_log_prob(), -0.375);

  // Another kind of policy explains no model.
  e.teacher.reset();
  p = ToProto(e);
  EXPECT_EQ(p.model_case(), v1::Explanation::MODEL_NOT_SET);
  EXPECT_EQ(p.action(), 1);
}

// A Pendulum-v1 policy whose torque is affine in the observation, 0.1 + 0.5 cos - 0.25 sin +
// 0.25 velocity, clipped to [-2, 2], with a fixed state value: its derivatives are known.
class AffinePendulumPolicy final : public rl::ContinuousPolicy {
 public:
  const std::string& env_id() const override { return env_id_; }
  int obs_dim() const override { return 3; }
  int action_dim() const override { return 1; }
  void Act(std::span<const float> obs, std::span<float> action) const override {
    const float a = 0.1f + 0.5f * obs[0] - 0.25f * obs[1] + 0.25f * obs[2];
    action[0] = std::clamp(a, -2.0f, 2.0f);
  }
  std::optional<double> StateValue(std::span<const float>) const override { return -3.5; }

 private:
  const std::string env_id_ = "Pendulum-v1";
};

TEST(ProtoConvertTest, ContinuousTeacherSensitivitiesToProto) {
  const AffinePendulumPolicy policy;
  // Unclipped: the torque is 0.1 + 0.25 - 0.125 + 0.25 = 0.475, so d torque / d feature is the
  // coefficient; float32 rounding of the probed torques (ulp 2^-25 near 0.475) over a 2e-3 wide
  // central difference errs by about 1e-5 at most.
  const std::vector<float> obs = {0.5f, 0.5f, 1.0f};
  absl::StatusOr<explain::ContinuousDecisionExplanation> e = explain::ExplainDecision(policy, obs);
  ASSERT_TRUE(e.ok()) << e.status();
  const v1::Explanation p = ToProto(*e);
  EXPECT_EQ(p.env_id(), "Pendulum-v1");
  ASSERT_EQ(p.action_values_size(), 1);
  EXPECT_NEAR(p.action_values(0), 0.475, 1e-6);
  ASSERT_EQ(p.model_case(), v1::Explanation::kTeacher);
  EXPECT_EQ(p.teacher().value(), -3.5);
  EXPECT_FALSE(p.teacher().has_margin());  // no margin for continuous actions
  const std::vector<double> slopes = {0.5, -0.25, 0.25};
  ASSERT_EQ(p.teacher().sensitivity_size(), 3);
  for (int j = 0; j < 3; ++j) {
    const v1::FeatureSensitivity& s = p.teacher().sensitivity(j);
    EXPECT_EQ(s.feature(), j);
    ASSERT_EQ(s.d_action_size(), 1) << j;
    EXPECT_NEAR(s.d_action(0), slopes[j], 2e-5) << j;
    EXPECT_EQ(s.d_log_prob(), 0.0) << j;  // a discrete teacher's figure, unset here
    // 4 float32 epsilons times the largest probed |torque| (0.475 + |slope| * h), over the step
    // h = 1e-3 (every |feature| <= 1).
    const double h = 1e-3;
    const double expected = 4.0 * (0.475 + std::abs(slopes[j]) * h) * 0x1p-23 / h;
    EXPECT_NEAR(s.resolution(), expected, 1e-3 * expected) << j;
    EXPECT_FALSE(s.below_resolution()) << j;
  }
  EXPECT_EQ(p.teacher().sensitivity(2).name(),
            (**envs::FindEnv("Pendulum-v1")).observation_names[2]);

  // Clipped at 2 (0.1 + 0.5 + 0.25 + 2 = 2.85, and stays above 2 within every step): no feature
  // moves the action, every sensitivity is 0 and below resolution.
  const std::vector<float> clipped = {1.0f, -1.0f, 8.0f};
  const v1::Explanation q = ToProto(*explain::ExplainDecision(policy, clipped));
  EXPECT_EQ(q.action_values(0), 2.0);
  ASSERT_EQ(q.teacher().sensitivity_size(), 3);
  for (const v1::FeatureSensitivity& s : q.teacher().sensitivity()) {
    EXPECT_EQ(s.d_action(0), 0.0) << s.name();
    EXPECT_TRUE(s.below_resolution()) << s.name();
    EXPECT_GT(s.resolution(), 0.0) << s.name();
  }
}

TEST(ProtoConvertTest, CounterfactualsAreAddedToAnExplanation) {
  explain::Counterfactuals c;
  c.action = 1;
  c.action_name = "Push cart to the right";
  c.feature_std = {0.5, 1.0, 0.25, 2.0};
  c.per_feature = {{.feature = 2,
                    .name = "Pole Angle",
                    .value = 0.0125,
                    .change = -0.0375,
                    .scaled_change = 0.15,
                    .action = 0,
                    .action_name = "Push cart to the left"},
                   {.feature = 0,
                    .name = "Cart Position",
                    .value = 1.5,
                    .change = 1.0,
                    .scaled_change = 2.0,
                    .action = 0,
                    .action_name = "Push cart to the left"}};
  c.nearest = explain::NearestCounterfactual{.observation = {0.5f, -1.5f, 0.0125f, 0.25f},
                                             .distance = 0.15,
                                             .action = 0,
                                             .action_name = "Push cart to the left",
                                             .changes = {c.per_feature[0]}};
  v1::Explanation p = ToProto(BaseExplanation());
  AddCounterfactuals(c, &p);
  EXPECT_EQ(p.action(), 1);  // the explanation's own fields are untouched
  EXPECT_EQ(p.observation_size(), 2);
  ASSERT_EQ(p.counterfactuals_size(), 2);
  const v1::Counterfactual& first = p.counterfactuals(0);
  EXPECT_EQ(first.feature(), 2);
  EXPECT_EQ(first.name(), "Pole Angle");
  EXPECT_EQ(first.value(), 0.0125);
  EXPECT_EQ(first.change(), -0.0375);
  EXPECT_EQ(first.scaled_change(), 0.15);
  EXPECT_EQ(first.action(), 0);
  EXPECT_EQ(first.action_name(), "Push cart to the left");
  EXPECT_EQ(p.counterfactuals(1).feature(), 0);
  EXPECT_EQ(p.counterfactuals(1).scaled_change(), 2.0);
  ASSERT_TRUE(p.has_nearest_counterfactual());
  const v1::NearestCounterfactual& n = p.nearest_counterfactual();
  EXPECT_EQ(std::vector<float>(n.observation().begin(), n.observation().end()),
            c.nearest->observation);
  EXPECT_EQ(n.distance(), 0.15);
  EXPECT_EQ(n.action(), 0);
  EXPECT_EQ(n.action_name(), "Push cart to the left");
  ASSERT_EQ(n.changes_size(), 1);
  EXPECT_EQ(n.changes(0).feature(), 2);
  EXPECT_EQ(n.changes(0).value(), 0.0125);
  EXPECT_EQ(std::vector<double>(p.feature_std().begin(), p.feature_std().end()), c.feature_std);

  // No nearest observation of another action: none is reported.
  c.nearest.reset();
  v1::Explanation q;
  AddCounterfactuals(c, &q);
  EXPECT_FALSE(q.has_nearest_counterfactual());
  EXPECT_EQ(q.counterfactuals_size(), 2);
}

TEST(ProtoConvertTest, LeafRegionToProto) {
  const double inf = std::numeric_limits<double>::infinity();
  explain::Region r;
  r.leaf = 5;
  r.box.lower = {-inf, 0.25, -0.5, -inf};
  r.box.upper = {1.5, inf, 0.75, 2.0};
  r.action = 1;
  r.action_name = "Push cart to the right";
  v1::LeafRegion p = ToProto(r);
  EXPECT_EQ(p.leaf(), 5);
  EXPECT_EQ(std::vector<double>(p.lower().begin(), p.lower().end()), r.box.lower);
  EXPECT_EQ(std::vector<double>(p.upper().begin(), p.upper().end()), r.box.upper);
  EXPECT_EQ(p.action(), 1);
  EXPECT_EQ(p.action_name(), "Push cart to the right");
  EXPECT_EQ(p.states_in_leaf(), 0);  // no dataset given
  EXPECT_EQ(p.share_in_leaf(), 0.0);

  r.states = explain::RegionStates{
      .in_leaf = 40, .in_leaf_and_query = 10, .share_in_leaf = 0.4, .share_in_leaf_and_query = 0.1};
  p = ToProto(r);
  EXPECT_EQ(p.states_in_leaf(), 40);
  EXPECT_EQ(p.states_in_leaf_and_query(), 10);
  EXPECT_EQ(p.share_in_leaf(), 0.4);
  EXPECT_EQ(p.share_in_leaf_and_query(), 0.1);
}

TEST(ProtoConvertTest, AgentResultToProto) {
  report::AgentResult a;
  a.name = "dagger-tree-d3";
  a.label = "DAgger tree d3";
  a.method = "dagger";
  a.model_job = "j00000000000000a1";
  a.evaluate_job = "j00000000000000b2";
  a.episodes = 7;
  a.mean_return = 400.5;
  a.std_return = 20.25;
  a.min_return = 350.0;
  a.max_return = 450.0;
  a.fidelity = 0.93;
  a.train_accuracy = 0.97;
  a.n_leaves = 8;
  a.depth = 3;
  a.max_depth = 4;
  a.fit_seconds = 1.5;
  a.search_return = 470.5;
  const v1::AgentResult p = ToProto(a, "Acrobot-v1");
  EXPECT_EQ(p.name(), "dagger-tree-d3");
  EXPECT_EQ(p.label(), "DAgger tree d3");
  EXPECT_EQ(p.method(), v1::METHOD_DAGGER);
  EXPECT_EQ(p.model_job(), "j00000000000000a1");
  EXPECT_EQ(p.evaluate_job(), "j00000000000000b2");
  EXPECT_EQ(p.episodes(), 7);
  EXPECT_EQ(p.mean_return(), 400.5);
  EXPECT_EQ(p.std_return(), 20.25);
  EXPECT_EQ(p.min_return(), 350.0);
  EXPECT_EQ(p.max_return(), 450.0);
  ASSERT_TRUE(p.has_fidelity());
  EXPECT_EQ(p.fidelity(), 0.93);
  ASSERT_TRUE(p.has_train_accuracy());
  EXPECT_EQ(p.train_accuracy(), 0.97);
  EXPECT_EQ(p.n_leaves(), 8);
  EXPECT_EQ(p.depth(), 3);
  EXPECT_EQ(p.max_depth(), 4);
  EXPECT_EQ(p.fit_seconds(), 1.5);
  EXPECT_EQ(p.env_id(), "Acrobot-v1");
  ASSERT_TRUE(p.has_search_return());
  EXPECT_EQ(p.search_return(), 470.5);

  report::AgentResult teacher;
  teacher.name = "teacher";
  const v1::AgentResult t = ToProto(teacher, "CartPole-v1");
  EXPECT_EQ(t.method(), v1::METHOD_UNSPECIFIED);
  EXPECT_FALSE(t.has_fidelity());
  EXPECT_FALSE(t.has_train_accuracy());
  EXPECT_FALSE(t.has_search_return());
  for (const auto& [name, method] : std::vector<std::pair<std::string, v1::Method>>{
           {"bc", v1::METHOD_BC}, {"viper", v1::METHOD_VIPER}, {"tune", v1::METHOD_TUNE}}) {
    teacher.method = name;
    EXPECT_EQ(ToProto(teacher, "CartPole-v1").method(), method) << name;
  }
}

JobRecord FullRecord(v1::JobState state) {
  JobRecord job;
  job.id = "j0123456789abcdef";
  job.kind = JobKindId::kTrain;
  job.parent = "j00000000000000aa";
  job.spec.mutable_train()->set_env_id("CartPole-v1");
  job.spec.mutable_train()->set_seed(5);
  job.state = state;
  job.progress = 0.625;
  job.metrics.mutable_train()->set_timesteps(640);
  job.result.mutable_train()->set_teacher(job.id);
  job.result.mutable_train()->set_timesteps(1024);
  job.error = "it broke";
  job.error_code = static_cast<int>(absl::StatusCode::kResourceExhausted);
  job.sequence = 17;
  job.create_time_ms = 1000;
  job.start_time_ms = 2000;
  job.end_time_ms = 3000;
  job.version = 9;
  job.lease_epoch = 3;
  return job;
}

TEST(ProtoConvertTest, JobRecordFullViewHasEveryField) {
  const JobRecord job = FullRecord(v1::SUCCEEDED);
  v1::Job p;
  ToProto(job, /*full=*/true, &p);
  EXPECT_EQ(p.id(), job.id);
  EXPECT_EQ(p.kind(), "train");
  EXPECT_EQ(p.parent(), job.parent);
  EXPECT_EQ(p.state(), v1::SUCCEEDED);
  EXPECT_TRUE(p.done());
  EXPECT_EQ(p.progress(), 0.625);
  EXPECT_TRUE(ProtoEquals(p.spec(), job.spec));
  EXPECT_TRUE(ProtoEquals(p.metrics(), job.metrics));
  EXPECT_EQ(p.create_time_ms(), 1000);
  EXPECT_EQ(p.start_time_ms(), 2000);
  EXPECT_EQ(p.end_time_ms(), 3000);
  EXPECT_EQ(p.version(), 9);
  EXPECT_EQ(p.sequence(), 17);
  ASSERT_EQ(p.result_case(), v1::Job::kResponse);
  EXPECT_TRUE(ProtoEquals(p.response(), job.result));
}

TEST(ProtoConvertTest, JobRecordBasicViewOmitsResponseAndMetrics) {
  v1::Job p;
  ToProto(FullRecord(v1::SUCCEEDED), /*full=*/false, &p);
  EXPECT_EQ(p.result_case(), v1::Job::RESULT_NOT_SET);
  EXPECT_FALSE(p.has_metrics());
  EXPECT_TRUE(p.done());
  EXPECT_EQ(p.progress(), 0.625);
  EXPECT_TRUE(p.spec().has_train());
  EXPECT_EQ(p.version(), 9);
}

TEST(ProtoConvertTest, JobErrorOnlyWhenFailedOrCancelled) {
  for (const v1::JobState state : {v1::FAILED, v1::CANCELLED}) {
    for (const bool full : {true, false}) {
      v1::Job p;
      ToProto(FullRecord(state), full, &p);
      ASSERT_EQ(p.result_case(), v1::Job::kError) << JobStateName(state);
      EXPECT_EQ(p.error().code(), static_cast<int>(absl::StatusCode::kResourceExhausted));
      EXPECT_EQ(p.error().message(), "it broke");
      EXPECT_TRUE(p.done());
    }
  }
  for (const v1::JobState state : {v1::QUEUED, v1::RUNNING}) {
    v1::Job p;
    ToProto(FullRecord(state), /*full=*/true, &p);
    EXPECT_EQ(p.result_case(), v1::Job::RESULT_NOT_SET) << JobStateName(state);
    EXPECT_FALSE(p.done());
    EXPECT_TRUE(p.has_metrics());  // progress figures while it runs
  }
}

}  // namespace
}  // namespace xrl::server
