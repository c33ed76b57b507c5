// numpy's PCG64 bit generator (PCG XSL-RR 128/64) and the Generator draws Gymnasium's resets use.
// Seeded from a SeedSequence exactly as numpy.random.PCG64(SeedSequence(seed)), so a seed gives
// numpy's stream bit for bit. Not thread-safe: one generator per environment.
#ifndef XRL_CORE_RANDOM_PCG64_H_
#define XRL_CORE_RANDOM_PCG64_H_

#include <array>
#include <cstdint>
#include <optional>

namespace xrl::random {

class Pcg64 {
 public:
  // Same stream as numpy.random.Generator(PCG64(SeedSequence(seed))).
  explicit Pcg64(uint64_t seed);

  // numpy's bit_generator.random_raw(): the next 64-bit output.
  uint64_t NextUint64();

  // numpy's Generator.random(): (next >> 11) * 2^-53, uniform on [0, 1).
  double NextDouble();

  // numpy's Generator.uniform(low, high): low + (high - low) * NextDouble(), rounded in that order.
  double Uniform(double low, double high);

  bool operator==(const Pcg64& other) const = default;

  // The generator's whole state as four words (state high, state low, increment high, increment
  // low), for checkpoints; FromRawState rebuilds the same generator, or nullopt when the
  // increment is even (no PCG64 has one).
  std::array<uint64_t, 4> RawState() const;
  static std::optional<Pcg64> FromRawState(const std::array<uint64_t, 4>& raw);

 private:
  __extension__ using Uint128 = unsigned __int128;
  void Step();

  Uint128 state_ = 0;
  Uint128 increment_ = 0;
};

}  // namespace xrl::random

#endif  // XRL_CORE_RANDOM_PCG64_H_
