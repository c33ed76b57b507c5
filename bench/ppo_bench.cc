// Trains the PPO teacher with each environment's preset for several seeds and evaluates the
// deterministic policy over 100 episodes (reset seeds 10000 + i).
// Usage: ppo_bench [--env ID|all] [--seeds 0,1,2] [--timesteps N] [--preset xrl|zoo] [--threads
// 1|2] Prints one line per run and a summary per environment (Markdown table rows).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "core/eval/evaluate.h"
#include "core/rl/ppo_trainer.h"

namespace {

struct Args {
  std::vector<std::string> envs = {"CartPole-v1", "MountainCar-v0", "Acrobot-v1"};
  std::vector<uint64_t> seeds = {0, 1, 2};
  long long timesteps = 0;  // 0: the preset's
  bool zoo = false;         // the Zoo's hyperparameters exactly instead of xrl's preset
  int threads = 1;
};

Args Parse(int argc, char** argv) {
  Args args;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const std::string value = argv[i + 1];
    if (flag == "--env") {
      if (value != "all") args.envs = {value};
    } else if (flag == "--seeds") {
      args.seeds.clear();
      for (absl::string_view s : absl::StrSplit(value, ','))
        args.seeds.push_back(std::stoull(std::string(s)));
    } else if (flag == "--preset") {
      args.zoo = value == "zoo";
    } else if (flag == "--threads") {
      args.threads = std::stoi(value);
    } else if (flag == "--timesteps") {
      args.timesteps = std::stoll(value);
    } else {
      std::fprintf(stderr, "unknown flag %s\n", flag.c_str());
      std::exit(2);
    }
  }
  return args;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = Parse(argc, argv);
  std::printf("| env | seed | steps | wall s | steps/s | teacher return (100 ep) |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const std::string& env : args.envs) {
    for (uint64_t seed : args.seeds) {
      xrl::rl::PpoConfig config = args.zoo ? *xrl::rl::PpoZooPreset(env) : *xrl::rl::PpoPreset(env);
      config.seed = seed;
      config.threads = args.threads;
      if (args.timesteps > 0) config.total_timesteps = args.timesteps;
      auto trained = xrl::rl::TrainPpo(config);
      if (!trained.ok()) {
        std::fprintf(stderr, "%s\n", trained.status().ToString().c_str());
        return 1;
      }
      auto eval = xrl::eval::Evaluate(trained->teacher, {});
      const auto& last = trained->curve.back();
      std::printf("| %s | %llu | %lld | %.2f | %.0f | %.1f +- %.1f |\n", env.c_str(),
                  static_cast<unsigned long long>(seed), static_cast<long long>(last.timesteps),
                  trained->wall_seconds, last.timesteps / trained->wall_seconds, eval->mean,
                  eval->std);
      std::fflush(stdout);
    }
  }
  return 0;
}
