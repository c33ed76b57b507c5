#include "core/rl/running_stats.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/util/json_reader.h"

namespace xrl::rl {

RunningMeanStd::RunningMeanStd(int dim) : mean_(dim, 0.0), var_(dim, 1.0) {}

template <typename T>
void RunningMeanStd::UpdateImpl(std::span<const T> batch, int rows) {
  if (rows <= 0) return;
  const int d = dim();
  for (int k = 0; k < d; ++k) {
    double sum = 0.0;
    for (int r = 0; r < rows; ++r) sum += batch[static_cast<size_t>(r) * d + k];
    const double batch_mean = sum / rows;
    double sq = 0.0;
    for (int r = 0; r < rows; ++r) {
      const double diff = batch[static_cast<size_t>(r) * d + k] - batch_mean;
      sq += diff * diff;
    }
    const double batch_var = sq / rows;
    const double delta = batch_mean - mean_[k];
    const double total = count_ + rows;
    const double m2 = var_[k] * count_ + batch_var * rows + delta * delta * count_ * rows / total;
    mean_[k] += delta * rows / total;
    var_[k] = m2 / total;
  }
  count_ += rows;
}

void RunningMeanStd::Update(std::span<const float> batch, int rows) { UpdateImpl(batch, rows); }
void RunningMeanStd::Update(std::span<const double> batch, int rows) { UpdateImpl(batch, rows); }

nlohmann::json RunningMeanStd::ToJson() const {
  return {{"mean", mean_}, {"var", var_}, {"count", count_}};
}

absl::Status RunningMeanStd::FromJson(const nlohmann::json& j) {
  util::JsonReader r(j);
  std::vector<double> mean, var;
  double count = 0.0;
  r.Read("mean", &mean);
  r.Read("var", &var);
  r.Read("count", &count);
  if (!r.ok()) return r.status();
  return Set(std::move(mean), std::move(var), count);
}

absl::Status RunningMeanStd::Set(std::vector<double> mean, std::vector<double> var, double count) {
  if (mean.size() != var.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("var: has ", var.size(), " entries, mean has ", mean.size()));
  }
  for (size_t k = 0; k < var.size(); ++k) {
    if (!(var[k] >= 0.0)) {
      return absl::InvalidArgumentError(
          absl::StrCat("var: entry ", k, " is ", var[k], ": must be >= 0"));
    }
  }
  if (!(count > 0.0)) {
    return absl::InvalidArgumentError(absl::StrCat("count: must be > 0, got ", count));
  }
  mean_ = std::move(mean);
  var_ = std::move(var);
  count_ = count;
  return absl::OkStatus();
}

void ObservationNormalizer::Normalize(std::span<const float> in, std::span<float> out) const {
  const int d = stats_.dim();
  for (size_t i = 0; i < in.size(); ++i) {
    const int k = static_cast<int>(i % d);
    const double z = (in[i] - stats_.mean()[k]) / std::sqrt(stats_.var()[k] + 1e-8);
    out[i] = static_cast<float>(std::clamp(z, -clip_, clip_));
  }
}

nlohmann::json ObservationNormalizer::ToJson() const {
  return {{"stats", stats_.ToJson()}, {"clip", clip_}};
}

absl::Status ObservationNormalizer::FromJson(const nlohmann::json& j) {
  util::JsonReader r(j);
  double clip = 0.0;
  r.Read("clip", &clip);
  if (r.ok() && !(clip > 0.0)) r.Fail("clip", absl::StrCat("must be > 0, got ", clip));
  RunningMeanStd stats;
  if (const nlohmann::json* s = r.Find("stats"); s != nullptr) {
    r.Merge("stats", stats.FromJson(*s));
  } else {
    r.Fail("stats", "required key is missing");
  }
  if (!r.ok()) return r.status();
  clip_ = clip;
  stats_ = std::move(stats);
  return absl::OkStatus();
}

RewardNormalizer::RewardNormalizer(int num_envs, double gamma, double clip)
    : stats_(1), returns_(num_envs, 0.0), gamma_(gamma), clip_(clip) {}

double RewardNormalizer::Scale() const { return 1.0 / std::sqrt(stats_.var()[0] + 1e-8); }

absl::Status RewardNormalizer::Restore(RunningMeanStd stats, std::vector<double> returns) {
  if (stats.dim() != 1 || returns.size() != returns_.size()) {
    return absl::InvalidArgumentError(absl::StrCat("reward normaliser: ", returns.size(),
                                                   " returns of dimension ", stats.dim(), ", ",
                                                   returns_.size(), " of dimension 1 expected"));
  }
  stats_ = std::move(stats);
  returns_ = std::move(returns);
  return absl::OkStatus();
}

void RewardNormalizer::Apply(std::span<double> rewards, std::span<const unsigned char> ended) {
  for (size_t e = 0; e < returns_.size(); ++e) returns_[e] = returns_[e] * gamma_ + rewards[e];
  stats_.Update(std::span<const double>(returns_), static_cast<int>(returns_.size()));
  const double scale = std::sqrt(stats_.var()[0] + 1e-8);
  for (size_t e = 0; e < returns_.size(); ++e) {
    rewards[e] = std::clamp(rewards[e] / scale, -clip_, clip_);
    if (ended[e]) returns_[e] = 0.0;
  }
}

}  // namespace xrl::rl
