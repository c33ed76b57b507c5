// Chains of small real jobs end to end (train -> collect -> distill -> evaluate), both action
// kinds: what each result holds, the evaluations' figures recomputed here by rolling the downloaded
// policies out, the students' rules and explanations, and the same seed giving the same bits.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numeric>
#include <vector>

#include "core/envs/registry.h"
#include "server/artifact_service.h"
#include "server/auth.h"
#include "server/jobs/common.h"
#include "tests/server/jobs/job_kinds_fixture.h"

namespace xrl::server {
namespace {

using ::testing::HasSubstr;
using testing::SameResult;
using testing::TrainSpec;

// What one chain of small jobs produced.
struct Chain {
  JobRecord train, collect, tree, logreg, dagger, tuned, eval_tree, eval_logreg, eval_teacher;
};

// Train CartPole-v1 on 2048 steps (rollouts of 4 x 64), collect 500 steps, distill a depth-2
// tree, a logistic regression, a 2-round DAgger tree and a return-tuned tree (3 search episodes,
// 30 evaluations), and evaluate the first two and the teacher over 3 episodes.
class JobChainTest : public testing::JobKindsTest {
 protected:
  // What an evaluation of `student` over `episodes` episodes (seeds 10000 + j, greedy actions)
  // should report, rolled out here: its returns, and the teacher's agreement with it in every
  // state it visits (discrete actions) or the mean absolute difference of their actions
  // (continuous).
  struct OnPolicy {
    std::vector<double> returns;
    double agreement = 0.0;
    double action_mae = 0.0;
  };
  OnPolicy RollOut(const std::string& student_id, const std::string& teacher_id, int episodes) {
    OnPolicy out;
    const std::string env_id = manager().Get(student_id)->spec.distill().env_id();
    absl::StatusOr<std::unique_ptr<envs::Env>> env = envs::MakeEnv(env_id);
    EXPECT_TRUE(env.ok()) << env.status();
    if (!env.ok()) return out;
    const bool continuous = (*env)->continuous_actions();
    std::unique_ptr<rl::Policy> student, teacher;
    std::unique_ptr<rl::ContinuousPolicy> c_student, c_teacher;
    auto loaded = [](auto policy) {
      EXPECT_TRUE(policy.ok()) << policy.status();
      return policy.ok() ? *std::move(policy) : nullptr;
    };
    if (continuous) {
      c_student = loaded(jobs::LoadPolicy<rl::Box>(*artifacts_, student_id));
      c_teacher = loaded(jobs::LoadPolicy<rl::Box>(*artifacts_, teacher_id));
      if (c_student == nullptr || c_teacher == nullptr) return out;
    } else {
      student = loaded(jobs::LoadPolicy(*artifacts_, student_id));
      teacher = loaded(jobs::LoadPolicy(*artifacts_, teacher_id));
      if (student == nullptr || teacher == nullptr) return out;
    }
    const int dims = (*env)->action_dim();
    std::vector<float> obs((*env)->obs_dim()), a(dims), t(dims);
    int states = 0, same = 0;
    double abs_sum = 0.0;
    for (int j = 0; j < episodes; ++j) {
      (*env)->Reset(10000 + j, obs);
      double total = 0.0;
      envs::StepResult step;
      do {
        ++states;
        if (continuous) {
          c_student->Act(obs, a);
          c_teacher->Act(obs, t);
          for (int k = 0; k < dims; ++k) abs_sum += std::abs(static_cast<double>(a[k]) - t[k]);
          step = (*env)->Step(a, obs);
        } else {
          const int action = student->Act(obs);
          same += teacher->Act(obs) == action;
          step = (*env)->Step(action, obs);
        }
        total += step.reward;
      } while (!step.terminated && !step.truncated);
      out.returns.push_back(total);
    }
    out.agreement = static_cast<double>(same) / states;
    out.action_mae = abs_sum / (static_cast<double>(states) * dims);
    return out;
  }

