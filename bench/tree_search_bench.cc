// Searches for good depth-d trees of one environment beyond tuning an imitation tree: the
// evidence behind "best found" figures where no exhaustive search is feasible (Acrobot-v1 depth 3,
// bench/RESULTS.md). No teacher is involved; every tree is scored by its mean return on the
// search set (episode i reset with seed 70000 + i, as TuneTree's) and the final trees also on the
// evaluation seeds (100 episodes, 10000 + i). Two searches, both around core/tune/tune_tree.h:
//  - restarts: R full trees of depth d with uniformly random split features, thresholds (uniform
//    over the feature's central range, see kSpread) and leaf actions, each tuned briefly
//    (TuneTree, --screen-budget evaluations on the first --screen-episodes search episodes), the
//    best --keep of them then tuned with --budget evaluations on the whole search set.
//  - ils (iterated local search): from a start tree (one split on the feature --ils-feature at 0,
//    actions 2 below and 0 above, completed to a full depth-d tree), each iteration re-draws 1..3
//    random splits (feature, threshold at that feature's value in a random visited state, and
//    each leaf below with probability 1/2 a random action), tunes the result with --kick-budget
//    evaluations (leaf actions and CMA-ES, no split-feature move) and keeps it if it scores
//    strictly higher on the search set.
// Usage: tree_search_bench [--env ID] [--depth D] [--mode restarts|ils] [--seed S]
//        [--restarts R] [--screen-episodes E] [--screen-budget B] [--keep K] [--budget B]
//        [--iterations N] [--kick-budget B] [--ils-feature F] [--search-episodes N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "core/envs/registry.h"
#include "core/eval/evaluate.h"
#include "core/explain/tree_export.h"
#include "core/random/pcg64.h"
#include "core/tune/compact_tree.h"
#include "core/tune/return_evaluator.h"
#include "core/tune/tune_tree.h"

