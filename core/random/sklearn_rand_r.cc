#include "core/random/sklearn_rand_r.h"

#include <cassert>

#include "core/random/mt19937.h"

namespace xrl::random {

SklearnRandR SklearnRandR::ForRandomState(uint32_t seed) {
  LegacyMt19937 numpy_state(seed);
  return SklearnRandR(static_cast<uint32_t>(numpy_state.RandInt(0, kRandRMax)));
}

uint32_t SklearnRandR::Next() {
  if (state_ == 0) state_ = 1;
  state_ ^= state_ << 13;
  state_ ^= state_ >> 17;
  state_ ^= state_ << 5;
  return state_ % (kRandRMax + 1u);
}

int64_t SklearnRandR::RandInt(int64_t low, int64_t high) {
  assert(low < high);
  return low + static_cast<int64_t>(Next()) % (high - low);
}

}  // namespace xrl::random
