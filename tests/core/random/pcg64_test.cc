#include "core/random/pcg64.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/random/seed_sequence.h"
#include "tests/testdata_path.h"

namespace xrl::random {
namespace {

nlohmann::json LoadVectors() {
  std::ifstream in(xrl::testing::TestDataPath("golden/pcg64_vectors.json"));
  EXPECT_TRUE(in.good());
  return nlohmann::json::parse(in);
}

// numpy 1.24.2's outputs for each seed: SeedSequence words, raw 64-bit outputs, doubles and
// CartPole's uniform(-0.05, 0.05, 4) reset draw.
TEST(Pcg64Test, MatchesNumpyVectors) {
  const nlohmann::json vectors = LoadVectors();
  ASSERT_GE(vectors["cases"].size(), 8u);
  for (const nlohmann::json& c : vectors["cases"]) {
    const uint64_t seed = c["seed"].get<uint64_t>();
    SCOPED_TRACE(seed);
    EXPECT_EQ(SeedSequence(seed).GenerateState32(4),
              c["seed_sequence_state_u32"].get<std::vector<uint32_t>>());
    Pcg64 raw(seed);
    for (uint64_t expected : c["next_uint64"].get<std::vector<uint64_t>>()) {
      EXPECT_EQ(raw.NextUint64(), expected);
    }
    Pcg64 doubles(seed);
    for (double expected : c["random_double"].get<std::vector<double>>()) {
      EXPECT_EQ(doubles.NextDouble(), expected);
    }
    Pcg64 uniform(seed);
    for (double expected : c["uniform_-0.05_0.05_x4"].get<std::vector<double>>()) {
      EXPECT_EQ(uniform.Uniform(-0.05, 0.05), expected);
    }
  }
}

TEST(Pcg64Test, DifferentSeedsGiveDifferentStreams) {
  Pcg64 a(7), b(8);
  EXPECT_NE(a.NextUint64(), b.NextUint64());
}

TEST(Pcg64Test, DoublesAreInUnitInterval) {
  Pcg64 rng(3);
  for (int i = 0; i < 10000; ++i) {
    const double u = rng.NextDouble();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
}

}  // namespace
}  // namespace xrl::random
