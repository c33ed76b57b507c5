#include "core/util/quote.h"

#include <gtest/gtest.h>

#include <string>

namespace xrl::util {
namespace {

TEST(Quote, QuotesShortText) {
  EXPECT_EQ(Quote("tanh"), "'tanh'");
  EXPECT_EQ(Quote(""), "''");
  EXPECT_EQ(Quote(std::string("a\nb\0c\xff", 6)), "'a\\x0ab\\x00c\\xff'");
}

TEST(Quote, CutsLongTextAndSaysItsSize) {
  const std::string big(4 << 20, 'r');
  const std::string q = Quote(big);
  EXPECT_EQ(q, "'" + std::string(64, 'r') + "'... (4194304 bytes)");
  EXPECT_EQ(Quote("abcdef", 3), "'abc'... (6 bytes)");
  EXPECT_EQ(Quote("abc", 3), "'abc'");
}

TEST(Truncate, KeepsShortMessagesAndCutsLongOnes) {
  EXPECT_EQ(Truncate("short", 5), "short");
  EXPECT_EQ(Truncate("longer", 4), "long ... (message of 6 bytes truncated)");
}

}  // namespace
}  // namespace xrl::util
