// The submit verbs' flags turned into typed job specs: pure functions (files are read, no RPC),
// so what reaches the server is testable. Ranges and defaults are the server's (its Validate()s,
// quoted in proto/xrl/v1/jobs.proto); an unset flag leaves its field unset.
#ifndef XRL_CLIENT_SPEC_BUILDERS_H_
#define XRL_CLIENT_SPEC_BUILDERS_H_

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "xrl/v1/jobs.pb.h"

namespace xrl::client {

// Largest --config / --options file read.
inline constexpr size_t kMaxOptionsFileBytes = size_t{1} << 20;

struct TrainFlags {
  std::string env_id;
  uint64_t seed = 0;
  // Unset: the preset's.
  std::optional<int64_t> timesteps;
  // A JSON object of xrl.v1.PpoOverrides fields (proto or lowerCamel names); empty: none.
  std::string config_file;
};

// InvalidArgumentError "--config <file>: <key>: ..." for an unknown key or a mistyped value, and
// the ReadFileAtMost errors for a missing, unreadable or too large file.
absl::StatusOr<v1::TrainSpec> BuildTrainSpec(const TrainFlags& flags);

struct DistillFlags {
  std::string dataset;
  // StudentNames() / MethodNames().
  std::string student;
  std::string method = "bc";
  // tree.max_depth (oblique.max_depth for student "oblique"), dagger.iterations and
  // dagger.steps_per_iteration.
  std::optional<int32_t> max_depth;
  // oblique.max_split_features (student "oblique" only; refused for another student).
  std::optional<int32_t> max_split_features;
  std::optional<int32_t> iterations;
  std::optional<int32_t> steps_per_iteration;
  // dagger.q_estimator by QEstimatorNames() ("critic", "rollout"; VIPER only, the server's check).
  std::optional<std::string> q_estimator;
  // tune.budget, tune.search_episodes, tune.seed and tune.exhaustive_grid (method tune; a
  // given exhaustive_grid of 0, "off", is sent as set).
  std::optional<int64_t> budget;
  std::optional<int32_t> search_episodes;
  std::optional<uint64_t> tune_seed;
  std::optional<int32_t> exhaustive_grid;
  // A JSON object with any of "tree" (xrl.v1.TreeOptions), "oblique", "logreg" (LogRegOptions) and
  // "dagger" (DaggerOptions) and "tune" (TuneOptions); the flags above override what it sets.
  // Empty: none.
  std::string options_file;
};

// As BuildTrainSpec for the file ("--options <file>: ..."); a key other than tree, logreg, dagger
// and tune is refused naming it. Which options fit which student and method is the server's
// check.
absl::StatusOr<v1::DistillSpec> BuildDistillSpec(const DistillFlags& flags);

struct PipelineFlags {
  // Environment ids; "paper" and "all" stand for the paper's three (PaperEnvs()), "continuous"
  // for ContinuousEnvIds().
  std::vector<std::string> envs;
  uint64_t seed = 0;
  std::optional<int64_t> timesteps;
  std::optional<int32_t> steps;
  std::optional<int32_t> episodes;
  std::vector<int32_t> depths;
  // MethodNames().
  std::vector<std::string> methods;
  // Unless depths / methods are given: depths 1..6 by bc, dagger and viper (bc and dagger when a
  // continuous-action environment is listed: the server refuses viper for those).
  bool frontier = false;
  bool no_logreg = false;
  // The tune children's tune.budget, tune.search_episodes, tune.seed and tune.exhaustive_grid
  // (PipelineSpec.tune; only with the tune method, the server refuses them otherwise).
  std::optional<int64_t> tune_budget;
  std::optional<int32_t> tune_search_episodes;
  std::optional<uint64_t> tune_seed;
  std::optional<int32_t> exhaustive_grid;
  // The VIPER children's q estimator (PipelineSpec.q_estimator) by QEstimatorNames().
  std::optional<std::string> q_estimator;
  // Teacher job ids (train or import) used instead of training (PipelineSpec.teachers).
  std::vector<std::string> teachers;
};

// CartPole-v1, MountainCar-v0, Acrobot-v1.
const std::vector<std::string>& PaperEnvs();
// Pendulum-v1, MountainCarContinuous-v0.
const std::vector<std::string>& ContinuousEnvIds();

// `envs` with "paper", "all" and "continuous" expanded (order kept), `command` =
// PipelineCommandLine(flags); logreg is set (to false) only with no_logreg.
absl::StatusOr<v1::PipelineSpec> BuildPipelineSpec(const PipelineFlags& flags);

// "xrlctl pipeline --env CartPole-v1 --seed 3 ..." with the flags that differ from the defaults,
// as shown in the report.
std::string PipelineCommandLine(const PipelineFlags& flags);

}  // namespace xrl::client

#endif  // XRL_CLIENT_SPEC_BUILDERS_H_
