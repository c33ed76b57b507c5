#include "client/tune_flags.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace xrl::client {
namespace {

// Parses `--exhaustive-grid <value>`; empty if CLI11 accepted it, else the error's message.
std::string ParseGrid(const std::string& value, int32_t* grid) {
  CLI::App app;
  AddExhaustiveGridFlag(&app, grid);
  std::vector<std::string> args = {value, "--exhaustive-grid"};  // CLI11 takes them reversed
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return std::string(e.what()).empty() ? "refused" : e.what();
  }
  return "";
}

TEST(ExhaustiveGridFlagTest, AcceptsOffAndFourToSixtyFour) {
  for (int32_t value : {0, 4, 8, 63, 64}) {
    int32_t grid = -1;
    EXPECT_EQ(ParseGrid(std::to_string(value), &grid), "") << value;
    EXPECT_EQ(grid, value);
  }
}

TEST(ExhaustiveGridFlagTest, RefusesOtherValuesNamingTheFlagAndTheRange) {
  for (const std::string bad : {"1", "3", "65", "-1", "1000"}) {
    int32_t grid = 8;
    const std::string error = ParseGrid(bad, &grid);
    EXPECT_NE(error.find("--exhaustive-grid"), std::string::npos) << bad << ": " << error;
    EXPECT_NE(error.find("0 (off) or 4..64"), std::string::npos) << bad << ": " << error;
  }
  // Not an integer (or past int32): CLI11's own conversion error.
  for (const std::string bad : {"eight", "8.5", "99999999999"}) {
    int32_t grid = 8;
    EXPECT_NE(ParseGrid(bad, &grid), "") << bad;
  }
}

TEST(ExhaustiveGridFlagTest, HelpQuotesTheRangeAndTheDefault) {
  CLI::App app;
  int32_t grid = 0;
  AddExhaustiveGridFlag(&app, &grid);
  EXPECT_NE(app.help().find("0 (off) or 4..64 (default 8)"), std::string::npos) << app.help();
}

}  // namespace
}  // namespace xrl::client
