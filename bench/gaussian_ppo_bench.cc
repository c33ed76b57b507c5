// Trains the Gaussian PPO teacher with each continuous environment's preset for several seeds and
// evaluates the deterministic policy (the clipped mean) over 100 episodes (reset seeds 10000 + i).
// Usage: gaussian_ppo_bench [--env ID|all] [--seeds 0,1,2] [--timesteps N] [--preset xrl|zoo]
// [--config F.json] (F: GaussianPpoConfig keys applied over the preset). Prints one Markdown
// table row per run and the targets' verdict (Pendulum-v1 >= -200, MountainCarContinuous-v0 >= 90).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "core/eval/evaluate.h"
#include "core/rl/gaussian_ppo_trainer.h"

namespace {

struct Args {
  std::vector<std::string> envs = {"Pendulum-v1", "MountainCarContinuous-v0"};
  std::vector<uint64_t> seeds = {0, 1, 2};
  long long timesteps = 0;  // 0: the preset's
  bool zoo = false;
  std::string config_file;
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
    } else if (flag == "--timesteps") {
      args.timesteps = std::stoll(value);
    } else if (flag == "--config") {
      args.config_file = value;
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
  std::printf("| env | preset | seed | steps | wall s | steps/s | teacher return (100 ep) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  bool all_met = true;
  for (const std::string& env : args.envs) {
    for (uint64_t seed : args.seeds) {
      auto preset = args.zoo ? xrl::rl::GaussianPpoZooPreset(env) : xrl::rl::GaussianPpoPreset(env);
      if (!preset.ok()) {
        std::fprintf(stderr, "%s\n", preset.status().ToString().c_str());
        return 1;
      }
      xrl::rl::GaussianPpoConfig config = *preset;
      if (!args.config_file.empty()) {
        std::ifstream in(args.config_file);
        std::stringstream text;
        text << in.rdbuf();
        const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
        if (absl::Status s = xrl::rl::ApplyJson(j, &config); !s.ok()) {
          std::fprintf(stderr, "%s: %s\n", args.config_file.c_str(), s.ToString().c_str());
          return 2;
        }
      }
      config.ppo.seed = seed;
      if (args.timesteps > 0) config.ppo.total_timesteps = args.timesteps;
      auto trained = xrl::rl::TrainGaussianPpo(config);
      if (!trained.ok()) {
        std::fprintf(stderr, "%s\n", trained.status().ToString().c_str());
        return 1;
      }
      auto eval = xrl::eval::Evaluate(trained->teacher, {});
      const auto& last = trained->curve.back();
      const double target = env == "Pendulum-v1" ? -200.0 : 90.0;
      all_met = all_met && eval->mean >= target;
      std::printf("| %s | %s | %llu | %lld | %.2f | %.0f | %.1f +- %.1f |\n", env.c_str(),
                  args.zoo ? "zoo" : "xrl", static_cast<unsigned long long>(seed),
                  static_cast<long long>(last.timesteps), trained->wall_seconds,
                  last.timesteps / trained->wall_seconds, eval->mean, eval->std);
      std::fflush(stdout);
    }
  }
  std::printf("targets %s\n", all_met ? "met" : "missed");
  return 0;
}
