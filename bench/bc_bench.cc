// Behaviour cloning end to end in core/ (no server): trains the PPO teacher with xrl's preset,
// collects 10,000 steps (episode k reset with seed 20000 + k), fits CART trees of depth 1..4 and
// a logistic regression, and evaluates every agent over 100 episodes (seeds 10000 + i), with
// fidelity on a held-out teacher dataset (seed 30000) and on the student's own states.
// Usage: bc_bench [--env ID|all] [--seed S]
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "core/data/collector.h"
#include "core/eval/evaluate.h"
#include "core/eval/fidelity.h"
#include "core/rl/ppo_trainer.h"
#include "core/students/cart.h"
#include "core/students/logistic_regression.h"

namespace {

double Ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since)
      .count();
}

void Row(const char* name, const xrl::rl::Policy& agent, const xrl::rl::Policy& teacher,
         const xrl::data::Dataset& held_out, double fit_ms, const std::string& size) {
  auto eval = xrl::eval::Evaluate(agent, {100, 10000});
  auto on_policy = xrl::eval::StudentStateFidelity<xrl::rl::Discrete>(agent, teacher, {100, 10000});
  auto agreement = xrl::eval::DatasetFidelity<xrl::rl::Discrete>(agent, held_out);
  std::printf("| %s | %.1f ± %.1f | %.3f | %.3f | %s | %.2f |\n", name, eval->mean, eval->std,
              agreement->agreement, on_policy->fidelity.agreement, size.c_str(), fit_ms);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> envs = {"CartPole-v1", "MountainCar-v0", "Acrobot-v1"};
  uint64_t seed = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--env" && std::string(argv[i + 1]) != "all") envs = {argv[i + 1]};
    if (flag == "--seed") seed = std::stoull(argv[i + 1]);
  }
  for (const std::string& env : envs) {
    xrl::rl::PpoConfig config = *xrl::rl::PpoPreset(env);
    config.seed = seed;
    auto start = std::chrono::steady_clock::now();
    auto trained = xrl::rl::TrainPpo(config);
    const double train_ms = Ms(start);
    const xrl::rl::PpoTeacher& teacher = trained->teacher;
    start = std::chrono::steady_clock::now();
    const xrl::data::Dataset data = *xrl::data::Collect(teacher, {10000, 20000});
    const double collect_ms = Ms(start);
    const xrl::data::Dataset held_out = *xrl::data::Collect(teacher, {10000, 30000});
    std::printf("\n%s (seed %llu): train %.0f ms, collect %.1f ms\n\n", env.c_str(),
                static_cast<unsigned long long>(seed), train_ms, collect_ms);
    std::printf(
        "| agent | return (100 ep) | fidelity held-out | fidelity own states | size | fit ms |\n");
    std::printf("|---|---|---|---|---|---|\n");
    Row("teacher", teacher, teacher, held_out, train_ms, "64-64 MLP");
    for (int depth = 1; depth <= 4; ++depth) {
      xrl::students::CartOptions options;
      options.max_depth = depth;
      start = std::chrono::steady_clock::now();
      const auto tree = *xrl::students::FitCart(data, options);
      const double fit_ms = Ms(start);
      const std::string name = "tree d" + std::to_string(depth);
      Row(name.c_str(), tree, teacher, held_out, fit_ms,
          std::to_string(tree.num_leaves()) + " leaves");
    }
    start = std::chrono::steady_clock::now();
    const auto logreg = *xrl::students::FitLogisticRegression(data, {});
    const double fit_ms = Ms(start);
    Row("logreg", logreg, teacher, held_out, fit_ms,
        std::to_string(logreg.classes().size()) + " classes");
    std::fflush(stdout);
  }
  return 0;
}