  Chain RunChain() {
    Chain c;
    v1::JobSpec train = TrainSpec(11, 2048);
    train.mutable_train()->mutable_config()->set_num_envs(4);
    train.mutable_train()->mutable_config()->set_n_steps(64);
    train.mutable_train()->mutable_config()->set_n_epochs(4);
    c.train = Run(train);
    c.collect = Run(Collect(c.train.id, 500));
    v1::JobSpec tree = Distill(c.collect.id, v1::STUDENT_TREE);
    tree.mutable_distill()->mutable_tree()->set_max_depth(2);
    c.tree = Run(tree);
    c.logreg = Run(Distill(c.collect.id, v1::STUDENT_LOGREG));
    v1::JobSpec dagger = Distill(c.collect.id, v1::STUDENT_TREE, v1::METHOD_DAGGER);
    dagger.mutable_distill()->mutable_tree()->set_max_depth(2);
    dagger.mutable_distill()->mutable_dagger()->set_iterations(2);
    dagger.mutable_distill()->mutable_dagger()->set_steps_per_iteration(250);
    dagger.mutable_distill()->mutable_dagger()->set_eval_episodes(2);
    c.dagger = Run(dagger);
    v1::JobSpec tuned = Distill(c.collect.id, v1::STUDENT_TREE, v1::METHOD_TUNE);
    tuned.mutable_distill()->mutable_tree()->set_max_depth(2);
    tuned.mutable_distill()->mutable_tune()->set_search_episodes(3);
    tuned.mutable_distill()->mutable_tune()->set_budget(30);
    c.tuned = Run(tuned);
    c.eval_tree = Run(Evaluate(c.tree.id, 3));
    c.eval_logreg = Run(Evaluate(c.logreg.id, 3));
    c.eval_teacher = Run(Evaluate(c.train.id, 3));
    return c;
  }
};

void ExpectEpisodes(const v1::EvaluateResult& e, int episodes) {
  EXPECT_EQ(e.episodes(), episodes);
  ASSERT_EQ(e.returns_size(), episodes);
  ASSERT_EQ(e.lengths_size(), episodes);
  EXPECT_EQ(e.reward_threshold(), 475.0);
  for (int i = 0; i < episodes; ++i) {
    EXPECT_GE(e.returns(i), 8.0);  // a CartPole episode never ends before step 8
    EXPECT_LE(e.returns(i), 500.0);
    EXPECT_EQ(e.returns(i), e.lengths(i));  // reward 1 per step
  }
  EXPECT_GE(e.mean_return(), e.min_return());
  EXPECT_LE(e.mean_return(), e.max_return());
  EXPECT_EQ(e.solved(), e.mean_return() >= 475.0);
}

TEST_F(JobChainTest, TrainCollectDistillEvaluate) {
  const Chain c = RunChain();
  const v1::TrainResult& train = c.train.result.train();
  EXPECT_EQ(train.teacher(), c.train.id);
  EXPECT_EQ(train.env_id(), "CartPole-v1");
  EXPECT_EQ(train.timesteps(), 2048);
  EXPECT_EQ(train.curve_size(), 8);  // one point per rollout of 256 steps
  EXPECT_EQ(train.curve(7).timesteps(), 2048);
  EXPECT_GT(train.wall_seconds(), 0.0);
  EXPECT_EQ(c.train.metrics.train().total_timesteps(), 2048);
  EXPECT_TRUE(artifacts_->ReadBytes(c.train.id).ok());

  const v1::DatasetResult& data = c.collect.result.collect();
  EXPECT_EQ(data.dataset(), c.collect.id);
  EXPECT_EQ(data.rows(), 500);
  ASSERT_EQ(data.class_counts_size(), 2);
  EXPECT_EQ(data.class_counts(0) + data.class_counts(1), 500);
  EXPECT_GE(data.episodes(), 1);
  EXPECT_EQ(c.collect.spec.collect().seed(), 20000u);

  const v1::DistillResult& tree = c.tree.result.distill();
  EXPECT_EQ(tree.model(), c.tree.id);
  EXPECT_EQ(tree.student(), v1::STUDENT_TREE);
  EXPECT_EQ(tree.method(), v1::METHOD_BC);
  ASSERT_TRUE(tree.has_tree());
  EXPECT_LE(tree.tree().n_leaves(), 4);
  EXPECT_LE(tree.tree().depth(), 2);
  EXPECT_EQ(tree.tree().env_id(), "CartPole-v1");
  EXPECT_EQ(tree.tree().nodes_size(), 2 * tree.tree().n_leaves() - 1);
  EXPECT_FALSE(tree.tree().nodes(0).action_name().empty());
  ASSERT_EQ(tree.feature_importances_size(), 4);
  const double total =
      std::accumulate(tree.feature_importances().begin(), tree.feature_importances().end(), 0.0);
  EXPECT_TRUE(total == 0.0 || std::abs(total - 1.0) < 1e-9) << total;
  // (train_accuracy is recomputed from the model in distill_test.cc.)
  EXPECT_EQ(tree.rounds_size(), 0);

  const v1::DistillResult& logreg = c.logreg.result.distill();
  ASSERT_TRUE(logreg.has_logreg());
  EXPECT_EQ(logreg.logreg().rows_size(), 1);  // CartPole has two actions
  EXPECT_EQ(logreg.logreg().rows(0).weights_size(), 4);
  EXPECT_EQ(logreg.feature_importances_size(), 4);

  const v1::DistillResult& dagger = c.dagger.result.distill();
  EXPECT_EQ(dagger.method(), v1::METHOD_DAGGER);
  ASSERT_EQ(dagger.rounds_size(), 2);
  EXPECT_EQ(dagger.aggregated_rows(), 500);
  EXPECT_EQ(dagger.rounds(1).rows(), 500);
  EXPECT_GE(dagger.best_iteration(), 0);
  EXPECT_LT(dagger.best_iteration(), 2);
  EXPECT_EQ(c.dagger.metrics.distill().rounds_size(), 2);  // reported as it ran
  EXPECT_EQ(c.dagger.metrics.distill().iterations(), 2);

  const v1::DistillResult& tuned = c.tuned.result.distill();
  EXPECT_EQ(tuned.method(), v1::METHOD_TUNE);
  ASSERT_TRUE(tuned.has_tune());
  ASSERT_TRUE(tuned.has_tree());
  EXPECT_GE(tuned.tune().search_return(), tuned.tune().start_search_return());
  EXPECT_LE(tuned.tune().evaluations(), 30);
  EXPECT_GT(tuned.tune().evaluations(), 0);
  // CartPole-v1: the imitation tree is the only start.
  EXPECT_EQ(tuned.tune().start(), "imitation");
  ASSERT_EQ(tuned.tune().starts_size(), 1);
  EXPECT_EQ(tuned.tune().starts(0).search_return(), tuned.tune().search_return());
  // The start is the behaviour-cloning tree of the same depth: the bc job's tree.
  EXPECT_EQ(tuned.tune().start_tree().nodes_size(), tree.tree().nodes_size());
  for (int i = 0; i < tree.tree().nodes_size(); ++i) {
    EXPECT_EQ(tuned.tune().start_tree().nodes(i).threshold(), tree.tree().nodes(i).threshold());
  }
  EXPECT_EQ(tuned.tree().nodes_size(), tree.tree().nodes_size());  // same structure
  EXPECT_TRUE(c.tuned.metrics.distill().has_tune());
  for (const JobRecord* d : {&c.tree, &c.logreg, &c.dagger, &c.tuned}) {
    EXPECT_EQ(d->result.distill().feature_std_size(), 4) << d->id;
  }

  for (const JobRecord* e : {&c.eval_tree, &c.eval_logreg}) {
    ExpectEpisodes(e->result.evaluate(), 3);
    ASSERT_TRUE(e->result.evaluate().has_fidelity());
    EXPECT_EQ(e->spec.evaluate().teacher(), c.train.id);
    const OnPolicy expected = RollOut(e->spec.evaluate().policy(), c.train.id, 3);
    EXPECT_DOUBLE_EQ(e->result.evaluate().fidelity(), expected.agreement) << e->id;
    for (int i = 0; i < 3; ++i) EXPECT_EQ(e->result.evaluate().returns(i), expected.returns[i]);
  }
  ExpectEpisodes(c.eval_teacher.result.evaluate(), 3);
  EXPECT_FALSE(c.eval_teacher.result.evaluate().has_fidelity());

  // Everything that refers to the teacher keeps it.
  EXPECT_EQ(manager().Delete(c.train.id).code(), absl::StatusCode::kFailedPrecondition);
}

TEST_F(JobChainTest, TheSameSeedGivesTheSameResults) {
  const Chain a = RunChain();
  const Chain b = RunChain();
  EXPECT_TRUE(SameResult(a.train.result, b.train.result));
  EXPECT_TRUE(SameResult(a.collect.result, b.collect.result));
  EXPECT_TRUE(SameResult(a.tree.result, b.tree.result));
  EXPECT_TRUE(SameResult(a.logreg.result, b.logreg.result));
  EXPECT_TRUE(SameResult(a.dagger.result, b.dagger.result));
  EXPECT_TRUE(SameResult(a.tuned.result, b.tuned.result));
  EXPECT_TRUE(SameResult(a.eval_tree.result, b.eval_tree.result));
  EXPECT_TRUE(SameResult(a.eval_logreg.result, b.eval_logreg.result));
  EXPECT_TRUE(SameResult(a.eval_teacher.result, b.eval_teacher.result));
  // The artifacts themselves, byte for byte.
  EXPECT_EQ(*artifacts_->ReadBytes(a.train.id), *artifacts_->ReadBytes(b.train.id));
  EXPECT_EQ(*artifacts_->ReadBytes(a.collect.id), *artifacts_->ReadBytes(b.collect.id));
  EXPECT_EQ(*artifacts_->ReadBytes(a.tree.id), *artifacts_->ReadBytes(b.tree.id));
  // And a different seed trains another teacher.
  v1::JobSpec other = TrainSpec(12, 2048);
  other.mutable_train()->mutable_config()->set_num_envs(4);
  other.mutable_train()->mutable_config()->set_n_steps(64);
  other.mutable_train()->mutable_config()->set_n_epochs(4);
  EXPECT_NE(*artifacts_->ReadBytes(Run(other).id), *artifacts_->ReadBytes(a.train.id));
}

// A Pendulum-v1 chain on tiny budgets: a Gaussian teacher of 128 steps, 300 collected rows,
// a depth-2 regression tree, a ridge student, a 2-round DAgger tree, evaluations of 2 episodes.
struct ContinuousChain {
  JobRecord train, collect, tree, linear, dagger, eval_tree, eval_teacher;
};

class ContinuousChainTest : public JobChainTest {
 protected:
  ContinuousChain RunChain() {
    ContinuousChain c;
    v1::JobSpec train = TrainSpec(7, 128, "Pendulum-v1");
    v1::PpoOverrides* config = train.mutable_train()->mutable_config();
    config->set_num_envs(2);
    config->set_n_steps(64);
    config->set_n_epochs(2);
    c.train = Run(train);
    c.collect = Run(Collect(c.train.id, 300));
    v1::JobSpec tree = Distill(c.collect.id, v1::STUDENT_TREE);
    tree.mutable_distill()->mutable_tree()->set_max_depth(2);
    c.tree = Run(tree);
    v1::JobSpec linear = Distill(c.collect.id, v1::STUDENT_LINEAR);
    linear.mutable_distill()->mutable_linear()->set_alpha(0.5);
    c.linear = Run(linear);
    v1::JobSpec dagger = Distill(c.collect.id, v1::STUDENT_TREE, v1::METHOD_DAGGER);
    dagger.mutable_distill()->mutable_tree()->set_max_depth(2);
    dagger.mutable_distill()->mutable_dagger()->set_iterations(2);
    dagger.mutable_distill()->mutable_dagger()->set_steps_per_iteration(100);
    dagger.mutable_distill()->mutable_dagger()->set_eval_episodes(1);
    c.dagger = Run(dagger);
    c.eval_tree = Run(Evaluate(c.tree.id, 2));
    c.eval_teacher = Run(Evaluate(c.train.id, 2));
    return c;
  }
};

TEST_F(ContinuousChainTest, TrainCollectDistillEvaluate) {
  const ContinuousChain c = RunChain();
  const v1::TrainResult& train = c.train.result.train();
  EXPECT_EQ(train.env_id(), "Pendulum-v1");
  EXPECT_EQ(train.timesteps(), 128);
  // One rollout of 2 x 64 steps ends no 200-step episode: no mean return, so no curve point.
  EXPECT_EQ(train.curve_size(), 0);

  const v1::DatasetResult& data = c.collect.result.collect();
  EXPECT_EQ(data.rows(), 300);
  EXPECT_EQ(data.episodes(), 2);  // Pendulum-v1 episodes are 200 steps
  EXPECT_EQ(data.class_counts_size(), 0);

  const v1::DistillResult& tree = c.tree.result.distill();
  ASSERT_TRUE(tree.has_tree());
  EXPECT_EQ(tree.tree().criterion(), "squared_error");
  EXPECT_LE(tree.tree().n_leaves(), 4);
  EXPECT_EQ(tree.tree().nodes(0).feature_name().empty(), tree.tree().n_leaves() == 1);
  EXPECT_EQ(tree.tree().nodes(0).value_size(), 1);  // one action component
  EXPECT_EQ(tree.tree().nodes(0).action_name(), "Torque");
  // (train_mae and train_r_squared are recomputed from the model in distill_test.cc.)
  ASSERT_TRUE(tree.has_train_mae() && tree.has_train_r_squared());
  EXPECT_EQ(tree.feature_importances_size(), 3);
  EXPECT_EQ(tree.feature_std_size(), 3);
  EXPECT_EQ(c.tree.spec.distill().tree().criterion(), "squared_error");

  const v1::DistillResult& linear = c.linear.result.distill();
  ASSERT_TRUE(linear.has_linear());
  ASSERT_EQ(linear.linear().rows_size(), 1);
  EXPECT_EQ(linear.linear().rows(0).weights_size(), 3);
  EXPECT_EQ(linear.linear().rows(0).action_name(), "Torque");
  EXPECT_EQ(linear.linear().alpha(), 0.5);
  EXPECT_EQ(linear.linear().feature_names(2), "Angular velocity");

  const v1::DistillResult& dagger = c.dagger.result.distill();
  ASSERT_EQ(dagger.rounds_size(), 2);
  EXPECT_EQ(dagger.rounds(0).rows(), 100);
  EXPECT_EQ(dagger.rounds(1).rows(), 200);
  EXPECT_TRUE(dagger.rounds(1).has_train_r_squared());
  EXPECT_EQ(dagger.aggregated_rows(), 200);

  const v1::EvaluateResult& eval_tree = c.eval_tree.result.evaluate();
  EXPECT_EQ(eval_tree.episodes(), 2);
  EXPECT_EQ(eval_tree.lengths(0), 200);
  EXPECT_LE(eval_tree.max_return(), 0.0);  // Pendulum-v1 rewards are never positive
  EXPECT_FALSE(eval_tree.solved());        // no threshold
  EXPECT_FALSE(eval_tree.has_fidelity());
  ASSERT_TRUE(eval_tree.has_action_mae() && eval_tree.has_action_r_squared());
  const OnPolicy expected = RollOut(c.tree.id, c.train.id, 2);
  EXPECT_NEAR(eval_tree.action_mae(), expected.action_mae, 1e-9);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(eval_tree.returns(i), expected.returns[i], 1e-9);
  EXPECT_EQ(c.eval_tree.spec.evaluate().teacher(), c.train.id);
  const v1::EvaluateResult& eval_teacher = c.eval_teacher.result.evaluate();
  EXPECT_FALSE(eval_teacher.has_action_mae());
  EXPECT_EQ(eval_teacher.lengths(1), 200);

  // Rules and explanations of the students (the handlers called directly; auth is disabled).
  TokenAuth auth;
  ArtifactServiceImpl service(&manager(), artifacts_.get(), &auth);
  v1::GetRulesRequest rules;
  rules.set_id(c.tree.id);
  rules.set_format("text");
  v1::GetRulesResponse text;
  ASSERT_TRUE(service.GetRules(nullptr, &rules, &text).ok());
  EXPECT_THAT(text.content(), HasSubstr("Torque = "));
  rules.set_format("dot");
  v1::GetRulesResponse dot;
  ASSERT_TRUE(service.GetRules(nullptr, &rules, &dot).ok());
  EXPECT_THAT(dot.content(), HasSubstr("digraph"));
  rules.set_format("onnx");
  v1::GetRulesResponse onnx;
  EXPECT_EQ(service.GetRules(nullptr, &rules, &onnx).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);
  rules.set_id(c.linear.id);
  rules.set_format("json");
  EXPECT_EQ(service.GetRules(nullptr, &rules, &onnx).error_code(),
            grpc::StatusCode::FAILED_PRECONDITION);

  v1::ExplainRequest explain;
  explain.set_id(c.tree.id);
  for (float v : {0.5f, -0.5f, 1.0f}) explain.add_observation(v);
  v1::ExplainResponse why;
  ASSERT_TRUE(service.Explain(nullptr, &explain, &why).ok());
  const v1::Explanation& e = why.explanation();
  ASSERT_EQ(e.action_values_size(), 1);
  EXPECT_GE(e.action_values(0), -2.0);
  EXPECT_LE(e.action_values(0), 2.0);
  EXPECT_THAT(e.action_name(), HasSubstr("Torque = "));
  ASSERT_TRUE(e.has_tree());
  EXPECT_EQ(e.tree().path_size(), tree.tree().depth());
  ASSERT_EQ(e.tree().leaf_value_size(), 1);
  // Inside the box the action is the leaf's mean, rounded to float32.
  if (std::abs(e.tree().leaf_value(0)) <= 2.0) {
    EXPECT_EQ(e.action_values(0), static_cast<float>(e.tree().leaf_value(0)));
  }
  explain.set_id(c.linear.id);
  ASSERT_TRUE(service.Explain(nullptr, &explain, &why).ok());
  ASSERT_TRUE(why.explanation().has_linear());
  const v1::ClassContribution& torque = why.explanation().linear().contributions(0);
  double sum = torque.intercept();
  for (const v1::FeatureContribution& f : torque.features()) sum += f.contribution();
  EXPECT_NEAR(sum, torque.logit(), 1e-12);
  explain.add_observation(0.0f);  // 4 values for a 3-feature environment
  EXPECT_EQ(service.Explain(nullptr, &explain, &why).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(ContinuousChainTest, TheSameSeedGivesTheSameBits) {
  const ContinuousChain a = RunChain();
  const ContinuousChain b = RunChain();
  EXPECT_EQ(*artifacts_->ReadBytes(a.train.id), *artifacts_->ReadBytes(b.train.id));
  EXPECT_EQ(*artifacts_->ReadBytes(a.collect.id), *artifacts_->ReadBytes(b.collect.id));
  EXPECT_EQ(*artifacts_->ReadBytes(a.dagger.id), *artifacts_->ReadBytes(b.dagger.id));
  EXPECT_TRUE(SameResult(a.eval_tree.result, b.eval_tree.result));
}

}  // namespace
}  // namespace xrl::server
