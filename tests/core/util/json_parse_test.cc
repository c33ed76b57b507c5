#include "core/util/json_parse.h"

#include <gtest/gtest.h>

#include <string>

namespace xrl::util {
namespace {

std::string Nested(int depth) { return std::string(depth, '[') + std::string(depth, ']'); }

TEST(ParseJson, ParsesADocument) {
  absl::StatusOr<nlohmann::json> j = ParseJson(R"({"a": [1, 2.5, "x"], "b": {"c": null}})", "f");
  ASSERT_TRUE(j.ok()) << j.status();
  EXPECT_EQ((*j)["a"][1], 2.5);
  EXPECT_TRUE((*j)["b"]["c"].is_null());
}

TEST(ParseJson, DepthLimitIsInclusive) {
  EXPECT_TRUE(ParseJson(Nested(64), "f").ok());
  absl::StatusOr<nlohmann::json> deep = ParseJson(Nested(65), "f.json");
  ASSERT_FALSE(deep.ok());
  EXPECT_EQ(deep.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(deep.status().message(), "f.json: JSON nested deeper than 64 levels (at byte 64)");
  EXPECT_TRUE(ParseJson(Nested(3), "f", {.max_depth = 3}).ok());
  EXPECT_FALSE(ParseJson(Nested(4), "f", {.max_depth = 3}).ok());
}

TEST(ParseJson, RefusesAMillionLevelsWithoutRecursing) {
  absl::StatusOr<nlohmann::json> deep = ParseJson("{\"a\":" + Nested(1000000) + "}", "req");
  ASSERT_FALSE(deep.ok());
  EXPECT_NE(deep.status().message().find("nested deeper than 64"), std::string::npos);
}

TEST(ParseJson, BracketsInStringsDoNotCount) {
  const std::string text = "[\"" + std::string(100, '[') + "\\\"" + std::string(100, '{') + "\"]";
  absl::StatusOr<nlohmann::json> j = ParseJson(text, "f", {.max_depth = 1});
  ASSERT_TRUE(j.ok()) << j.status();
  EXPECT_EQ((*j)[0].get<std::string>().size(), 201u);
}

TEST(ParseJson, SizeLimit) {
  absl::StatusOr<nlohmann::json> big = ParseJson("[1, 2, 3]", "upload", {.max_bytes = 8});
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.status().message(), "upload: JSON text of 9 bytes exceeds the limit of 8 bytes");
  EXPECT_TRUE(ParseJson("[1, 2, 3]", "upload", {.max_bytes = 9}).ok());
}

TEST(ParseJson, SyntaxErrorNamesTheSourceAndIsBounded) {
  for (const std::string& bad : {std::string("{not json"), std::string(""), std::string("[1,]"),
                                 "\"" + std::string(100000, 'x'), std::string("[1] [2]")}) {
    absl::StatusOr<nlohmann::json> j = ParseJson(bad, "line 3");
    ASSERT_FALSE(j.ok()) << bad.substr(0, 20);
    EXPECT_EQ(j.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(j.status().message().substr(0, 18), "line 3: not JSON: ");
    EXPECT_LE(j.status().message().size(), 230u);
  }
}

}  // namespace
}  // namespace xrl::util
