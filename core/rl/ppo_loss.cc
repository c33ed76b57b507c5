#include "core/rl/ppo_loss.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "core/rl/categorical.h"

namespace xrl::rl {

template <typename T>
void PolicyLoss(const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>>& logits,
                std::span<const int> actions, std::span<const T> old_log_probs,
                std::span<const T> advantages, const PpoLossCoefficients& coef,
                PpoLossResult<T>* out) {
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  const int n = static_cast<int>(logits.cols());
  const int num_actions = static_cast<int>(logits.rows());
  assert(static_cast<int>(actions.size()) == n);
  const Matrix log_p = LogSoftmax<T>(logits);
  const Matrix p = log_p.array().exp().matrix();
  out->d_logits = Matrix::Zero(num_actions, n);
  const double inv_n = 1.0 / n;
  ClippedSurrogate surrogate;
  double entropy_sum = 0;
  for (int i = 0; i < n; ++i) {
    const int a = actions[i];
    const double log_ratio = static_cast<double>(log_p(a, i)) - old_log_probs[i];
    const double d_logp = surrogate.Add(log_ratio, advantages[i], coef.clip_range, inv_n);
    double entropy = 0.0;
    for (int j = 0; j < num_actions; ++j) entropy -= static_cast<double>(p(j, i)) * log_p(j, i);
    entropy_sum += entropy;
    for (int j = 0; j < num_actions; ++j) {
      const double pj = p(j, i);
      // dlogp_a/dz_j = [j == a] - p_j;  dH/dz_j = -p_j (log p_j + H).
      double g = d_logp * ((j == a ? 1.0 : 0.0) - pj);
      g += coef.ent_coef * inv_n * pj * (static_cast<double>(log_p(j, i)) + entropy);
      out->d_logits(j, i) = static_cast<T>(g);
    }
  }
  surrogate.Finish(inv_n, out);
  out->entropy = entropy_sum * inv_n;
}

template <typename T>
void ValueLoss(const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>>& values,
               std::span<const T> returns, const PpoLossCoefficients& coef, PpoLossResult<T>* out) {
  const int n = static_cast<int>(values.cols());
  const double inv_n = 1.0 / n;
  out->d_values = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>::Zero(1, n);
  double value_sum = 0;
  for (int i = 0; i < n; ++i) {
    const double err = static_cast<double>(values(0, i)) - returns[i];
    value_sum += err * err;
    out->d_values(0, i) = static_cast<T>(coef.vf_coef * 2.0 * err * inv_n);
  }
  out->value_loss = value_sum * inv_n;
}

template <typename T>
PpoLossResult<T> PpoLoss(
    const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>>& logits,
    const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>>& values,
    std::span<const int> actions, std::span<const T> old_log_probs, std::span<const T> advantages,
    std::span<const T> returns, const PpoLossCoefficients& coef) {
  assert(values.cols() == logits.cols());
  PpoLossResult<T> out;
  PolicyLoss<T>(logits, actions, old_log_probs, advantages, coef, &out);
  ValueLoss<T>(values, returns, coef, &out);
  out.total = out.policy_loss + coef.vf_coef * out.value_loss - coef.ent_coef * out.entropy;
  return out;
}

template void PolicyLoss<float>(const Eigen::Ref<const Eigen::MatrixXf>&, std::span<const int>,
                                std::span<const float>, std::span<const float>,
                                const PpoLossCoefficients&, PpoLossResult<float>*);
template void ValueLoss<float>(const Eigen::Ref<const Eigen::MatrixXf>&, std::span<const float>,
                               const PpoLossCoefficients&, PpoLossResult<float>*);
template PpoLossResult<float> PpoLoss<float>(const Eigen::Ref<const Eigen::MatrixXf>&,
                                             const Eigen::Ref<const Eigen::MatrixXf>&,
                                             std::span<const int>, std::span<const float>,
                                             std::span<const float>, std::span<const float>,
                                             const PpoLossCoefficients&);
template PpoLossResult<double> PpoLoss<double>(const Eigen::Ref<const Eigen::MatrixXd>&,
                                               const Eigen::Ref<const Eigen::MatrixXd>&,
                                               std::span<const int>, std::span<const double>,
                                               std::span<const double>, std::span<const double>,
                                               const PpoLossCoefficients&);

}  // namespace xrl::rl
