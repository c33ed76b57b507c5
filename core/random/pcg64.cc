#include "core/random/pcg64.h"

#include <vector>

#include "core/random/seed_sequence.h"

namespace xrl::random {
namespace {

__extension__ using Uint128 = unsigned __int128;

// PCG_DEFAULT_MULTIPLIER_128 from numpy's pcg64.h.
constexpr Uint128 kMultiplier =
    (static_cast<Uint128>(2549297995355413924ULL) << 64) | 4865540595714422341ULL;

}  // namespace

Pcg64::Pcg64(uint64_t seed) {
  // numpy: val = seed_seq.generate_state(4, uint64); state = val[0]:val[1], inc = val[2]:val[3]
  // (high word first), then pcg_setseq_128_srandom_r.
  const std::vector<uint64_t> val = SeedSequence(seed).GenerateState64(4);
  const Uint128 init_state = (static_cast<Uint128>(val[0]) << 64) | val[1];
  const Uint128 init_seq = (static_cast<Uint128>(val[2]) << 64) | val[3];
  state_ = 0;
  increment_ = (init_seq << 1) | 1u;
  Step();
  state_ += init_state;
  Step();
}

std::array<uint64_t, 4> Pcg64::RawState() const {
  return {static_cast<uint64_t>(state_ >> 64), static_cast<uint64_t>(state_),
          static_cast<uint64_t>(increment_ >> 64), static_cast<uint64_t>(increment_)};
}

std::optional<Pcg64> Pcg64::FromRawState(const std::array<uint64_t, 4>& raw) {
  if ((raw[3] & 1u) == 0) return std::nullopt;
  Pcg64 g(0);
  g.state_ = (static_cast<Uint128>(raw[0]) << 64) | raw[1];
  g.increment_ = (static_cast<Uint128>(raw[2]) << 64) | raw[3];
  return g;
}

void Pcg64::Step() { state_ = state_ * kMultiplier + increment_; }

uint64_t Pcg64::NextUint64() {
  Step();
  const uint64_t xored = static_cast<uint64_t>(state_ >> 64) ^ static_cast<uint64_t>(state_);
  const unsigned rot = static_cast<unsigned>(state_ >> 122);
  return (xored >> rot) | (xored << ((64u - rot) & 63u));
}

double Pcg64::NextDouble() {
  return static_cast<double>(NextUint64() >> 11) * (1.0 / 9007199254740992.0);
}

double Pcg64::Uniform(double low, double high) { return low + (high - low) * NextDouble(); }

}  // namespace xrl::random
