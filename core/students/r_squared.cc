#include "core/students/r_squared.h"

#include <cassert>

namespace xrl::students {

double RSquared(std::span<const double> targets, std::span<const double> predictions, int dim) {
  assert(targets.size() == predictions.size() && dim > 0 && targets.size() % dim == 0);
  const size_t n = targets.size() / dim;
  double total = 0.0;
  for (int k = 0; k < dim; ++k) {
    double mean = 0.0;
    for (size_t i = 0; i < n; ++i) mean += targets[i * dim + k];
    mean /= static_cast<double>(n);
    double ss_res = 0.0, ss_tot = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const double y = targets[i * dim + k];
      const double e = y - predictions[i * dim + k];
      ss_res += e * e;
      ss_tot += (y - mean) * (y - mean);
    }
    total += ss_tot > 0.0 ? 1.0 - ss_res / ss_tot : (ss_res == 0.0 ? 1.0 : 0.0);
  }
  return total / dim;
}

}  // namespace xrl::students
