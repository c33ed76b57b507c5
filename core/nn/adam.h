// Adam over one flat parameter vector (PyTorch's formulation, no weight decay).
#ifndef XRL_CORE_NN_ADAM_H_
#define XRL_CORE_NN_ADAM_H_

#include <Eigen/Dense>

namespace xrl::nn {

struct AdamConfig {
  double beta1 = 0.9;
  double beta2 = 0.999;
  // 1e-5 as in the usual PPO implementations (PyTorch's default is 1e-8).
  double epsilon = 1e-5;
};

class Adam {
 public:
  Adam() = default;
  Adam(int num_params, AdamConfig config);

  // One update of `params` with gradient `grad` and learning rate `lr`.
  void Step(Eigen::VectorXf& params, const Eigen::VectorXf& grad, double lr);

  int steps() const { return steps_; }
  const Eigen::VectorXf& first_moment() const { return m_; }
  const Eigen::VectorXf& second_moment() const { return v_; }
  // Restores a checkpointed state; false (unchanged) when the moments' sizes differ from this
  // optimiser's or steps < 0.
  bool Restore(int steps, Eigen::VectorXf m, Eigen::VectorXf v);

 private:
  AdamConfig config_;
  Eigen::VectorXf m_;
  Eigen::VectorXf v_;
  int steps_ = 0;
};

// Scales every gradient so their joint L2 norm is at most `max_norm`; returns the norm before
// clipping (PyTorch's clip_grad_norm_, with its 1e-6 guard).
double ClipGradNorm(std::initializer_list<Eigen::VectorXf*> grads, double max_norm);

}  // namespace xrl::nn

#endif  // XRL_CORE_NN_ADAM_H_
