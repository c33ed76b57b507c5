#include "core/export/vec_normalize.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/util/json_reader.h"

namespace xrl::exports {
namespace {

absl::Status CheckVector(const char* field, const std::vector<double>& v, int obs_dim,
                         bool non_negative) {
  if (static_cast<int>(v.size()) != obs_dim) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": has ", v.size(),
                                                   " entries; the environment's observations have ",
                                                   obs_dim, " (must be equal)"));
  }
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]) || (non_negative && v[i] < 0.0)) {
      return absl::InvalidArgumentError(absl::StrCat(field, "[", i, "] = ", v[i], " must be ",
                                                     non_negative ? "finite and >= 0" : "finite"));
    }
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status VecNormalize::Validate(int obs_dim) const {
  if (absl::Status s = CheckVector("mean", mean, obs_dim, false); !s.ok()) return s;
  if (absl::Status s = CheckVector("var", var, obs_dim, true); !s.ok()) return s;
  if (!(clip_obs > 0.0) || !std::isfinite(clip_obs)) {
    return absl::InvalidArgumentError(
        absl::StrCat("clip_obs = ", clip_obs, " is out of range: must be finite and > 0"));
  }
  if (!(epsilon > 0.0) || !std::isfinite(epsilon)) {
    return absl::InvalidArgumentError(
        absl::StrCat("epsilon = ", epsilon, " is out of range: must be finite and > 0"));
  }
  return absl::OkStatus();
}

void VecNormalize::Apply(std::span<const float> obs, std::span<float> out) const {
  for (size_t i = 0; i < obs.size(); ++i) {
    const double z = (static_cast<double>(obs[i]) - mean[i]) / std::sqrt(var[i] + epsilon);
    out[i] = static_cast<float>(std::clamp(z, -clip_obs, clip_obs));
  }
}

nlohmann::json VecNormalize::ToJson() const {
  return {{"mean", mean}, {"var", var}, {"clip_obs", clip_obs}, {"epsilon", epsilon}};
}

absl::StatusOr<VecNormalize> VecNormalize::FromJson(const nlohmann::json& j) {
  VecNormalize n;
  util::JsonReader r(j);
  r.Read("mean", &n.mean);
  r.Read("var", &n.var);
  r.ReadOptional("clip_obs", &n.clip_obs);
  r.ReadOptional("epsilon", &n.epsilon);
  r.RejectUnknownKeys();
  if (!r.ok()) return r.status();
  return n;
}

}  // namespace xrl::exports
