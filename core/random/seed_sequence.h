// numpy's SeedSequence (numpy 1.24, numpy/random/bit_generator.pyx), restricted to what
// Gymnasium's seeding uses: a non-negative integer entropy and no spawn key.
#ifndef XRL_CORE_RANDOM_SEED_SEQUENCE_H_
#define XRL_CORE_RANDOM_SEED_SEQUENCE_H_

#include <array>
#include <cstdint>
#include <vector>

namespace xrl::random {

class SeedSequence {
 public:
  // Mixes `seed` (split into little-endian 32-bit words, as numpy does for a Python int) into
  // the 4-word entropy pool.
  explicit SeedSequence(uint64_t seed);

  // The first `n_words` words of numpy's SeedSequence.generate_state(n_words, np.uint32).
  std::vector<uint32_t> GenerateState32(int n_words) const;

  // numpy's generate_state(n_words, np.uint64): pairs of 32-bit words, low word first.
  std::vector<uint64_t> GenerateState64(int n_words) const;

 private:
  std::array<uint32_t, 4> pool_{};
};

}  // namespace xrl::random

#endif  // XRL_CORE_RANDOM_SEED_SEQUENCE_H_
