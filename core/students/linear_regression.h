// Linear student for continuous actions: least squares (scikit-learn's LinearRegression) or, with
// alpha > 0, L2-regularised least squares (Ridge), each with an unpenalised intercept.
#ifndef XRL_CORE_STUDENTS_LINEAR_REGRESSION_H_
#define XRL_CORE_STUDENTS_LINEAR_REGRESSION_H_

#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/data/dataset.h"
#include "core/rl/continuous_policy.h"

namespace xrl::students {

struct LinearRegressionOptions {
  // L2 penalty on the coefficients (Ridge's alpha); 0 is ordinary least squares. Range 0..1e12.
  double alpha = 0.0;

  absl::Status Validate() const;
  bool operator==(const LinearRegressionOptions&) const = default;
};

nlohmann::json ToJson(const LinearRegressionOptions& o);
// Overrides the fields present; an unknown key or a wrong type is an InvalidArgumentError naming
// the key, and leaves *o unchanged. Ranges: Validate().
absl::Status ApplyJson(const nlohmann::json& j, LinearRegressionOptions* o);

// action_k = intercept_k + sum_j coef[k][j] * obs_j, clipped to the action box when acting.
// Immutable after construction; thread-safe const methods.
class LinearStudent final : public rl::ContinuousPolicy {
 public:
  static constexpr int kFormatVersion = 1;

  // coef: row-major action_dim x obs_dim; intercept: action_dim; low/high: the action box.
  LinearStudent(std::string env_id, int obs_dim, std::vector<double> coef,
                std::vector<double> intercept, std::vector<float> low, std::vector<float> high);

  const std::string& env_id() const override { return env_id_; }
  int obs_dim() const override { return obs_dim_; }
  int action_dim() const override { return static_cast<int>(intercept_.size()); }
  // Predict rounded to float32 and clipped to the action box.
  void Act(std::span<const float> obs, std::span<float> action) const override;
  // The unclipped linear prediction (scikit-learn's predict); writes action_dim() values.
  void Predict(std::span<const float> obs, std::span<double> out) const;

  const std::vector<double>& coef() const { return coef_; }
  const std::vector<double>& intercept() const { return intercept_; }
  // Per-feature contributions coef[k][j] * obs_j to action component k (obs_dim() values).
  std::vector<double> Contributions(std::span<const float> obs, int k = 0) const;

  // {"format": "xrl.linear_regression", "version", "env_id", "obs_dim", "coef", "intercept",
  //  "action_low", "action_high"}.
  nlohmann::json ToJson() const;
  static absl::StatusOr<LinearStudent> FromJson(const nlohmann::json& j);
  // Same environment, identical coefficient bits and bounds.
  bool Equal(const LinearStudent& other) const;

 private:
  std::string env_id_;
  int obs_dim_;
  std::vector<double> coef_;
  std::vector<double> intercept_;
  std::vector<float> low_;
  std::vector<float> high_;
};

// Fits by centring X (float32 observations as double) and y on their (weighted) means and solving
// the least-squares problem [Xc; sqrt(alpha) I] w = [yc; 0] by column-pivoting Householder QR;
// intercept = mean(y) - mean(X) . w. `weights`: empty (all 1) or one finite, non-negative weight
// per row with a positive sum. A rank-deficient X without penalty gets the QR's basic solution.
absl::StatusOr<LinearStudent> FitLinearRegression(const data::ContinuousDataset& data,
                                                  const LinearRegressionOptions& options,
                                                  std::span<const double> weights = {});

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_LINEAR_REGRESSION_H_
