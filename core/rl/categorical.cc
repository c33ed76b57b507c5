#include "core/rl/categorical.h"

#include <cmath>
#include <vector>

namespace xrl::rl {

template <typename T>
Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> LogSoftmax(
    const Eigen::Ref<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>>& logits) {
  using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
  using Row = Eigen::Matrix<T, 1, Eigen::Dynamic>;
  const Row max = logits.colwise().maxCoeff();
  Matrix shifted = logits.rowwise() - max;
  const Row log_sum = shifted.array().exp().colwise().sum().log().matrix();
  shifted.rowwise() -= log_sum;
  return shifted;
}

template Eigen::MatrixXf LogSoftmax<float>(const Eigen::Ref<const Eigen::MatrixXf>&);
template Eigen::MatrixXd LogSoftmax<double>(const Eigen::Ref<const Eigen::MatrixXd>&);

int ArgMax(std::span<const float> logits) {
  int best = 0;
  for (int a = 1; a < static_cast<int>(logits.size()); ++a) {
    if (logits[a] > logits[best]) best = a;
  }
  return best;
}

int SampleFromLogits(std::span<const float> logits, random::Pcg64& rng) {
  const int n = static_cast<int>(logits.size());
  double max = logits[0];
  for (float z : logits) max = std::max(max, static_cast<double>(z));
  double total = 0.0;
  double cumulative[16];
  std::vector<double> heap;
  double* c = cumulative;
  if (n > 16) {
    heap.resize(n);
    c = heap.data();
  }
  for (int a = 0; a < n; ++a) {
    total += std::exp(static_cast<double>(logits[a]) - max);
    c[a] = total;
  }
  const double u = rng.NextDouble() * total;
  for (int a = 0; a < n; ++a) {
    if (u < c[a]) return a;
  }
  return n - 1;
}

}  // namespace xrl::rl
