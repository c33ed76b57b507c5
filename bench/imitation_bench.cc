// The tree-size frontier in core/ (no server): trains (or loads) the PPO teacher, then fits trees
// of depth 1..6 by behaviour cloning, DAgger and VIPER and evaluates each over 100 episodes
// (seeds 10000 + i). Prints one Markdown row per depth: return per method and fit time.
// Usage: imitation_bench [--env ID] [--seed S] [--teacher FILE (load, or save after training)]
//        [--iterations N] [--steps N] [--beta-decay B] [--q critic|rollout] [--horizon H]
//        [--eval-episodes N] [--max-depth D] [--criterion gini|entropy]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/data/collector.h"
#include "core/eval/evaluate.h"
#include "core/imitation/dagger.h"
#include "core/rl/ppo_trainer.h"
#include "core/students/cart.h"

namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

int main(int argc, char** argv) {
  std::string env = "CartPole-v1", teacher_file;
  uint64_t seed = 0;
  int max_depth = 6;
  std::string criterion = "gini";
  xrl::imitation::DaggerOptions options;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--env") env = value;
    if (flag == "--seed") seed = std::stoull(value);
    if (flag == "--teacher") teacher_file = value;
    if (flag == "--iterations") options.iterations = std::stoi(value);
    if (flag == "--steps") options.steps_per_iteration = std::stoi(value);
    if (flag == "--beta-decay") options.beta_decay = std::stod(value);
    if (flag == "--q") options.q.estimator = *xrl::imitation::ParseQEstimator(value);
    if (flag == "--max-depth") max_depth = std::stoi(value);
    if (flag == "--eval-episodes") options.eval_episodes = std::stoi(value);
    if (flag == "--horizon") options.q.horizon = std::stoi(value);
    if (flag == "--criterion") criterion = value;
  }
  std::optional<xrl::rl::PpoTeacher> teacher;
  if (!teacher_file.empty() && std::filesystem::exists(teacher_file)) {
    teacher = *xrl::rl::PpoTeacher::Load(teacher_file, env);
  } else {
    xrl::rl::PpoConfig config = *xrl::rl::PpoPreset(env);
    config.seed = seed;
    teacher = xrl::rl::TrainPpo(config)->teacher;
    if (!teacher_file.empty()) (void)teacher->Save(teacher_file);
  }
  options.q.gamma = teacher->config().gamma;
  const auto teacher_eval = *xrl::eval::Evaluate(*teacher, {100, 10000});
  const xrl::data::Dataset data = *xrl::data::Collect(*teacher, {10000, 20000});
  std::printf("%s seed %llu: teacher %.1f ± %.1f; DAgger %d x %d steps, beta_decay %g, Q %s\n\n",
              env.c_str(), static_cast<unsigned long long>(seed), teacher_eval.mean,
              teacher_eval.std, options.iterations, options.steps_per_iteration, options.beta_decay,
              xrl::imitation::QEstimatorName(options.q.estimator));
  std::printf("| depth | bc | dagger | viper | dagger best round | viper best round | fit s |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (int depth = 1; depth <= max_depth; ++depth) {
    xrl::students::CartOptions cart;
    cart.max_depth = depth;
    cart.criterion = criterion;
    const auto bc = *xrl::students::FitCart(data, cart);
    const double bc_return = xrl::eval::Evaluate(bc, {100, 10000})->mean;
    xrl::imitation::StudentFitter<xrl::students::DecisionTree> fit =
        [&](const xrl::data::Dataset& d, std::span<const double> w) {
          return xrl::students::FitCart(d, cart, w);
        };
    double returns[2];
    int best[2];
    const auto start = std::chrono::steady_clock::now();
    for (int viper = 0; viper < 2; ++viper) {
      options.viper = viper == 1;
      auto r = xrl::imitation::RunDagger(*teacher, fit, options);
      if (!r.ok()) {
        std::fprintf(stderr, "%s\n", r.status().ToString().c_str());
        return 1;
      }
      returns[viper] = xrl::eval::Evaluate(*r->best, {100, 10000})->mean;
      best[viper] = r->best_iteration;
    }
    std::printf("| %d | %.1f | %.1f | %.1f | %d | %d | %.2f |\n", depth, bc_return, returns[0],
                returns[1], best[0], best[1], Seconds(start));
    std::fflush(stdout);
  }
  return 0;
}
