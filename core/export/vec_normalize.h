// The observation statistics of Stable-Baselines3's VecNormalize, for a teacher trained behind it:
// an imported policy sees clip((obs - mean) / sqrt(var + epsilon), -clip_obs, clip_obs).
#ifndef XRL_CORE_EXPORT_VEC_NORMALIZE_H_
#define XRL_CORE_EXPORT_VEC_NORMALIZE_H_

#include <nlohmann/json.hpp>
#include <span>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace xrl::exports {

struct VecNormalize {
  // Per observation component: the running mean and population variance (>= 0) VecNormalize
  // kept (its obs_rms.mean and obs_rms.var).
  std::vector<double> mean;
  std::vector<double> var;
  // Normalised values are clipped to [-clip_obs, clip_obs]; > 0 (VecNormalize's default 10).
  double clip_obs = 10.0;
  // Added to the variance before the square root; > 0 (VecNormalize's default 1e-8).
  double epsilon = 1e-8;

  // mean and var finite with `obs_dim` entries each, var >= 0, clip_obs and epsilon as above.
  // Errors name the field.
  absl::Status Validate(int obs_dim) const;

  // Normalises one observation (obs_dim entries) into `out`, in double as numpy does, rounded to
  // float32 at the end.
  void Apply(std::span<const float> obs, std::span<float> out) const;

  // {"mean": [..], "var": [..], "clip_obs", "epsilon"}; FromJson requires mean and var, the other
  // two default as above, unknown keys are errors. FromJson does not call Validate (the width is
  // the environment's).
  nlohmann::json ToJson() const;
  static absl::StatusOr<VecNormalize> FromJson(const nlohmann::json& j);
};

}  // namespace xrl::exports

#endif  // XRL_CORE_EXPORT_VEC_NORMALIZE_H_
