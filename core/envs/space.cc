#include "core/envs/space.h"

namespace xrl::envs {

bool BoxSpace::Contains(std::span<const float> x) const {
  if (static_cast<int>(x.size()) != dim()) return false;
  for (int i = 0; i < dim(); ++i) {
    // Written so that NaN fails both comparisons.
    if (!(x[i] >= low[i] && x[i] <= high[i])) return false;
  }
  return true;
}

}  // namespace xrl::envs
