// Oblique trees against axis-aligned ones, in core/ (no server). Per environment: trains the PPO
// teacher with xrl's preset (teacher seed --seed), collects 10,000 steps (episode k reset with
// seed 20000 + k), fits by behaviour cloning CART trees and oblique trees (max_split_features 2)
// of depth 1..3, and evaluates every agent over 100 episodes reset with seeds 10000 + i (never
// used by fitting). Then times the fits on the Acrobot-v1 dataset: depth 3, k = 2, 10,000 rows,
// one core, median of --repeats runs, CART beside it.
// Usage: oblique_bench [--env ID|all] [--seed S] [--repeats N]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/data/collector.h"
#include "core/envs/registry.h"
#include "core/eval/evaluate.h"
#include "core/explain/tree_export.h"
#include "core/rl/ppo_trainer.h"
#include "core/students/cart.h"
#include "core/students/oblique_tree.h"

namespace {

double Ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since)
      .count();
}

template <typename Fit>
double MedianMs(int repeats, const Fit& fit) {
  std::vector<double> ms;
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    fit();
    ms.push_back(Ms(start));
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

std::string Returns(const xrl::rl::Policy& agent) {
  auto eval = xrl::eval::Evaluate(agent, {100, 10000});
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f ± %.1f", eval->mean, eval->std);
  return buf;
}

xrl::students::ObliqueOptions Oblique(int depth) {
  xrl::students::ObliqueOptions o;
  o.max_depth = depth;
  return o;
}

xrl::students::CartOptions Cart(int depth) {
  xrl::students::CartOptions o;
  o.max_depth = depth;
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> envs = {"CartPole-v1", "MountainCar-v0", "Acrobot-v1"};
  uint64_t seed = 0;
  int repeats = 11;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--env" && std::string(argv[i + 1]) != "all") envs = {argv[i + 1]};
    if (flag == "--seed") seed = std::stoull(argv[i + 1]);
    if (flag == "--repeats") repeats = std::max(1, std::stoi(argv[i + 1]));
  }
  std::printf(
      "| env | teacher | student | depth 1 | depth 2 | depth 3 |\n|---|---|---|---|---|---|\n");
  std::vector<std::string> rules;
  for (const std::string& env : envs) {
    xrl::rl::PpoConfig config = *xrl::rl::PpoPreset(env);
    config.seed = seed;
    auto trained = xrl::rl::TrainPpo(config);
    if (!trained.ok()) {
      std::fprintf(stderr, "%s\n", trained.status().ToString().c_str());
      return 1;
    }
    const xrl::rl::PpoTeacher& teacher = trained->teacher;
    const xrl::data::Dataset data = *xrl::data::Collect(teacher, {10000, 20000});
    const std::string teacher_return = Returns(teacher);
    for (const bool oblique : {false, true}) {
      std::string row = absl::StrCat("| ", env, " | ", teacher_return, " | ",
                                     oblique ? "oblique k=2" : "axis-aligned (CART)", " |");
      for (int depth = 1; depth <= 3; ++depth) {
        if (oblique) {
          const xrl::students::DecisionTree tree =
              *xrl::students::FitObliqueTree(data, Oblique(depth));
          absl::StrAppend(&row, " ", Returns(tree), " |");
          if (depth <= 2) {
            rules.push_back(absl::StrCat("### ", env, " oblique depth ", depth, "\n",
                                         xrl::explain::TreeRulesText(tree, 4, true)));
          }
        } else {
          absl::StrAppend(&row, " ", Returns(*xrl::students::FitCart(data, Cart(depth))), " |");
        }
      }
      std::printf("%s\n", row.c_str());
      std::fflush(stdout);
    }
    if (env != "Acrobot-v1") continue;
    const double oblique_ms =
        MedianMs(repeats, [&] { (void)xrl::students::FitObliqueTree(data, Oblique(3)); });
    const double cart_ms = MedianMs(repeats, [&] { (void)xrl::students::FitCart(data, Cart(3)); });
    rules.push_back(absl::StrCat("Acrobot-v1 fit, 10,000 rows, depth 3, median of ", repeats,
                                 " runs: oblique k=2 ", oblique_ms, " ms, CART ", cart_ms, " ms"));
  }
  for (const std::string& r : rules) std::printf("\n%s\n", r.c_str());
  return 0;
}
