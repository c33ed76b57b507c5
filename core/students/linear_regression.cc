#include "core/students/linear_regression.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "core/envs/registry.h"
#include "core/util/json_reader.h"

namespace xrl::students {

absl::Status LinearRegressionOptions::Validate() const {
  if (!(alpha >= 0.0 && alpha <= 1e12)) {
    return absl::InvalidArgumentError(
        absl::StrCat("alpha = ", alpha, " is out of range: allowed 0..1e12"));
  }
  return absl::OkStatus();
}

nlohmann::json ToJson(const LinearRegressionOptions& o) { return {{"alpha", o.alpha}}; }

absl::Status ApplyJson(const nlohmann::json& j, LinearRegressionOptions* o) {
  LinearRegressionOptions read = *o;
  util::JsonReader r(j);
  r.ReadOptional("alpha", &read.alpha);
  r.RejectUnknownKeys();
  if (r.ok()) *o = read;
  return r.status();
}

LinearStudent::LinearStudent(std::string env_id, int obs_dim, std::vector<double> coef,
                             std::vector<double> intercept, std::vector<float> low,
                             std::vector<float> high)
    : env_id_(std::move(env_id)),
      obs_dim_(obs_dim),
      coef_(std::move(coef)),
      intercept_(std::move(intercept)),
      low_(std::move(low)),
      high_(std::move(high)) {}

void LinearStudent::Predict(std::span<const float> obs, std::span<double> out) const {
  for (int k = 0; k < action_dim(); ++k) {
    double v = intercept_[k];
    for (int j = 0; j < obs_dim_; ++j) {
      v += coef_[static_cast<size_t>(k) * obs_dim_ + j] * static_cast<double>(obs[j]);
    }
    out[k] = v;
  }
}

void LinearStudent::Act(std::span<const float> obs, std::span<float> action) const {
  std::vector<double> v(action_dim());
  Predict(obs, v);
  for (int k = 0; k < action_dim(); ++k) {
    action[k] = std::clamp(static_cast<float>(v[k]), low_[k], high_[k]);
  }
}

std::vector<double> LinearStudent::Contributions(std::span<const float> obs, int k) const {
  std::vector<double> c(obs_dim_);
  for (int j = 0; j < obs_dim_; ++j) {
    c[j] = coef_[static_cast<size_t>(k) * obs_dim_ + j] * static_cast<double>(obs[j]);
  }
  return c;
}

bool LinearStudent::Equal(const LinearStudent& other) const {
  return env_id_ == other.env_id_ && obs_dim_ == other.obs_dim_ && coef_ == other.coef_ &&
         intercept_ == other.intercept_ && low_ == other.low_ && high_ == other.high_;
}

nlohmann::json LinearStudent::ToJson() const {
  return {{"format", "xrl.linear_regression"},
          {"version", kFormatVersion},
          {"env_id", env_id_},
          {"obs_dim", obs_dim_},
          {"coef", coef_},
          {"intercept", intercept_},
          {"action_low", low_},
          {"action_high", high_}};
}

absl::StatusOr<LinearStudent> LinearStudent::FromJson(const nlohmann::json& j) {
  util::JsonReader r(j);
  r.ReadHeader("xrl.linear_regression", kFormatVersion, "linear regression");
  std::string env_id;
  int obs_dim = 0;
  std::vector<double> coef, intercept;
  std::vector<float> low, high;
  r.Read("env_id", &env_id);
  r.Read("obs_dim", &obs_dim);
  r.Read("coef", &coef);
  r.Read("intercept", &intercept);
  r.Read("action_low", &low);
  r.Read("action_high", &high);
  if (!r.ok()) return r.status();
  absl::StatusOr<const envs::EnvSpec*> spec = envs::FindEnv(env_id);
  if (!spec.ok()) return spec.status();
  const size_t dim = static_cast<size_t>((*spec)->action_dim());
  if (!(*spec)->continuous_actions() || obs_dim != (*spec)->obs_dim() || intercept.size() != dim ||
      coef.size() != dim * obs_dim || low.size() != dim || high.size() != dim) {
    return absl::InvalidArgumentError("linear regression dimensions do not match its environment");
  }
  const auto finite = [](double v) { return std::isfinite(v); };
  if (!std::all_of(coef.begin(), coef.end(), finite) ||
      !std::all_of(intercept.begin(), intercept.end(), finite)) {
    return absl::InvalidArgumentError("linear regression coefficients must be finite");
  }
  return LinearStudent(env_id, obs_dim, std::move(coef), std::move(intercept), std::move(low),
                       std::move(high));
}

absl::StatusOr<LinearStudent> FitLinearRegression(const data::ContinuousDataset& data,
                                                  const LinearRegressionOptions& options,
                                                  std::span<const double> weights) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (absl::Status s = data.Validate(); !s.ok()) return s;
  if (data.size() == 0) return absl::InvalidArgumentError("cannot fit to zero rows");
  if (absl::Status s = data::ValidateWeights(data, weights); !s.ok()) return s;
  const int n = data.size();
  const int d = data.obs_dim;
  const int k = data.action_dim;
  Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
  if (!weights.empty()) w = Eigen::Map<const Eigen::VectorXd>(weights.data(), n);
  const double w_sum = w.sum();
  if (!(w_sum > 0.0)) return absl::InvalidArgumentError("the weights sum to zero");

  Eigen::MatrixXd x(n, d);
  Eigen::MatrixXd y(n, k);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < d; ++j) x(i, j) = static_cast<double>(data.row(i)[j]);
    for (int c = 0; c < k; ++c) y(i, c) = static_cast<double>(data.action(i)[c]);
  }
  const Eigen::RowVectorXd x_mean = (w.transpose() * x) / w_sum;
  const Eigen::RowVectorXd y_mean = (w.transpose() * y) / w_sum;
  // Weighted least squares: scale the centred rows by sqrt(w).
  const Eigen::VectorXd sw = w.cwiseSqrt();
  Eigen::MatrixXd a(n + d, d);
  Eigen::MatrixXd b(n + d, k);
  a.topRows(n) = sw.asDiagonal() * (x.rowwise() - x_mean);
  b.topRows(n) = sw.asDiagonal() * (y.rowwise() - y_mean);
  a.bottomRows(d) = std::sqrt(options.alpha) * Eigen::MatrixXd::Identity(d, d);
  b.bottomRows(d).setZero();
  const Eigen::MatrixXd solution = a.colPivHouseholderQr().solve(b);  // d x k

  std::vector<double> coef(static_cast<size_t>(k) * d);
  std::vector<double> intercept(k);
  for (int c = 0; c < k; ++c) {
    for (int j = 0; j < d; ++j) coef[static_cast<size_t>(c) * d + j] = solution(j, c);
    intercept[c] = y_mean(c) - x_mean.dot(solution.col(c).transpose());
  }
  const envs::EnvSpec& spec = **envs::FindEnv(data.env_id);  // checked by Validate
  return LinearStudent(data.env_id, d, std::move(coef), std::move(intercept), spec.action_box.low,
                       spec.action_box.high);
}

}  // namespace xrl::students
