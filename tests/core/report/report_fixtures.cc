#include "tests/core/report/report_fixtures.h"

#include <cstdio>
#include <cstdlib>

#include "core/data/dataset.h"
#include "core/data/dataset_io.h"
#include "core/students/cart.h"
#include "core/students/logistic_regression.h"
#include "tests/testdata_path.h"

namespace xrl::report::testing {
namespace {

const data::Dataset& CartPoleData() {
  static const data::Dataset kData = [] {
    absl::StatusOr<data::Dataset> d = data::ReadCsv(
        xrl::testing::TestDataPath("reference/CartPole-v1_ppo_10k.csv"), "CartPole-v1");
    if (!d.ok()) {
      std::fprintf(stderr, "report fixtures: %s\n", d.status().ToString().c_str());
      std::abort();
    }
    return *std::move(d);
  }();
  return kData;
}

students::DecisionTree FitTree(int depth) {
  students::CartOptions options;
  options.max_depth = depth;
  return *students::FitCart(CartPoleData(), options);
}

AgentResult TreeAgent(const std::string& name, const std::string& label, const std::string& method,
                      const students::DecisionTree& tree, int max_depth, double mean,
                      int episodes) {
  AgentResult a = Agent(name, label, mean, 20, episodes);
  a.method = method;
  a.fidelity = 0.9;
  a.train_accuracy = 0.95;
  a.n_leaves = tree.num_leaves();
  a.depth = tree.depth();
  a.max_depth = max_depth;
  a.fit_seconds = 0.001;
  return a;
}

}  // namespace

AgentResult Agent(const std::string& name, const std::string& label, double mean, double std,
                  int episodes) {
  AgentResult a;
  a.name = name;
  a.label = label;
  a.episodes = episodes;
  a.mean_return = mean;
  a.std_return = std;
  a.min_return = a.max_return = mean;
  return a;
}

ReportInput CartPoleInput(int episodes) {
  ReportInput input;
  input.command = "xrlctl pipeline --env CartPole-v1";
  input.seed = 7;
  input.wall_seconds = 1.5;
  EnvResults e;
  e.env_id = "CartPole-v1";
  e.teacher_timesteps = 100000;
  e.dataset_rows = CartPoleData().size();
  AgentResult teacher = Agent("teacher", "PPO teacher", 500, 0, episodes);
  teacher.fit_seconds = 1.2;
  e.agents.push_back(teacher);
  for (int depth : {1, 3}) {
    const std::string d = std::to_string(depth);
    const students::DecisionTree tree = FitTree(depth);
    e.agents.push_back(TreeAgent("tree-d" + d, "tree d" + d, "bc", tree, depth,
                                 depth == 1 ? 200.5 : 498.0, episodes));
    e.trees.emplace("tree-d" + d, tree);
  }
  e.logreg = *students::FitLogisticRegression(data::Slice(CartPoleData(), 0, 200), {});
  AgentResult logreg = Agent("logreg", "logistic regression", 300, 150, episodes);
  logreg.method = "bc";
  logreg.fidelity = 0.8;
  e.agents.push_back(logreg);
  input.envs.push_back(std::move(e));
  return input;
}

students::DecisionTree CartPoleStump() {
  students::TreeNode root;
  root.feature = 3;  // Pole Angular Velocity
  root.threshold = 0.0;
  root.left = 1;
  root.right = 2;
  root.samples = 10;
  root.weighted_samples = 10;
  root.impurity = 0.5;
  root.value = {5, 5};
  root.action = 0;
  students::TreeNode left;
  left.samples = 5;
  left.weighted_samples = 5;
  left.impurity = 0.32;
  left.value = {4, 1};
  left.action = 0;
  students::TreeNode right = left;
  right.value = {1, 4};
  right.action = 1;
  return students::DecisionTree("CartPole-v1", 4, 2, {root, left, right});
}

void AddDaggerTrees(EnvResults* e, int episodes) {
  const students::DecisionTree stump = CartPoleStump();
  const students::DecisionTree d2 = FitTree(2);
  e->agents.push_back(
      TreeAgent("dagger-tree-d1", "DAgger tree d1", "dagger", stump, 1, 480.0, episodes));
  e->agents.push_back(
      TreeAgent("dagger-tree-d2", "DAgger tree d2", "dagger", d2, 2, 490.0, episodes));
  e->trees.emplace("dagger-tree-d1", stump);
  e->trees.emplace("dagger-tree-d2", d2);
}

void AddTunedTrees(EnvResults* e, int episodes) {
  const students::DecisionTree stump = CartPoleStump();
  std::vector<students::TreeNode> nodes = stump.nodes();
  nodes[0].threshold = 0.1;
  const students::DecisionTree tuned("CartPole-v1", 4, 2, nodes);
  AgentResult d1 = TreeAgent("tune-tree-d1", "tuned tree d1", "tune", tuned, 1, 476.0, episodes);
  d1.search_return = 490.0;
  e->agents.push_back(d1);
  e->trees.emplace("tune-tree-d1", tuned);
  e->tune_starts.emplace("tune-tree-d1", stump);
  e->tune_start_search_returns.emplace("tune-tree-d1", 210.0);
  const students::DecisionTree d2_tree = FitTree(2);
  AgentResult d2 = TreeAgent("tune-tree-d2", "tuned tree d2", "tune", d2_tree, 2, 470.0, episodes);
  d2.search_return = 465.0;
  e->agents.push_back(d2);
  e->trees.emplace("tune-tree-d2", d2_tree);
  e->tune_starts.emplace("tune-tree-d2", d2_tree);
}

}  // namespace xrl::report::testing
