// numpy's legacy generator, numpy.random.RandomState: MT19937 seeded from one 32-bit integer and
// its bounded integer draws (RandomState.randint), bit for bit as numpy 1.24. scikit-learn turns
// an integer `random_state` into such a generator (check_random_state) and draws its trees'
// seeds from it. Not thread-safe: one generator per user.
#ifndef XRL_CORE_RANDOM_MT19937_H_
#define XRL_CORE_RANDOM_MT19937_H_

#include <cstdint>
#include <random>

namespace xrl::random {

class LegacyMt19937 {
 public:
  // Same stream as numpy.random.RandomState(seed) (MT19937's init_genrand seeding, which is also
  // std::mt19937's). numpy accepts the seeds 0..2^32-1, exactly this type's range.
  explicit LegacyMt19937(uint32_t seed);

  // The next 32-bit output (MT19937's genrand_int32).
  uint32_t NextUint32();
  // numpy's 64-bit output for MT19937: the first of two 32-bit outputs is the high word.
  uint64_t NextUint64();

  // RandomState.randint(low, high) with its default dtype (int64): uniform on [low, high), by
  // numpy's legacy masked rejection (draw, keep the bits below the smallest all-ones mask that
  // covers high - 1 - low, retry while above it), from 32-bit outputs when that span fits in 32
  // bits and from 64-bit ones otherwise; no output is consumed when the span is one value.
  // Precondition: low < high.
  int64_t RandInt(int64_t low, int64_t high);

  bool operator==(const LegacyMt19937& other) const = default;

 private:
  std::mt19937 engine_;
};

}  // namespace xrl::random

#endif  // XRL_CORE_RANDOM_MT19937_H_
