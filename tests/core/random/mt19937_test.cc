#include "core/random/mt19937.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/testdata_path.h"

namespace xrl::random {
namespace {

nlohmann::json LoadVectors() {
  std::ifstream in(xrl::testing::TestDataPath("golden/sklearn_rng_vectors.json"));
  EXPECT_TRUE(in.good());
  return nlohmann::json::parse(in);
}

// Raw outputs of numpy 1.24.2's RandomState(seed) (golden/make_sklearn_rng_vectors.py).
TEST(LegacyMt19937Test, RawOutputsMatchNumpyRandomState) {
  const nlohmann::json vectors = LoadVectors();
  ASSERT_GE(vectors["mt19937"].size(), 8u);
  for (const nlohmann::json& c : vectors["mt19937"]) {
    const uint32_t seed = c["seed"].get<uint32_t>();
    SCOPED_TRACE(seed);
    LegacyMt19937 rng(seed);
    for (uint32_t expected : c["next_uint32"].get<std::vector<uint32_t>>()) {
      EXPECT_EQ(rng.NextUint32(), expected);
    }
  }
}

// The reference implementation's published first output for its default seed 5489.
TEST(LegacyMt19937Test, DefaultSeedGivesTheReferenceFirstOutput) {
  LegacyMt19937 rng(5489);
  EXPECT_EQ(rng.NextUint32(), 3499211612u);
}

// RandomState.randint(low, high) draws in turn from one generator: spans of one value consume
// nothing, masked rejection over 32 and 64 bits, negative lows.
TEST(LegacyMt19937Test, RandIntMatchesNumpyRandomStateRandint) {
  const nlohmann::json vectors = LoadVectors();
  for (const nlohmann::json& c : vectors["mt19937"]) {
    const uint32_t seed = c["seed"].get<uint32_t>();
    SCOPED_TRACE(seed);
    LegacyMt19937 rng(seed);
    ASSERT_GE(c["randint"].size(), 30u);
    for (const nlohmann::json& d : c["randint"]) {
      const int64_t low = d[0].get<int64_t>();
      const int64_t high = d[1].get<int64_t>();
      SCOPED_TRACE(::testing::Message() << "randint(" << low << ", " << high << ")");
      EXPECT_EQ(rng.RandInt(low, high), d[2].get<int64_t>());
    }
  }
}

TEST(LegacyMt19937Test, SameSeedSameStreamDifferentSeedDiffers) {
  LegacyMt19937 a(7), b(7), c(8);
  EXPECT_EQ(a, b);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.NextUint64(), b.NextUint64());
  EXPECT_NE(LegacyMt19937(7).NextUint32(), c.NextUint32());
}

}  // namespace
}  // namespace xrl::random
