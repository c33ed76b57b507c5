// The paper's pipeline on the continuous environments: Gaussian PPO teacher (xrl preset), a
// 10,000-step dataset of its deterministic actions (episode k reset with 20000 + k), regression
// trees of depth 1-4 and a linear student fitted to it (behaviour cloning) and, with --dagger,
// the same trees by DAgger (10 rounds of 10,000 steps) and, with --viper, by VIPER (the same with
// states weighted by the critic's Q gap over the candidate actions); everything evaluated over 100
// episodes (reset seeds 10000 + i) with fidelity on the student's own states (mean |a_s - a_t|,
// R^2). Usage: continuous_bc_bench [--env ID|all] [--seeds 0,1,2] [--dagger 0|1] [--viper 0|1]
//        [--teacher-dir DIR]
// (DIR: teachers are loaded from DIR/<env>_<seed>.json when present, else trained and saved).
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "core/data/collector.h"
#include "core/eval/evaluate.h"
#include "core/eval/fidelity.h"
#include "core/imitation/dagger.h"
#include "core/rl/gaussian_ppo_trainer.h"
#include "core/students/cart.h"
#include "core/students/linear_regression.h"

namespace {

struct Args {
  std::vector<std::string> envs = {"Pendulum-v1", "MountainCarContinuous-v0"};
  std::vector<uint64_t> seeds = {0, 1, 2};
  bool dagger = false;
  bool viper = false;
  std::string teacher_dir;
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
    } else if (flag == "--dagger") {
      args.dagger = value == "1";
    } else if (flag == "--viper") {
      args.viper = value == "1";
    } else if (flag == "--teacher-dir") {
      args.teacher_dir = value;
    } else {
      std::fprintf(stderr, "unknown flag %s\n", flag.c_str());
      std::exit(2);
    }
  }
  return args;
}

template <typename T>
T Check(absl::StatusOr<T> v) {
  if (!v.ok()) {
    std::fprintf(stderr, "%s\n", v.status().ToString().c_str());
    std::exit(1);
  }
  return *std::move(v);
}

xrl::rl::GaussianPpoTeacher Teacher(const Args& args, const std::string& env, uint64_t seed) {
  const std::string path = args.teacher_dir.empty() ? ""
                                                    : args.teacher_dir + "/" + env + "_" +
                                                          std::to_string(seed) + ".json";
  if (!path.empty()) {
    std::ifstream in(path);
    if (in.good()) {
      std::stringstream text;
      text << in.rdbuf();
      return Check(xrl::rl::GaussianPpoTeacher::FromJson(nlohmann::json::parse(text.str())));
    }
  }
  xrl::rl::GaussianPpoConfig config = Check(xrl::rl::GaussianPpoPreset(env));
  config.ppo.seed = seed;
  xrl::rl::GaussianPpoTeacher teacher = Check(xrl::rl::TrainGaussianPpo(config)).teacher;
  if (!path.empty()) std::ofstream(path) << teacher.ToJson().dump();
  return teacher;
}

void Row(const std::string& env, uint64_t seed, const std::string& agent,
         const xrl::rl::ContinuousPolicy& student, const xrl::rl::ContinuousPolicy& teacher) {
  const auto f = Check(xrl::eval::StudentStateFidelity<xrl::rl::Box>(student, teacher, {}));
  std::printf("| %s | %llu | %s | %.1f +- %.1f | %.3f | %.3f |\n", env.c_str(),
              static_cast<unsigned long long>(seed), agent.c_str(), f.student_returns.mean,
              f.student_returns.std, f.fidelity.mean_abs_difference, f.fidelity.r_squared);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = Parse(argc, argv);
  std::printf("| env | seed | agent | return (100 ep) | mean abs action diff | R^2 vs teacher |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const std::string& env : args.envs) {
    for (uint64_t seed : args.seeds) {
      const xrl::rl::GaussianPpoTeacher teacher = Teacher(args, env, seed);
      Row(env, seed, "teacher", teacher, teacher);
      const xrl::data::ContinuousDataset d =
          Check(xrl::data::Collect(teacher, xrl::data::CollectConfig{}));
      for (int depth = 1; depth <= 4; ++depth) {
        xrl::students::CartOptions o = xrl::students::RegressionCartDefaults();
        o.max_depth = depth;
        Row(env, seed, "tree d" + std::to_string(depth), Check(xrl::students::FitCart(d, o)),
            teacher);
      }
      Row(env, seed, "linear", Check(xrl::students::FitLinearRegression(d, {})), teacher);
      for (int depth = 1; depth <= 4; ++depth) {
        xrl::students::CartOptions o = xrl::students::RegressionCartDefaults();
        o.max_depth = depth;
        const xrl::imitation::StudentFitter<xrl::students::RegressionTree> fit =
            [&](const xrl::data::ContinuousDataset& data, std::span<const double> w) {
              return xrl::students::FitCart(data, o, w);
            };
        if (args.dagger) {
          const auto result = Check(xrl::imitation::RunDagger(teacher, fit, {}));
          Row(env, seed, "dagger d" + std::to_string(depth), *result.best, teacher);
        }
        if (args.viper) {
          xrl::imitation::DaggerOptions viper;
          viper.viper = true;
          viper.q.gamma = teacher.config().ppo.gamma;
          const auto result = Check(xrl::imitation::RunDagger(teacher, fit, viper));
          Row(env, seed, "viper d" + std::to_string(depth), *result.best, teacher);
        }
      }
    }
  }
  return 0;
}
