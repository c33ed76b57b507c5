// ParseRulesRequest: the formats GetRules names and the c_name rules, without a server. (What each
// job offers in each format is tested through the RPC in artifact_service_test.cc.)
#include "server/rules_export.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace xrl::server {
namespace {

using ::testing::HasSubstr;

TEST(RulesExportTest, EveryFormatParsesAndEmptyMeansJson) {
  const std::vector<std::pair<std::string, RulesFormat>> formats = {{"json", RulesFormat::kJson},
                                                                    {"text", RulesFormat::kText},
                                                                    {"dot", RulesFormat::kDot},
                                                                    {"onnx", RulesFormat::kOnnx},
                                                                    {"c", RulesFormat::kC}};
  for (const auto& [name, format] : formats) {
    const absl::StatusOr<RulesRequest> r = ParseRulesRequest("j0123456789abcdef", name, "");
    ASSERT_TRUE(r.ok()) << name << ": " << r.status();
    EXPECT_EQ(r->format, format) << name;
    EXPECT_EQ(r->format_name, name);
    EXPECT_EQ(r->id, "j0123456789abcdef");
  }
  const absl::StatusOr<RulesRequest> empty = ParseRulesRequest("j0123456789abcdef", "", "");
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->format, RulesFormat::kJson);
  EXPECT_EQ(empty->format_name, "json");
}

TEST(RulesExportTest, AnUnknownFormatIsRefusedListingTheKnownOnes) {
  const absl::StatusOr<RulesRequest> r = ParseRulesRequest("j0123456789abcdef", "JSON", "");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(r.status().message(), HasSubstr("format: 'JSON' is not one of: json, text, dot"));
}

TEST(RulesExportTest, CNameIsForFormatCOnlyAndMustBeAnIdentifierSuffix) {
  const absl::StatusOr<RulesRequest> ok = ParseRulesRequest("j0123456789abcdef", "c", "my_policy");
  ASSERT_TRUE(ok.ok()) << ok.status();
  EXPECT_EQ(ok->c_name, "my_policy");
  const absl::StatusOr<RulesRequest> other =
      ParseRulesRequest("j0123456789abcdef", "onnx", "my_policy");
  EXPECT_EQ(other.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(other.status().message(), HasSubstr("c_name: only for format 'c', not 'onnx'"));
  for (const std::string& bad :
       {std::string("has-dash"), std::string("spa ce"), std::string(65, 'a')}) {
    const absl::StatusOr<RulesRequest> r = ParseRulesRequest("j0123456789abcdef", "c", bad);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_THAT(r.status().message(), HasSubstr("c_name")) << bad;
  }
}

}  // namespace
}  // namespace xrl::server