namespace {

using xrl::tune::CompactTree;

// Random thresholds are drawn from [-kSpread/2, kSpread/2] times the observation bound (the
// whole range where it is finite and small, else +-1).
constexpr double kSpread = 0.5;

struct Settings {
  std::string env = "Acrobot-v1";
  int depth = 3;
  std::string mode = "restarts";
  uint64_t seed = 1;
  int restarts = 40;
  int screen_episodes = 50;
  int64_t screen_budget = 400;
  int keep = 3;
  int64_t budget = 3000;
  int iterations = 100;
  int64_t kick_budget = 200;
  int ils_feature = 4;
  int search_episodes = 200;
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// A full tree of `depth` in heap order (node i's children 2i + 1 and 2i + 2).
CompactTree FullTree(int depth) {
  CompactTree t;
  const int splits = (1 << depth) - 1;
  t.nodes.resize(2 * splits + 1);
  for (int i = 0; i < splits; ++i) {
    t.nodes[i].feature = 0;
    t.nodes[i].left = 2 * i + 1;
    t.nodes[i].right = 2 * i + 2;
  }
  return t;
}

double Bound(const xrl::envs::EnvSpec& spec, int f) {
  const double high = spec.observation_space.high[f];
  return std::isfinite(high) && high < 100.0 ? high : 1.0;
}

xrl::students::DecisionTree ToTree(const CompactTree& t, const xrl::envs::EnvSpec& spec) {
  return t.ToDecisionTree(spec.id, spec.obs_dim(), spec.num_actions());
}

double EvalReturn(const xrl::students::DecisionTree& tree) {
  return xrl::eval::Evaluate(tree, {100, 10000})->mean;
}

void PrintFinal(const char* what, double search, const xrl::students::DecisionTree& tree,
                double seconds) {
  std::printf("%s: search %.2f, evaluation %.2f, %.0f s\n%s\n", what, search, EvalReturn(tree),
              seconds, xrl::explain::TreeRulesText(tree, 4).c_str());
  std::fflush(stdout);
}

int Restarts(const Settings& s, const xrl::envs::EnvSpec& spec) {
  const auto clock = std::chrono::steady_clock::now();
  auto full = *xrl::tune::ReturnEvaluator::Create(s.env, s.search_episodes, 70000);
  xrl::random::Pcg64 rng(s.seed);
  struct Candidate {
    double search;
    xrl::students::DecisionTree tree;
  };
  std::vector<Candidate> found;
  for (int r = 0; r < s.restarts; ++r) {
    CompactTree t = FullTree(s.depth);
    for (int i : t.Splits()) {
      const int f = static_cast<int>(rng.NextUint64() % spec.obs_dim());
      t.nodes[i].feature = f;
      t.nodes[i].threshold = (rng.NextDouble() - 0.5) * kSpread * 2.0 * Bound(spec, f);
    }
    for (int i : t.Leaves())
      t.nodes[i].action = static_cast<int>(rng.NextUint64() % spec.num_actions());
    xrl::tune::TuneOptions o;
    o.search_episodes = s.screen_episodes;
    o.budget = s.screen_budget;
    o.seed = static_cast<uint64_t>(r);
    o.exhaustive_grid = 0;
    auto tuned = xrl::tune::TuneTree(ToTree(t, spec), o);
    if (!tuned.ok()) {
      std::fprintf(stderr, "%s\n", tuned.status().ToString().c_str());
      return 1;
    }
    const double v = full.MeanReturn(CompactTree::From(*tuned->tree));
    std::printf("restart %d: screened %.2f, whole search set %.2f (%.0f s)\n", r,
                tuned->search_return, v, Seconds(clock));
    std::fflush(stdout);
    found.push_back({v, *tuned->tree});
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const Candidate& a, const Candidate& b) { return a.search > b.search; });
  for (int k = 0; k < std::min<int>(s.keep, static_cast<int>(found.size())); ++k) {
    xrl::tune::TuneOptions o;
    o.search_episodes = s.search_episodes;
    o.budget = s.budget;
    o.round_digits = 3;
    o.exhaustive_grid = 0;
    auto tuned = xrl::tune::TuneTree(found[k].tree, o);
    if (!tuned.ok()) return 1;
    const std::string what = "best restart " + std::to_string(k) + " tuned";
    PrintFinal(what.c_str(), tuned->search_return, *tuned->tree, Seconds(clock));
  }
  return 0;
}

int Ils(const Settings& s, const xrl::envs::EnvSpec& spec) {
  const auto clock = std::chrono::steady_clock::now();
  auto evaluator = *xrl::tune::ReturnEvaluator::Create(s.env, s.search_episodes, 70000);
  const int dim = spec.obs_dim();
  const int actions = spec.num_actions();
  xrl::random::Pcg64 rng(s.seed);
  CompactTree best = FullTree(s.depth);
  for (int i : best.Splits()) best.nodes[i].feature = s.ils_feature;
  for (int i : best.Leaves()) best.nodes[i].action = i % 2 == 1 ? actions - 1 : 0;
  double best_v = evaluator.MeanReturn(best);
  std::printf("start: search %.2f\n", best_v);
  const std::vector<int> splits = best.Splits();
  for (int it = 0; it < s.iterations; ++it) {
    std::vector<float> states;
    evaluator.MeanReturn(best, &states);
    const size_t rows = states.size() / dim;
    CompactTree kicked = best;
    const int count = 1 + static_cast<int>(rng.NextUint64() % 3);
    for (int k = 0; k < count; ++k) {
      const int split = splits[rng.NextUint64() % splits.size()];
      const int f = static_cast<int>(rng.NextUint64() % dim);
      kicked.nodes[split].feature = f;
      kicked.nodes[split].threshold = states[(rng.NextUint64() % rows) * dim + f];
      std::vector<int> below = {split};
      while (!below.empty()) {
        const int i = below.back();
        below.pop_back();
        if (kicked.nodes[i].is_leaf()) {
          if (rng.NextUint64() % 2 == 0) {
            kicked.nodes[i].action = static_cast<int>(rng.NextUint64() % actions);
          }
          continue;
        }
        below.push_back(kicked.nodes[i].left);
        below.push_back(kicked.nodes[i].right);
      }
    }
    xrl::tune::TuneOptions o;
    o.search_episodes = s.search_episodes;
    o.budget = s.kick_budget;
    o.seed = static_cast<uint64_t>(it);
    o.exhaustive_grid = 0;
    o.tune_split_features = false;
    auto tuned = xrl::tune::TuneTree(ToTree(kicked, spec), o);
    if (!tuned.ok()) return 1;
    const bool accepted = tuned->search_return > best_v;
    if (accepted) {
      best = CompactTree::From(*tuned->tree);
      best_v = tuned->search_return;
    }
    std::printf("iteration %d: kicked %.2f -> %.2f%s, best %.2f (%.0f s)\n", it,
                tuned->start_search_return, tuned->search_return, accepted ? " accepted" : "",
                best_v, Seconds(clock));
    std::fflush(stdout);
  }
  PrintFinal("ils best", best_v, ToTree(best, spec), Seconds(clock));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Settings s;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--env") s.env = value;
    if (flag == "--depth") s.depth = std::stoi(value);
    if (flag == "--mode") s.mode = value;
    if (flag == "--seed") s.seed = std::stoull(value);
    if (flag == "--restarts") s.restarts = std::stoi(value);
    if (flag == "--screen-episodes") s.screen_episodes = std::stoi(value);
    if (flag == "--screen-budget") s.screen_budget = std::stoll(value);
    if (flag == "--keep") s.keep = std::stoi(value);
    if (flag == "--budget") s.budget = std::stoll(value);
    if (flag == "--iterations") s.iterations = std::stoi(value);
    if (flag == "--kick-budget") s.kick_budget = std::stoll(value);
    if (flag == "--ils-feature") s.ils_feature = std::stoi(value);
    if (flag == "--search-episodes") s.search_episodes = std::stoi(value);
  }
  absl::StatusOr<const xrl::envs::EnvSpec*> spec = xrl::envs::FindEnv(s.env);
  if (!spec.ok() || (*spec)->num_actions() == 0 || s.depth < 1 || s.depth > 6 ||
      s.ils_feature < 0 || s.ils_feature >= (*spec)->obs_dim()) {
    std::fprintf(stderr,
                 "need a discrete-action --env, --depth 1..6 and --ils-feature < obs dim\n");
    return 2;
  }
  if (s.mode == "restarts") return Restarts(s, **spec);
  if (s.mode == "ils") return Ils(s, **spec);
  std::fprintf(stderr, "--mode: restarts or ils\n");
  return 2;
}
