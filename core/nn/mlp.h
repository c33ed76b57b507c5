// Multi-layer perceptron on Eigen with batched forward and backward passes.
//
// Precision: the networks used for training are float (Mlp): PPO's mini-batch gradients are noisy
// far beyond float's 1e-7 resolution, and float halves memory traffic and doubles SIMD width (about
// 6x faster than double here). The double instantiation (MlpD) exists for gradient checks.
// Environments stay double regardless.
#ifndef XRL_CORE_NN_MLP_H_
#define XRL_CORE_NN_MLP_H_

#include <Eigen/Dense>
#include <vector>

#include "absl/status/status.h"
#include "core/random/pcg64.h"

namespace xrl::nn {

enum class Activation { kTanh, kRelu };

// Activations of one forward pass, kept for the backward pass. Owned by the caller; reused across
// calls to avoid allocation.
template <typename T>
struct MlpCache {
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  std::vector<Matrix> inputs;  // inputs[l]: the input of layer l (features x batch)
  Matrix delta;                // Backward's scratch, kept to avoid reallocation
  Matrix d_input;
};

// Layers: input -> hidden[0] -> ... -> output, activation after every hidden layer, linear output.
// All parameters live in one flat vector (layer by layer: W column-major, then b), so optimisers,
// gradient clipping and serialisation treat them as one block. Samples are columns.
// Thread-compatible: const methods may run concurrently.
template <typename T>
class BasicMlp {
 public:
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;

  BasicMlp() = default;
  BasicMlp(int input_dim, std::vector<int> hidden, int output_dim,
           Activation activation = Activation::kTanh);

  int input_dim() const { return sizes_.front(); }
  int output_dim() const { return sizes_.back(); }
  // Layer widths including input and output.
  const std::vector<int>& sizes() const { return sizes_; }
  Activation activation() const { return activation_; }
  int num_params() const { return static_cast<int>(params_.size()); }
  Vector& params() { return params_; }
  const Vector& params() const { return params_; }

  // Orthogonal weights (rows or columns orthonormal, times the gain), zero biases:
  // `hidden_gain` for hidden layers, `output_gain` for the last (sqrt(2) and 0.01 / 1.0 in PPO).
  void InitOrthogonal(random::Pcg64& rng, double hidden_gain, double output_gain);
  // PyTorch's default nn.Linear initialisation (what SB3 keeps with ortho_init=False): every
  // weight and bias of a layer with fan-in f uniform on [-1/sqrt(f), 1/sqrt(f)].
  void InitUniformFanIn(random::Pcg64& rng);

  // x: input_dim x n. Writes output_dim x n to *out. If `cache` is non-null, keeps what Backward
  // needs.
  void Forward(const Eigen::Ref<const Matrix>& x, Matrix* out, MlpCache<T>* cache = nullptr) const;

  // Given dLoss/dOutput (output_dim x n) for the inputs cached by Forward, adds dLoss/dParams to
  // *grad (num_params entries, same layout as params()). Uses the cache's scratch matrices.
  void Backward(MlpCache<T>& cache, const Eigen::Ref<const Matrix>& d_out, Vector* grad) const;

 private:
  // Offsets of layer l's weights and biases in params_.
  int WeightOffset(int l) const { return offsets_[l]; }
  int BiasOffset(int l) const { return offsets_[l] + sizes_[l + 1] * sizes_[l]; }
  Eigen::Map<const Matrix> W(int l) const;
  Eigen::Map<const Vector> b(int l) const;

  std::vector<int> sizes_;
  std::vector<int> offsets_;
  Activation activation_ = Activation::kTanh;
  Vector params_;
};

using Mlp = BasicMlp<float>;
using MlpD = BasicMlp<double>;

}  // namespace xrl::nn

#endif  // XRL_CORE_NN_MLP_H_
