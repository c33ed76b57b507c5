// L2-regularised logistic regression (scikit-learn's LogisticRegression defaults), fitted exactly
// by Newton's method with a backtracking line search.
#ifndef XRL_CORE_STUDENTS_LOGISTIC_REGRESSION_H_
#define XRL_CORE_STUDENTS_LOGISTIC_REGRESSION_H_

#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/data/dataset.h"
#include "core/rl/policy.h"
#include "core/util/cancel_token.h"

namespace xrl::students {

struct LogRegOptions {
  // Inverse regularisation strength: minimises C * sum_i w_i loss_i + ||W||^2 / 2 (intercepts
  // unpenalised), as scikit-learn. Range (0, 1e12].
  double C = 1.0;
  // Fit on features standardised to mean 0 and standard deviation 1 (population, zero-variance
  // features left unscaled); the model applies the same transform when predicting.
  bool standardize = false;
  // Newton iterations at most (1..1000) and the tolerance on the max-norm of the mean loss's
  // gradient (0 < tol < 1).
  int max_iter = 100;
  double tol = 1e-10;

  absl::Status Validate() const;
  bool operator==(const LogRegOptions&) const = default;
};

nlohmann::json ToJson(const LogRegOptions& o);
// Overrides the fields present (ToJson's keys); an unknown key or a wrong type is an
// InvalidArgumentError naming the key, and leaves *o unchanged. Ranges: Validate().
absl::Status ApplyJson(const nlohmann::json& j, LogRegOptions* o);

// Logits over the classes present in the training data: with two classes one row (the log-odds
// of the higher class against the lower, as scikit-learn's binary model), with more a
// multinomial row per class. Absent classes get probability 0 and are never chosen.
class LogisticRegression final : public rl::Policy {
 public:
  static constexpr int kFormatVersion = 1;

  const std::string& env_id() const override { return env_id_; }
  int obs_dim() const override { return obs_dim_; }
  int num_actions() const override { return num_actions_; }
  int Act(std::span<const float> obs) const override;
  void ActionProbabilities(std::span<const float> obs, std::span<double> probs) const override;

  // Classes present in training, ascending.
  const std::vector<int>& classes() const { return classes_; }
  // coef(): rows x obs_dim weights on the (standardised, if so fitted) features; intercept(): rows.
  const Eigen::MatrixXd& coef() const { return coef_; }
  const Eigen::VectorXd& intercept() const { return intercept_; }
  bool standardized() const { return !mean_.empty(); }
  // The standardisation: z_j = (x_j - feature_mean()[j]) / feature_scale()[j]; empty unless
  // standardized().
  const std::vector<double>& feature_mean() const { return mean_; }
  const std::vector<double>& feature_scale() const { return scale_; }
  // The transform applied to observations before the weights (identity when not standardised).
  double Transform(int feature, float x) const;

  // Per present class: the logit and each feature's contribution weight * transformed value; the
  // binary model's lower class has logit 0 with zero contributions. Probabilities are the softmax
  // of the logits.
  struct Contributions {
    std::vector<int> classes;
    std::vector<double> logits;
    std::vector<double> intercepts;
    std::vector<std::vector<double>> per_feature;  // [class][feature]
  };
  Contributions Explain(std::span<const float> obs) const;

  // Scale-aware importance: sum over rows of |weight| times the feature's training standard
  // deviation (1 for a standardised model), normalised to sum to 1.
  std::vector<double> FeatureImportances() const;
  // The training standard deviation of each raw feature.
  const std::vector<double>& feature_std() const { return feature_std_; }
  int iterations() const { return iterations_; }

  nlohmann::json ToJson() const;
  static absl::StatusOr<LogisticRegression> FromJson(const nlohmann::json& j);

 private:
  friend absl::StatusOr<LogisticRegression> FitLogisticRegression(const data::Dataset&,
                                                                  const LogRegOptions&,
                                                                  std::span<const double>,
                                                                  const util::CancelToken*);
  // Logits of the present classes (binary: {0, z}).
  Eigen::VectorXd Logits(std::span<const float> obs) const;

  std::string env_id_;
  int obs_dim_ = 0;
  int num_actions_ = 0;
  std::vector<int> classes_;
  Eigen::MatrixXd coef_;
  Eigen::VectorXd intercept_;
  std::vector<double> mean_;  // empty unless standardised
  std::vector<double> scale_;
  std::vector<double> feature_std_;
  int iterations_ = 0;
};

// `weights` is empty (all 1) or one finite, non-negative weight per row (data::ValidateWeights:
// InvalidArgumentError naming the row otherwise). `cancel` (optional, not owned) is polled once
// per Newton iteration: CancelledError once it is set.
absl::StatusOr<LogisticRegression> FitLogisticRegression(const data::Dataset& data,
                                                         const LogRegOptions& options,
                                                         std::span<const double> weights = {},
                                                         const util::CancelToken* cancel = nullptr);

}  // namespace xrl::students

#endif  // XRL_CORE_STUDENTS_LOGISTIC_REGRESSION_H_
