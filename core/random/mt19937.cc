#include "core/random/mt19937.h"

#include <cassert>

namespace xrl::random {
namespace {

// The smallest 2^k - 1 that is >= span.
uint64_t Mask(uint64_t span) {
  uint64_t mask = span;
  for (int shift = 1; shift < 64; shift <<= 1) mask |= mask >> shift;
  return mask;
}

}  // namespace

LegacyMt19937::LegacyMt19937(uint32_t seed) : engine_(seed) {}

uint32_t LegacyMt19937::NextUint32() { return static_cast<uint32_t>(engine_()); }

uint64_t LegacyMt19937::NextUint64() {
  const uint64_t high = NextUint32();
  return (high << 32) | NextUint32();
}

int64_t LegacyMt19937::RandInt(int64_t low, int64_t high) {
  assert(low < high);
  // The inclusive span high - 1 - low, computed without signed overflow.
  const uint64_t span = static_cast<uint64_t>(high) - static_cast<uint64_t>(low) - 1u;
  uint64_t draw = 0;
  if (span == 0) {
    draw = 0;
  } else if (span == 0xFFFFFFFFu) {
    draw = NextUint32();  // every 32-bit output is in range
  } else if (span < 0xFFFFFFFFu) {
    const uint64_t mask = Mask(span);
    do {
      draw = NextUint32() & mask;
    } while (draw > span);
  } else if (span == ~uint64_t{0}) {
    draw = NextUint64();
  } else {
    const uint64_t mask = Mask(span);
    do {
      draw = NextUint64() & mask;
    } while (draw > span);
  }
  return static_cast<int64_t>(static_cast<uint64_t>(low) + draw);
}

}  // namespace xrl::random
