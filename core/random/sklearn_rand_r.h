// scikit-learn's small generator for tree building (our_rand_r and rand_int in
// sklearn/utils/_random.pxd and sklearn/tree/_utils, version 1.2): a 32-bit xorshift (shifts 13,
// 17, 5) whose outputs are the state modulo 2^31. The splitter of a DecisionTreeClassifier or
// DecisionTreeRegressor owns one, seeded once per fit from its numpy RandomState.
#ifndef XRL_CORE_RANDOM_SKLEARN_RAND_R_H_
#define XRL_CORE_RANDOM_SKLEARN_RAND_R_H_

#include <cstdint>

namespace xrl::random {

class SklearnRandR {
 public:
  // scikit-learn's RAND_R_MAX: outputs are in [0, kRandRMax].
  static constexpr uint32_t kRandRMax = 0x7FFFFFFF;

  // `state` 0 is replaced by 1 at the first draw, as scikit-learn does (xorshift would stay 0).
  explicit SklearnRandR(uint32_t state) : state_(state) {}

  // The splitter's seed for DecisionTree*(random_state=seed): the first
  // numpy.random.RandomState(seed).randint(0, RAND_R_MAX), which is what the splitter draws at
  // the start of every fit.
  static SklearnRandR ForRandomState(uint32_t seed);

  // our_rand_r: advances the state and returns it modulo 2^31.
  uint32_t Next();
  // rand_int(low, high): low + Next() % (high - low). Precondition: low < high.
  int64_t RandInt(int64_t low, int64_t high);

  uint32_t state() const { return state_; }
  bool operator==(const SklearnRandR& other) const = default;

 private:
  uint32_t state_;
};

}  // namespace xrl::random

#endif  // XRL_CORE_RANDOM_SKLEARN_RAND_R_H_
