#include "server/proto_convert.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/envs/registry.h"
#include "core/explain/tree_export.h"

namespace xrl::server {
namespace {

// Registry names, or empty strings for an unknown environment (a model cannot be loaded for one).
struct Names {
  std::vector<std::string> features;
  std::vector<std::string> actions;
  std::string Feature(int i) const {
    return i >= 0 && i < static_cast<int>(features.size()) ? features[i] : "";
  }
  std::string Action(int i) const {
    return i >= 0 && i < static_cast<int>(actions.size()) ? actions[i] : "";
  }
};

Names NamesOf(const std::string& env_id) {
  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
  if (!spec.ok()) return {};
  return {(*spec)->observation_names, (*spec)->action_names};
}

}  // namespace

std::string MethodName(v1::Method method) {
  switch (method) {
    case v1::METHOD_DAGGER:
      return "dagger";
    case v1::METHOD_VIPER:
      return "viper";
    case v1::METHOD_TUNE:
      return "tune";
    default:
      return "bc";
  }
}

std::string StudentName(v1::Student student) {
  switch (student) {
    case v1::STUDENT_TREE:
      return "tree";
    case v1::STUDENT_LOGREG:
      return "logreg";
    case v1::STUDENT_LINEAR:
      return "linear";
    case v1::STUDENT_OBLIQUE:
      return "oblique";
    default:
      return "";
  }
}

void ApplyOverrides(const v1::PpoOverrides& p, rl::PpoConfig* c) {
  if (p.has_num_envs()) c->num_envs = p.num_envs();
  if (p.has_n_steps()) c->n_steps = p.n_steps();
  if (p.has_batch_size()) c->batch_size = p.batch_size();
  if (p.has_n_epochs()) c->n_epochs = p.n_epochs();
  if (p.has_gamma()) c->gamma = p.gamma();
  if (p.has_gae_lambda()) c->gae_lambda = p.gae_lambda();
  if (p.has_learning_rate()) c->learning_rate = p.learning_rate();
  if (p.has_linear_lr()) c->linear_lr = p.linear_lr();
  if (p.has_clip_range()) c->clip_range = p.clip_range();
  if (p.has_linear_clip()) c->linear_clip = p.linear_clip();
  if (p.has_ent_coef()) c->ent_coef = p.ent_coef();
  if (p.has_vf_coef()) c->vf_coef = p.vf_coef();
  if (p.has_max_grad_norm()) c->max_grad_norm = p.max_grad_norm();
  if (p.has_normalize_advantage()) c->normalize_advantage = p.normalize_advantage();
  if (p.has_normalize_obs()) c->normalize_obs = p.normalize_obs();
  if (p.has_normalize_reward()) c->normalize_reward = p.normalize_reward();
  if (p.has_clip_obs()) c->clip_obs = p.clip_obs();
  if (p.has_clip_reward()) c->clip_reward = p.clip_reward();
  if (p.hidden_size() > 0) c->hidden.assign(p.hidden().begin(), p.hidden().end());
  if (p.has_activation()) c->activation = p.activation();
  if (p.has_adam_epsilon()) c->adam_epsilon = p.adam_epsilon();
  if (p.has_threads()) c->threads = p.threads();
  if (p.has_eval_interval()) c->eval_interval = p.eval_interval();
  if (p.has_eval_episodes()) c->eval_episodes = p.eval_episodes();
  if (p.has_eval_seed()) c->eval_seed = p.eval_seed();
}

v1::PpoOverrides ToProto(const rl::PpoConfig& c) {
  v1::PpoOverrides p;
  p.set_num_envs(c.num_envs);
  p.set_n_steps(c.n_steps);
  p.set_batch_size(c.batch_size);
  p.set_n_epochs(c.n_epochs);
  p.set_gamma(c.gamma);
  p.set_gae_lambda(c.gae_lambda);
  p.set_learning_rate(c.learning_rate);
  p.set_linear_lr(c.linear_lr);
  p.set_clip_range(c.clip_range);
  p.set_linear_clip(c.linear_clip);
  p.set_ent_coef(c.ent_coef);
  p.set_vf_coef(c.vf_coef);
  p.set_max_grad_norm(c.max_grad_norm);
  p.set_normalize_advantage(c.normalize_advantage);
  p.set_normalize_obs(c.normalize_obs);
  p.set_normalize_reward(c.normalize_reward);
  p.set_clip_obs(c.clip_obs);
  p.set_clip_reward(c.clip_reward);
  for (int h : c.hidden) p.add_hidden(h);
  p.set_activation(c.activation);
  p.set_adam_epsilon(c.adam_epsilon);
  p.set_threads(c.threads);
  p.set_eval_interval(c.eval_interval);
  p.set_eval_episodes(c.eval_episodes);
  p.set_eval_seed(c.eval_seed);
  return p;
}

void ApplyOverrides(const v1::PpoOverrides& p, rl::GaussianPpoConfig* c) {
  ApplyOverrides(p, &c->ppo);
  if (p.has_log_std_init()) c->log_std_init = p.log_std_init();
  if (p.has_use_sde()) c->use_sde = p.use_sde();
  if (p.has_sde_sample_freq()) c->sde_sample_freq = p.sde_sample_freq();
  if (p.has_ortho_init()) c->ortho_init = p.ortho_init();
}

v1::PpoOverrides ToProto(const rl::GaussianPpoConfig& c) {
  v1::PpoOverrides p = ToProto(c.ppo);
  p.set_log_std_init(c.log_std_init);
  p.set_use_sde(c.use_sde);
  p.set_sde_sample_freq(c.sde_sample_freq);
  p.set_ortho_init(c.ortho_init);
  return p;
}

std::string FirstGaussianOverride(const v1::PpoOverrides& p) {
  if (p.has_log_std_init()) return "log_std_init";
  if (p.has_use_sde()) return "use_sde";
  if (p.has_sde_sample_freq()) return "sde_sample_freq";
  if (p.has_ortho_init()) return "ortho_init";
  return "";
}

students::CartOptions CartOptionsFrom(const v1::TreeOptions& p, students::CartOptions o) {
  if (p.has_max_depth()) o.max_depth = p.max_depth();
  if (p.has_min_samples_split()) o.min_samples_split = p.min_samples_split();
  if (p.has_min_samples_leaf()) o.min_samples_leaf = p.min_samples_leaf();
  if (p.has_criterion()) o.criterion = p.criterion();
  if (p.has_merge_same_action_leaves()) o.merge_same_action_leaves = p.merge_same_action_leaves();
  if (p.has_random_state()) o.random_state = p.random_state();
  return o;
}

v1::TreeOptions ToProto(const students::CartOptions& o) {
  v1::TreeOptions p;
  p.set_max_depth(o.max_depth);
  p.set_min_samples_split(o.min_samples_split);
  p.set_min_samples_leaf(o.min_samples_leaf);
  p.set_criterion(o.criterion);
  p.set_merge_same_action_leaves(o.merge_same_action_leaves);
  p.set_random_state(o.random_state);
  return p;
}

students::ObliqueOptions ObliqueOptionsFrom(const v1::ObliqueOptions& p,
                                            students::ObliqueOptions o) {
  if (p.has_max_depth()) o.max_depth = p.max_depth();
  if (p.has_max_split_features()) o.max_split_features = p.max_split_features();
  if (p.has_min_samples_leaf()) o.min_samples_leaf = p.min_samples_leaf();
  if (p.has_criterion()) o.criterion = p.criterion();
  if (p.has_seed()) o.seed = p.seed();
  if (p.has_round_splits()) o.round_splits = p.round_splits();
  return o;
}

v1::ObliqueOptions ToProto(const students::ObliqueOptions& o) {
  v1::ObliqueOptions p;
  p.set_max_depth(o.max_depth);
  p.set_max_split_features(o.max_split_features);
  p.set_min_samples_leaf(o.min_samples_leaf);
  p.set_criterion(o.criterion);
  p.set_seed(o.seed);
  p.set_round_splits(o.round_splits);
  return p;
}

students::LogRegOptions LogRegOptionsFrom(const v1::LogRegOptions& p, students::LogRegOptions o) {
  if (p.has_c()) o.C = p.c();
  if (p.has_standardize()) o.standardize = p.standardize();
  if (p.has_max_iter()) o.max_iter = p.max_iter();
  if (p.has_tol()) o.tol = p.tol();
  return o;
}

v1::LogRegOptions ToProto(const students::LogRegOptions& o) {
  v1::LogRegOptions p;
  p.set_c(o.C);
  p.set_standardize(o.standardize);
  p.set_max_iter(o.max_iter);
  p.set_tol(o.tol);
  return p;
}

imitation::DaggerOptions DaggerOptionsFrom(const v1::DaggerOptions& p, imitation::DaggerOptions o) {
  if (p.has_iterations()) o.iterations = p.iterations();
  if (p.has_steps_per_iteration()) o.steps_per_iteration = p.steps_per_iteration();
  if (p.has_beta_decay()) o.beta_decay = p.beta_decay();
  if (p.has_rollout_seed()) o.rollout_seed = p.rollout_seed();
  if (p.has_eval_episodes()) o.eval_episodes = p.eval_episodes();
  if (p.has_eval_seed()) o.eval_seed = p.eval_seed();
  if (p.has_seed()) o.seed = p.seed();
  if (p.q_estimator() == v1::Q_ESTIMATOR_CRITIC) o.q.estimator = imitation::QEstimator::kCritic;
  if (p.q_estimator() == v1::Q_ESTIMATOR_ROLLOUT) o.q.estimator = imitation::QEstimator::kRollout;
  if (p.has_gamma()) o.q.gamma = p.gamma();
  if (p.has_horizon()) o.q.horizon = p.horizon();
  return o;
}

v1::DaggerOptions ToProto(const imitation::DaggerOptions& o) {
  v1::DaggerOptions p;
  p.set_iterations(o.iterations);
  p.set_steps_per_iteration(o.steps_per_iteration);
  p.set_beta_decay(o.beta_decay);
  p.set_rollout_seed(o.rollout_seed);
  p.set_eval_episodes(o.eval_episodes);
  p.set_eval_seed(o.eval_seed);
  p.set_seed(o.seed);
  p.set_q_estimator(o.q.estimator == imitation::QEstimator::kRollout ? v1::Q_ESTIMATOR_ROLLOUT
                                                                     : v1::Q_ESTIMATOR_CRITIC);
  p.set_gamma(o.q.gamma);
  p.set_horizon(o.q.horizon);
  return p;
}

tune::TuneOptions TuneOptionsFrom(const v1::TuneOptions& p, tune::TuneOptions o) {
  if (p.has_search_episodes()) o.search_episodes = p.search_episodes();
  if (p.has_search_seed()) o.search_seed = p.search_seed();
  if (p.has_budget()) o.budget = p.budget();
  if (p.has_seed()) o.seed = p.seed();
  if (p.has_initial_sigma()) o.initial_sigma = p.initial_sigma();
  if (p.has_tune_leaf_actions()) o.tune_leaf_actions = p.tune_leaf_actions();
  if (p.has_tune_split_features()) o.tune_split_features = p.tune_split_features();
  if (p.has_round_digits()) o.round_digits = p.round_digits();
  if (p.has_exhaustive_grid()) o.exhaustive_grid = p.exhaustive_grid();
  return o;
}

v1::TuneOptions ToProto(const tune::TuneOptions& o) {
  v1::TuneOptions p;
  p.set_search_episodes(o.search_episodes);
  p.set_search_seed(o.search_seed);
  p.set_budget(o.budget);
  p.set_seed(o.seed);
  p.set_initial_sigma(o.initial_sigma);
  p.set_tune_leaf_actions(o.tune_leaf_actions);
  p.set_tune_split_features(o.tune_split_features);
  p.set_round_digits(o.round_digits);
  p.set_exhaustive_grid(o.exhaustive_grid);
  return p;
}

v1::TuneFigures ToProto(const tune::TuneResult& r) {
  v1::TuneFigures p;
  p.set_start_search_return(r.start_search_return);
  p.set_search_return(r.search_return);
  p.set_evaluations(r.evaluations);
  p.set_wall_seconds(r.wall_seconds);
  p.set_rounded(r.rounded);
  p.set_cmaes_runs(r.cmaes_runs);
  p.set_leaf_changes(r.leaf_changes);
  p.set_feature_changes(r.feature_changes);
  return p;
}

v1::TuneFigures ToProto(const tune::BestStartResult& r) {
  v1::TuneFigures p = ToProto(r.tuned);
  p.set_wall_seconds(r.wall_seconds);
  *p.mutable_start_tree() = ToProto(*r.start_tree);
  p.set_start(std::string(tune::StartKindName(r.start)));
  for (const tune::StartOutcome& o : r.starts) {
    v1::TuneStart* s = p.add_starts();
    s->set_kind(std::string(tune::StartKindName(o.kind)));
    s->set_start_search_return(o.start_search_return);
    s->set_search_return(o.search_return);
    s->set_evaluations(o.evaluations);
    s->set_seconds(o.seconds);
  }
  return p;
}

v1::TrainMetrics ToProto(const rl::TrainProgress& p) {
  v1::TrainMetrics m;
  m.set_timesteps(p.timesteps);
  m.set_total_timesteps(p.total_timesteps);
  m.set_episodes(p.episodes);
  m.set_mean_return(p.mean_return);
  m.set_mean_length(p.mean_length);
  m.set_policy_loss(p.policy_loss);
  m.set_value_loss(p.value_loss);
  m.set_entropy(p.entropy);
  m.set_approx_kl(p.approx_kl);
  m.set_clip_fraction(p.clip_fraction);
  m.set_steps_per_second(p.steps_per_second);
  return m;
}

namespace {

// A DAgger/VIPER round of either action kind: the fit figure is the discrete round's
// train_accuracy or the continuous round's train_r_squared (train_accuracy then stays 0).
template <typename Round>
v1::DaggerRound RoundToProto(const Round& r) {
  v1::DaggerRound p;
  p.set_iteration(r.iteration);
  p.set_beta(r.beta);
  p.set_rows(r.rows);
  p.set_teacher_share(r.teacher_share);
  p.set_eval_mean_return(r.eval_mean_return);
  p.set_eval_std_return(r.eval_std_return);
  if constexpr (requires { r.train_accuracy; }) p.set_train_accuracy(r.train_accuracy);
  if constexpr (requires { r.train_r_squared; }) p.set_train_r_squared(r.train_r_squared);
  p.set_mean_weight(r.mean_weight);
  return p;
}

}  // namespace

v1::DaggerRound ToProto(const imitation::DaggerRound& r) { return RoundToProto(r); }

v1::DaggerRound ToProto(const imitation::ContinuousDaggerRound& r) { return RoundToProto(r); }

v1::EvaluateResult ToProto(const eval::EvalResult& e) {
  v1::EvaluateResult p;
  p.set_episodes(static_cast<int>(e.returns.size()));
  p.set_mean_return(e.mean);
  p.set_std_return(e.std);
  p.set_min_return(e.min);
  p.set_max_return(e.max);
  for (double r : e.returns) p.add_returns(r);
  for (int l : e.lengths) p.add_lengths(l);
  p.set_solved(e.solved);
  p.set_reward_threshold(e.reward_threshold);
  return p;
}

template <rl::ActionSpace Space>
v1::TreeModel ToProto(const students::Tree<Space>& tree) {
  const Names names = NamesOf(tree.env_id());
  // A regression leaf's value holds every action component: its action names them all.
  const std::string action_names = absl::StrJoin(names.actions, ", ");
  v1::TreeModel p;
  p.set_env_id(tree.env_id());
  p.set_criterion(tree.criterion());
  p.set_depth(tree.depth());
  p.set_n_leaves(tree.num_leaves());
  for (const students::TreeNode& n : tree.nodes()) {
    v1::TreeNode* out = p.add_nodes();
    out->set_feature(n.feature);
    out->set_feature_name(n.is_leaf() ? ""
                          : !n.is_oblique()
                              ? names.Feature(n.feature)
                              : explain::SplitExpression(**envs::FindEnv(tree.env_id()), n));
    for (int f : n.split_features) out->add_split_features(f);
    for (double w : n.split_weights) out->add_split_weights(w);
    out->set_threshold(n.threshold);
    out->set_left(n.left);
    out->set_right(n.right);
    out->set_samples(n.samples);
    out->set_weighted_samples(n.weighted_samples);
    out->set_impurity(n.impurity);
    for (double v : n.value) out->add_value(v);
    out->set_action(Space::kContinuous ? 0 : n.action);
    out->set_action_name(Space::kContinuous ? action_names : names.Action(n.action));
  }
  return p;
}

template v1::TreeModel ToProto(const students::Tree<rl::Discrete>& tree);
template v1::TreeModel ToProto(const students::Tree<rl::Box>& tree);

v1::LinearRegressionModel ToProto(const students::LinearStudent& model, double alpha) {
  const Names names = NamesOf(model.env_id());
  v1::LinearRegressionModel p;
  p.set_env_id(model.env_id());
  for (const std::string& f : names.features) p.add_feature_names(f);
  for (int k = 0; k < model.action_dim(); ++k) {
    v1::LinearRow* row = p.add_rows();
    row->set_action(k);
    row->set_action_name(names.Action(k));
    for (int j = 0; j < model.obs_dim(); ++j) {
      row->add_weights(model.coef()[static_cast<size_t>(k) * model.obs_dim() + j]);
    }
    row->set_intercept(model.intercept()[k]);
  }
  p.set_alpha(alpha);
  return p;
}

students::LinearRegressionOptions LinearOptionsFrom(const v1::LinearOptions& p,
                                                    students::LinearRegressionOptions o) {
  if (p.has_alpha()) o.alpha = p.alpha();
  return o;
}

v1::LinearOptions ToProto(const students::LinearRegressionOptions& o) {
  v1::LinearOptions p;
  p.set_alpha(o.alpha);
  return p;
}

absl::StatusOr<students::DecisionTree> TreeFromProto(const v1::TreeModel& p) {
  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(p.env_id());
  if (!spec.ok()) return spec.status();
  std::vector<students::TreeNode> nodes;
  for (const v1::TreeNode& n : p.nodes()) {
    students::TreeNode node;
    node.feature = n.feature();
    node.threshold = n.threshold();
    node.left = n.left();
    node.right = n.right();
    node.samples = n.samples();
    node.weighted_samples = n.weighted_samples();
    node.impurity = n.impurity();
    node.value.assign(n.value().begin(), n.value().end());
    node.action = n.action();
    nodes.push_back(std::move(node));
  }
  const int obs_dim = static_cast<int>((*spec)->observation_names.size());
  const int num_actions = static_cast<int>((*spec)->action_names.size());
  // Checked by the versioned loader, which rejects malformed node arrays.
  absl::StatusOr<students::DecisionTree> tree = students::DecisionTree::FromJson(
      students::DecisionTree(p.env_id(), obs_dim, num_actions, std::move(nodes), p.criterion())
          .ToJson());
  if (!tree.ok())
    return absl::DataLossError(absl::StrCat("tree summary: ", tree.status().message()));
  return tree;
}

v1::LogisticModel ToProto(const students::LogisticRegression& m) {
  const Names names = NamesOf(m.env_id());
  v1::LogisticModel p;
  p.set_env_id(m.env_id());
  for (int j = 0; j < m.obs_dim(); ++j) p.add_feature_names(names.Feature(j));
  const std::vector<int>& classes = m.classes();
  for (int r = 0; r < m.coef().rows(); ++r) {
    v1::LinearRow* row = p.add_rows();
    // A two-class model's single row is the logit of the higher class against the lower.
    const int action = m.coef().rows() == 1 && classes.size() == 2 ? classes[1] : classes[r];
    row->set_action(action);
    row->set_action_name(names.Action(action));
    for (int j = 0; j < m.coef().cols(); ++j) row->add_weights(m.coef()(r, j));
    row->set_intercept(m.intercept()(r));
  }
  p.set_standardized(m.standardized());
  for (double v : m.feature_mean()) p.add_feature_mean(v);
  for (double v : m.feature_scale()) p.add_feature_scale(v);
  p.set_iterations(m.iterations());
  return p;
}

namespace {

void AddPath(const explain::TreeDecision& t, v1::TreeExplanation* tree) {
  for (const explain::PathStep& s : t.path) {
    v1::PathStep* out = tree->add_path();
    out->set_node(s.node);
    out->set_feature(s.feature);
    out->set_name(s.name);
    out->set_value(s.value);
    out->set_threshold(s.threshold);
    out->set_op(s.went_left ? "<=" : ">");
    out->set_text(s.text);
    for (const explain::SplitTerm& term : s.terms) {
      v1::SplitTerm* term_out = out->add_terms();
      term_out->set_feature(term.feature);
      term_out->set_name(term.name);
      term_out->set_weight(term.weight);
      term_out->set_value(term.value);
      term_out->set_contribution(term.contribution);
    }
  }
  tree->set_leaf_node(t.leaf_node);
  tree->set_leaf_samples(t.leaf_samples);
  for (double v : t.leaf_value) tree->add_leaf_value(v);
}

void AddContributions(const explain::LinearDecision& l, v1::LinearExplanation* linear) {
  linear->set_standardized(l.standardized);
  for (const explain::ClassContribution& c : l.contributions) {
    v1::ClassContribution* out = linear->add_contributions();
    out->set_action(c.action);
    out->set_action_name(c.action_name);
    out->set_logit(c.logit);
    out->set_intercept(c.intercept);
    for (const explain::FeatureContribution& f : c.features) {
      v1::FeatureContribution* fc = out->add_features();
      fc->set_feature(f.feature);
      fc->set_name(f.name);
      fc->set_contribution(f.contribution);
    }
  }
}

void AddObservation(const std::vector<explain::FeatureValue>& observation, v1::Explanation* p) {
  for (const explain::FeatureValue& f : observation) {
    v1::FeatureValue* out = p->add_observation();
    out->set_feature(f.feature);
    out->set_name(f.name);
    out->set_value(f.value);
  }
}

// What the explanations of both action kinds share: the environment, the observation and a tree
// student's path.
template <typename Explanation>
v1::Explanation ExplanationBase(const Explanation& e) {
  v1::Explanation p;
  p.set_env_id(e.env_id);
  AddObservation(e.observation, &p);
  if (e.tree.has_value()) AddPath(*e.tree, p.mutable_tree());
  return p;
}

}  // namespace

v1::Explanation ToProto(const explain::ContinuousDecisionExplanation& e) {
  v1::Explanation p = ExplanationBase(e);
  p.set_action(0);
  p.set_action_name(e.text);
  for (double v : e.action) p.add_action_values(v);
  if (e.tree.has_value()) return p;
  if (e.linear.has_value()) {
    AddContributions(*e.linear, p.mutable_linear());
  } else if (e.value.has_value() || !e.sensitivity.empty()) {
    if (e.value.has_value()) p.mutable_teacher()->set_value(*e.value);
    for (const explain::ActionSensitivity& s : e.sensitivity) {
      v1::FeatureSensitivity* out = p.mutable_teacher()->add_sensitivity();
      out->set_feature(s.feature);
      out->set_name(s.name);
      out->set_resolution(s.resolution);
      out->set_below_resolution(s.below_resolution);
      for (double d : s.d_action) out->add_d_action(d);
    }
  }
  return p;
}

v1::Explanation ToProto(const explain::DecisionExplanation& e) {
  v1::Explanation p = ExplanationBase(e);
  p.set_action(e.action);
  p.set_action_name(e.action_name);
  for (double v : e.probabilities) p.add_probabilities(v);
  if (e.tree.has_value()) return p;
  if (e.logreg.has_value()) {
    AddContributions(*e.logreg, p.mutable_logreg());
  } else if (e.teacher.has_value()) {
    v1::TeacherExplanation* teacher = p.mutable_teacher();
    if (e.teacher->value) teacher->set_value(*e.teacher->value);
    if (e.teacher->margin) teacher->set_margin(*e.teacher->margin);
    for (const explain::FeatureSensitivity& s : e.teacher->sensitivity) {
      v1::FeatureSensitivity* out = teacher->add_sensitivity();
      out->set_feature(s.feature);
      out->set_name(s.name);
      out->set_d_log_prob(s.d_log_prob);
      out->set_resolution(s.resolution);
      out->set_below_resolution(s.below_resolution);
    }
  }
  return p;
}

namespace {

v1::Counterfactual ToProto(const explain::Counterfactual& c) {
  v1::Counterfactual p;
  p.set_feature(c.feature);
  p.set_name(c.name);
  p.set_value(c.value);
  p.set_change(c.change);
  p.set_scaled_change(c.scaled_change);
  p.set_action(c.action);
  p.set_action_name(c.action_name);
  return p;
}

}  // namespace

void AddCounterfactuals(const explain::Counterfactuals& c, v1::Explanation* out) {
  for (const explain::Counterfactual& f : c.per_feature) *out->add_counterfactuals() = ToProto(f);
  if (c.nearest.has_value()) {
    v1::NearestCounterfactual* n = out->mutable_nearest_counterfactual();
    for (float v : c.nearest->observation) n->add_observation(v);
    n->set_distance(c.nearest->distance);
    n->set_action(c.nearest->action);
    n->set_action_name(c.nearest->action_name);
    for (const explain::Counterfactual& f : c.nearest->changes) *n->add_changes() = ToProto(f);
  }
  for (double s : c.feature_std) out->add_feature_std(s);
}

v1::LeafRegion ToProto(const explain::Region& r) {
  v1::LeafRegion p;
  p.set_leaf(r.leaf);
  for (double v : r.box.lower) p.add_lower(v);
  for (double v : r.box.upper) p.add_upper(v);
  p.set_action(r.action);
  p.set_action_name(r.action_name);
  if (r.states.has_value()) {
    p.set_states_in_leaf(r.states->in_leaf);
    p.set_states_in_leaf_and_query(r.states->in_leaf_and_query);
    p.set_share_in_leaf(r.states->share_in_leaf);
    p.set_share_in_leaf_and_query(r.states->share_in_leaf_and_query);
  }
  return p;
}

v1::AgentResult ToProto(const report::AgentResult& a, const std::string& env_id) {
  v1::AgentResult p;
  p.set_name(a.name);
  p.set_label(a.label);
  p.set_method(a.method == "bc"       ? v1::METHOD_BC
               : a.method == "dagger" ? v1::METHOD_DAGGER
               : a.method == "viper"  ? v1::METHOD_VIPER
               : a.method == "tune"   ? v1::METHOD_TUNE
                                      : v1::METHOD_UNSPECIFIED);
  p.set_model_job(a.model_job);
  p.set_evaluate_job(a.evaluate_job);
  p.set_episodes(a.episodes);
  p.set_mean_return(a.mean_return);
  p.set_std_return(a.std_return);
  p.set_min_return(a.min_return);
  p.set_max_return(a.max_return);
  if (a.fidelity.has_value()) p.set_fidelity(*a.fidelity);
  if (a.train_accuracy.has_value()) p.set_train_accuracy(*a.train_accuracy);
  if (a.search_return.has_value()) p.set_search_return(*a.search_return);
  if (a.action_mae.has_value()) p.set_action_mae(*a.action_mae);
  if (a.action_r_squared.has_value()) p.set_action_r_squared(*a.action_r_squared);
  if (a.train_mae.has_value()) p.set_train_mae(*a.train_mae);
  if (a.train_r_squared.has_value()) p.set_train_r_squared(*a.train_r_squared);
  p.set_n_leaves(a.n_leaves);
  p.set_depth(a.depth);
  p.set_max_depth(a.max_depth);
  p.set_fit_seconds(a.fit_seconds);
  p.set_env_id(env_id);
  return p;
}

void ToProto(const JobRecord& job, bool full, v1::Job* out) {
  out->set_id(job.id);
  out->set_kind(JobKindName(job.kind));
  out->set_parent(job.parent);
  out->set_state(job.state);
  out->set_done(job.done());
  out->set_progress(job.progress);
  *out->mutable_spec() = job.spec;
  if (full) *out->mutable_metrics() = job.metrics;
  out->set_create_time_ms(job.create_time_ms);
  out->set_start_time_ms(job.start_time_ms);
  out->set_end_time_ms(job.end_time_ms);
  out->set_version(job.version);
  out->set_sequence(job.sequence);
  if (job.state == v1::SUCCEEDED) {
    if (full) *out->mutable_response() = job.result;
  } else if (job.done()) {
    out->mutable_error()->set_code(job.error_code);
    out->mutable_error()->set_message(job.error);
  }
}

}  // namespace xrl::server
