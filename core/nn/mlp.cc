#include "core/nn/mlp.h"

#include <cassert>
#include <cmath>

namespace xrl::nn {
namespace {

// Standard normal draws by Box-Muller from the project's generator (deterministic per seed).
double NextGaussian(random::Pcg64& rng) {
  double u1 = rng.NextDouble();
  while (u1 <= 0.0) u1 = rng.NextDouble();
  const double u2 = rng.NextDouble();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.141592653589793 * u2);
}

// A rows x cols matrix with orthonormal rows or columns (whichever are fewer), as
// torch.nn.init.orthogonal_: QR of a Gaussian matrix with the signs of R's diagonal folded in.
Eigen::MatrixXd Orthogonal(int rows, int cols, random::Pcg64& rng) {
  const bool transpose = rows < cols;
  const int r = transpose ? cols : rows;
  const int c = transpose ? rows : cols;
  Eigen::MatrixXd g(r, c);
  for (int j = 0; j < c; ++j) {
    for (int i = 0; i < r; ++i) g(i, j) = NextGaussian(rng);
  }
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(r, c);
  const Eigen::MatrixXd upper = qr.matrixQR().topRows(c).template triangularView<Eigen::Upper>();
  for (int j = 0; j < c; ++j) {
    if (upper(j, j) < 0) q.col(j) *= -1.0;
  }
  if (transpose) return q.transpose();
  return q;
}

}  // namespace

template <typename T>
BasicMlp<T>::BasicMlp(int input_dim, std::vector<int> hidden, int output_dim, Activation activation)
    : activation_(activation) {
  sizes_.push_back(input_dim);
  for (int h : hidden) sizes_.push_back(h);
  sizes_.push_back(output_dim);
  int total = 0;
  for (size_t l = 0; l + 1 < sizes_.size(); ++l) {
    offsets_.push_back(total);
    total += sizes_[l + 1] * sizes_[l] + sizes_[l + 1];
  }
  params_ = Vector::Zero(total);
}

template <typename T>
Eigen::Map<const typename BasicMlp<T>::Matrix> BasicMlp<T>::W(int l) const {
  return {params_.data() + WeightOffset(l), sizes_[l + 1], sizes_[l]};
}

template <typename T>
Eigen::Map<const typename BasicMlp<T>::Vector> BasicMlp<T>::b(int l) const {
  return {params_.data() + BiasOffset(l), sizes_[l + 1]};
}

template <typename T>
void BasicMlp<T>::InitOrthogonal(random::Pcg64& rng, double hidden_gain, double output_gain) {
  const int layers = static_cast<int>(sizes_.size()) - 1;
  for (int l = 0; l < layers; ++l) {
    const double gain = l + 1 == layers ? output_gain : hidden_gain;
    const Eigen::MatrixXd w = gain * Orthogonal(sizes_[l + 1], sizes_[l], rng);
    Eigen::Map<Matrix>(params_.data() + WeightOffset(l), sizes_[l + 1], sizes_[l]) = w.cast<T>();
    Eigen::Map<Vector>(params_.data() + BiasOffset(l), sizes_[l + 1]).setZero();
  }
}

template <typename T>
void BasicMlp<T>::InitUniformFanIn(random::Pcg64& rng) {
  const int layers = static_cast<int>(sizes_.size()) - 1;
  for (int l = 0; l < layers; ++l) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(sizes_[l]));
    const int count = sizes_[l + 1] * sizes_[l] + sizes_[l + 1];  // weights, then biases
    for (int i = 0; i < count; ++i) {
      params_[WeightOffset(l) + i] = static_cast<T>(rng.Uniform(-bound, bound));
    }
  }
}

template <typename T>
void BasicMlp<T>::Forward(const Eigen::Ref<const Matrix>& x, Matrix* out,
                          MlpCache<T>* cache) const {
  assert(x.rows() == input_dim());
  const int layers = static_cast<int>(sizes_.size()) - 1;
  // Layer l reads `inputs[l]` and writes the next layer's input (or *out); with a cache the
  // activations stay there for Backward, without one two buffers alternate.
  Matrix local[2];
  if (cache != nullptr) {
    cache->inputs.resize(layers);
    cache->inputs[0] = x;
  } else {
    local[0] = x;
  }
  for (int l = 0; l < layers; ++l) {
    const Matrix& in = cache != nullptr ? cache->inputs[l] : local[l % 2];
    Matrix& z =
        l + 1 == layers ? *out : (cache != nullptr ? cache->inputs[l + 1] : local[(l + 1) % 2]);
    z.noalias() = W(l) * in;
    z.colwise() += b(l);
    if (l + 1 < layers) {
      if (activation_ == Activation::kTanh) {
        z.array() = z.array().tanh();
      } else {
        z.array() = z.array().max(T(0));
      }
    }
  }
}

template <typename T>
void BasicMlp<T>::Backward(MlpCache<T>& cache, const Eigen::Ref<const Matrix>& d_out,
                           Vector* grad) const {
  const int layers = static_cast<int>(sizes_.size()) - 1;
  assert(static_cast<int>(cache.inputs.size()) == layers);
  assert(grad->size() == params_.size());
  Matrix& delta = cache.delta;  // dLoss / d(pre-activation output of layer l)
  Matrix& d_input = cache.d_input;
  delta = d_out;
  for (int l = layers - 1; l >= 0; --l) {
    const Matrix& input = cache.inputs[l];
    Eigen::Map<Matrix>(grad->data() + WeightOffset(l), sizes_[l + 1], sizes_[l]).noalias() +=
        delta * input.transpose();
    Eigen::Map<Vector>(grad->data() + BiasOffset(l), sizes_[l + 1]) += delta.rowwise().sum();
    if (l == 0) break;
    d_input.noalias() = W(l).transpose() * delta;
    // `input` is the activation of layer l-1's output.
    // (Plain assignment: delta takes the previous layer's shape.)
    if (activation_ == Activation::kTanh) {
      delta = (d_input.array() * (T(1) - input.array().square())).matrix();
    } else {
      delta = (d_input.array() * (input.array() > T(0)).template cast<T>()).matrix();
    }
  }
}

template class BasicMlp<float>;
template class BasicMlp<double>;

}  // namespace xrl::nn
