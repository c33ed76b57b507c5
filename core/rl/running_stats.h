// Running mean and variance (Chan et al.'s parallel update), and VecNormalize-style observation
// and reward normalisers built on it.
#ifndef XRL_CORE_RL_RUNNING_STATS_H_
#define XRL_CORE_RL_RUNNING_STATS_H_

#include <nlohmann/json.hpp>
#include <span>
#include <vector>

#include "absl/status/status.h"

namespace xrl::rl {

// Per-dimension mean and population variance of every vector seen. Starts from count 1e-4 with
// mean 0 and variance 1, like Stable-Baselines3's RunningMeanStd.
class RunningMeanStd {
 public:
  explicit RunningMeanStd(int dim = 0);

  // Adds `rows` vectors stored row-major in `batch` (rows x dim()).
  void Update(std::span<const float> batch, int rows);
  void Update(std::span<const double> batch, int rows);

  int dim() const { return static_cast<int>(mean_.size()); }
  const std::vector<double>& mean() const { return mean_; }
  const std::vector<double>& var() const { return var_; }
  double count() const { return count_; }

  // {"mean": [..], "var": [..], "count"}. FromJson reads it back (var >= 0, count > 0), or returns
  // an InvalidArgumentError naming the key and leaves *this unchanged.
  nlohmann::json ToJson() const;
  absl::Status FromJson(const nlohmann::json& j);
  // Sets the statistics (same checks and messages as FromJson; unchanged on error).
  absl::Status Set(std::vector<double> mean, std::vector<double> var, double count);

 private:
  template <typename T>
  void UpdateImpl(std::span<const T> batch, int rows);

  std::vector<double> mean_;
  std::vector<double> var_;
  double count_ = 1e-4;
};

// obs -> clip((obs - mean) / sqrt(var + 1e-8), -clip, clip), statistics from RunningMeanStd.
class ObservationNormalizer {
 public:
  ObservationNormalizer() = default;
  ObservationNormalizer(int dim, double clip) : stats_(dim), clip_(clip) {}

  void Update(std::span<const float> batch, int rows) { stats_.Update(batch, rows); }
  // Normalises `in` (rows x dim, row-major) into `out`.
  void Normalize(std::span<const float> in, std::span<float> out) const;

  const RunningMeanStd& stats() const { return stats_; }
  RunningMeanStd& mutable_stats() { return stats_; }
  double clip() const { return clip_; }
  // {"stats": RunningMeanStd's form, "clip" (> 0)}; FromJson as RunningMeanStd's.
  nlohmann::json ToJson() const;
  absl::Status FromJson(const nlohmann::json& j);

 private:
  RunningMeanStd stats_;
  double clip_ = 10.0;
};

// Scales rewards by the running standard deviation of the discounted return, per environment,
// clipped to +/-clip (VecNormalize's norm_reward). Only used during training.
class RewardNormalizer {
 public:
  RewardNormalizer(int num_envs, double gamma, double clip);

  // Updates the return statistics with this step's rewards and normalises them in place; `ended`
  // restarts an environment's discounted return.
  void Apply(std::span<double> rewards, std::span<const unsigned char> ended);
  // The factor Apply multiplies rewards by now (before clipping): 1 / sqrt(var + 1e-8).
  double Scale() const;

  // The state a checkpoint keeps: the return statistics and each environment's discounted return.
  // Restore refuses (InvalidArgumentError, unchanged) another number of environments.
  const RunningMeanStd& stats() const { return stats_; }
  const std::vector<double>& returns() const { return returns_; }
  absl::Status Restore(RunningMeanStd stats, std::vector<double> returns);

 private:
  RunningMeanStd stats_;
  std::vector<double> returns_;
  double gamma_;
  double clip_;
};

}  // namespace xrl::rl

#endif  // XRL_CORE_RL_RUNNING_STATS_H_
