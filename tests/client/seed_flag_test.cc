#include "client/seed_flag.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace xrl::client {
namespace {

// Parses `--seed <value>`; true if CLI11 accepted it.
bool ParseSeed(const std::string& value, uint64_t* seed) {
  CLI::App app;
  AddSeedFlag(&app, seed, "Seed");
  std::vector<std::string> args = {value, "--seed"};  // CLI11 takes them reversed
  try {
    app.parse(args);
  } catch (const CLI::ParseError&) {
    return false;
  }
  return true;
}

TEST(SeedFlagTest, AcceptsEveryUint64) {
  uint64_t seed = 1;
  ASSERT_TRUE(ParseSeed("0", &seed));
  EXPECT_EQ(seed, 0u);
  ASSERT_TRUE(ParseSeed("18446744073709551615", &seed));
  EXPECT_EQ(seed, 18446744073709551615u);
}

TEST(SeedFlagTest, RefusesSignsOverflowAndNonDigits) {
  for (const std::string bad :
       {"-1", "+1", "18446744073709551616", "99999999999999999999999", "0x10", "1e3", "", "one"}) {
    uint64_t seed = 7;
    EXPECT_FALSE(ParseSeed(bad, &seed)) << bad;
  }
}

TEST(SeedFlagTest, HelpQuotesTheRange) {
  CLI::App app;
  uint64_t seed = 0;
  AddSeedFlag(&app, &seed, "Teacher seed");
  EXPECT_NE(app.help().find("Teacher seed (0..2^64-1)"), std::string::npos) << app.help();
}

}  // namespace
}  // namespace xrl::client
