#include "core/random/sklearn_rand_r.h"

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

// scikit-learn 1.2.1's sklearn.utils._random._our_rand_r_py: one step from each state, 0 included
// (it is replaced by 1).
TEST(SklearnRandRTest, OneStepMatchesScikitLearn) {
  const nlohmann::json vectors = LoadVectors();
  ASSERT_GE(vectors["our_rand_r"].size(), 8u);
  for (const nlohmann::json& c : vectors["our_rand_r"]) {
    SklearnRandR rng(c[0].get<uint32_t>());
    EXPECT_EQ(rng.Next(), c[1].get<uint32_t>()) << c[0];
  }
}

// The splitter's seed is RandomState(random_state).randint(0, RAND_R_MAX).
TEST(SklearnRandRTest, SplitterSeedIsNumpysFirstRandint) {
  const nlohmann::json vectors = LoadVectors();
  for (const nlohmann::json& c : vectors["mt19937"]) {
    EXPECT_EQ(SklearnRandR::ForRandomState(c["seed"].get<uint32_t>()).state(),
              c["splitter_seed"].get<uint32_t>())
        << c["seed"];
  }
}

// The xorshift written out by hand for a few steps: x ^= x << 13; x ^= x >> 17; x ^= x << 5.
TEST(SklearnRandRTest, StepsAreTheXorshiftAndOutputsDropTheTopBit) {
  uint32_t x = 0x80000001u;
  SklearnRandR rng(x);
  for (int i = 0; i < 50; ++i) {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    ASSERT_EQ(rng.Next(), x & 0x7FFFFFFFu);
    ASSERT_EQ(rng.state(), x);
  }
}

TEST(SklearnRandRTest, RandIntIsLowPlusOutputModuloSpan) {
  SklearnRandR a(12345), b(12345);
  for (int i = 0; i < 100; ++i) {
    const int64_t low = i % 7;
    const int64_t high = low + 1 + i % 11;
    const int64_t v = a.RandInt(low, high);
    EXPECT_EQ(v, low + static_cast<int64_t>(b.Next()) % (high - low));
    EXPECT_GE(v, low);
    EXPECT_LT(v, high);
  }
}

}  // namespace
}  // namespace xrl::random
