#include "core/nn/adam.h"

#include <cmath>

namespace xrl::nn {

Adam::Adam(int num_params, AdamConfig config)
    : config_(config),
      m_(Eigen::VectorXf::Zero(num_params)),
      v_(Eigen::VectorXf::Zero(num_params)) {}

bool Adam::Restore(int steps, Eigen::VectorXf m, Eigen::VectorXf v) {
  if (steps < 0 || m.size() != m_.size() || v.size() != v_.size()) return false;
  steps_ = steps;
  m_ = std::move(m);
  v_ = std::move(v);
  return true;
}

void Adam::Step(Eigen::VectorXf& params, const Eigen::VectorXf& grad, double lr) {
  ++steps_;
  const float b1 = static_cast<float>(config_.beta1);
  const float b2 = static_cast<float>(config_.beta2);
  m_ = b1 * m_ + (1.0f - b1) * grad;
  v_ = b2 * v_ + (1.0f - b2) * grad.cwiseProduct(grad);
  const double bias1 = 1.0 - std::pow(config_.beta1, steps_);
  const double bias2 = 1.0 - std::pow(config_.beta2, steps_);
  const float step_size = static_cast<float>(lr / bias1);
  const float inv_sqrt_bias2 = static_cast<float>(1.0 / std::sqrt(bias2));
  const float eps = static_cast<float>(config_.epsilon);
  params.array() -= step_size * m_.array() / (v_.array().sqrt() * inv_sqrt_bias2 + eps);
}

double ClipGradNorm(std::initializer_list<Eigen::VectorXf*> grads, double max_norm) {
  double sq = 0.0;
  for (const Eigen::VectorXf* g : grads) sq += static_cast<double>(g->squaredNorm());
  const double norm = std::sqrt(sq);
  const double coef = max_norm / (norm + 1e-6);
  if (coef < 1.0) {
    for (Eigen::VectorXf* g : grads) *g *= static_cast<float>(coef);
  }
  return norm;
}

}  // namespace xrl::nn
