#include "core/util/json_reader.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

namespace xrl::util {
namespace {

using nlohmann::json;

// The error of reading `key` of `j` as a T (empty if it reads).
template <typename T>
std::string ErrorOf(const json& j, const std::string& key = "x") {
  JsonReader r(j);
  T value{};
  r.Read(key, &value);
  EXPECT_TRUE(r.ok() || r.status().code() == absl::StatusCode::kInvalidArgument);
  return std::string(r.status().message());
}

TEST(JsonReaderTest, ReadsEachType) {
  const json j = json::parse(R"({"b": true, "i": -7, "l": 1099511627776, "u": 18446744073709551615,
      "d": 0.1, "f": 0.1, "s": "tanh", "vi": [1, 2], "vf": [0.5, -1], "vs": ["a"],
      "vvd": [[1, 2.5], []], "di": 3})");
  JsonReader r(j);
  bool b = false;
  int i = 0;
  int64_t l = 0;
  uint64_t u = 0;
  double d = 0.0, di = 0.0;
  float f = 0.0f;
  std::string s;
  std::vector<int> vi;
  std::vector<float> vf;
  std::vector<std::string> vs;
  std::vector<std::vector<double>> vvd;
  r.Read("b", &b);
  r.Read("i", &i);
  r.Read("l", &l);
  r.Read("u", &u);
  r.Read("d", &d);
  r.Read("di", &di);
  r.Read("f", &f);
  r.Read("s", &s);
  r.Read("vi", &vi);
  r.Read("vf", &vf);
  r.Read("vs", &vs);
  r.Read("vvd", &vvd);
  r.RejectUnknownKeys();
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(b);
  EXPECT_EQ(i, -7);
  EXPECT_EQ(l, int64_t{1} << 40);
  EXPECT_EQ(u, std::numeric_limits<uint64_t>::max());
  EXPECT_EQ(d, 0.1);
  EXPECT_EQ(di, 3.0);
  EXPECT_EQ(f, 0.1f);
  EXPECT_EQ(s, "tanh");
  EXPECT_EQ(vi, (std::vector<int>{1, 2}));
  EXPECT_EQ(vf, (std::vector<float>{0.5f, -1.0f}));
  EXPECT_EQ(vs, (std::vector<std::string>{"a"}));
  EXPECT_EQ(vvd, (std::vector<std::vector<double>>{{1.0, 2.5}, {}}));
}

TEST(JsonReaderTest, IntegersAreExactlyInRange) {
  EXPECT_EQ(ErrorOf<int>(json::parse(R"({"x": 1099511627776})")),
            "x: must be an integer in -2147483648..2147483647, got 1099511627776");
  EXPECT_EQ(ErrorOf<int>(json{{"x", int64_t{-3000000000}}}),
            "x: must be an integer in -2147483648..2147483647, got -3000000000");
  EXPECT_EQ(ErrorOf<int>(json{{"x", 2147483647}}), "");
  EXPECT_EQ(ErrorOf<int>(json{{"x", -2147483648LL}}), "");
  EXPECT_EQ(ErrorOf<int64_t>(json::parse(R"({"x": 9223372036854775808})")),
            "x: must be an integer in -9223372036854775808..9223372036854775807, got "
            "9223372036854775808");
  EXPECT_EQ(ErrorOf<uint64_t>(json{{"x", -1}}),
            "x: must be an integer in 0..18446744073709551615, got -1");
  EXPECT_EQ(ErrorOf<uint64_t>(json{{"x", 5}}), "");  // built in C++: a signed integer
  // No double is truncated or rounded into an integer.
  EXPECT_EQ(ErrorOf<int>(json::parse(R"({"x": 2.5})")), "x: must be an integer, got 2.5");
  EXPECT_EQ(ErrorOf<int>(json::parse(R"({"x": 3.0})")), "x: must be an integer, got 3.0");
  EXPECT_EQ(ErrorOf<int>(json::parse(R"({"x": 1e3})")), "x: must be an integer, got 1000.0");
  EXPECT_EQ(ErrorOf<int>(json{{"x", "x"}}), "x: must be an integer, got \"x\"");
  EXPECT_EQ(ErrorOf<std::vector<int>>(json::parse(R"({"x": [1, 2, 4294967296]})")),
            "x[2]: must be an integer in -2147483648..2147483647, got 4294967296");
}

TEST(JsonReaderTest, WrongTypesNameTheKeyAndTheType) {
  EXPECT_EQ(ErrorOf<bool>(json{{"x", 1}}), "x: must be true or false, got 1");
  EXPECT_EQ(ErrorOf<double>(json{{"x", "0.1"}}), "x: must be a number, got \"0.1\"");
  EXPECT_EQ(ErrorOf<double>(json{{"x", nullptr}}), "x: must be a number, got null");
  EXPECT_EQ(ErrorOf<double>(json{{"x", std::numeric_limits<double>::infinity()}}),
            "x: must be a finite number, got null");  // how nlohmann prints infinity
  EXPECT_EQ(ErrorOf<float>(json{{"x", 1e39}}),
            "x: must be a number within float32 range, got 1e+39");
  EXPECT_EQ(ErrorOf<std::string>(json{{"x", 5}}), "x: must be a string, got 5");
  EXPECT_EQ(ErrorOf<std::vector<double>>(json{{"x", 5}}), "x: must be an array, got 5");
  EXPECT_EQ(ErrorOf<std::vector<std::vector<double>>>(json::parse(R"({"x": [[1], [2, "a"]]})")),
            "x[1][1]: must be a number, got \"a\"");
  // Long values are cut in the message.
  const std::string long_error = ErrorOf<int>(json{{"x", std::vector<int>(1000, 12345)}});
  EXPECT_LT(long_error.size(), 120u);
  EXPECT_NE(long_error.find("..."), std::string::npos);
}

TEST(JsonReaderTest, MissingRequiredKeyIsAnErrorOptionalIsNot) {
  EXPECT_EQ(ErrorOf<int>(json::object(), "max_depth"), "max_depth: required key is missing");
  const json empty = json::object();
  JsonReader r(empty);
  int depth = 3;
  EXPECT_FALSE(r.ReadOptional("max_depth", &depth));
  EXPECT_EQ(depth, 3);
  EXPECT_TRUE(r.ok());
}

TEST(JsonReaderTest, NestedPathsNameTheValue) {
  const json j = json::parse(R"({"nodes": {"feature": [0, -1, "2"]}, "kids": [{"a": 1}, {}]})");
  JsonReader r(j);
  std::vector<int> feature;
  r.Object("nodes").Read("feature", &feature);
  EXPECT_EQ(std::string(r.status().message()), "nodes.feature[2]: must be an integer, got \"2\"");
  EXPECT_TRUE(feature.empty());  // written only on success

  JsonReader r2(j);
  std::vector<JsonReader> kids = r2.Objects("kids");
  ASSERT_EQ(kids.size(), 2u);
  int a = 0;
  kids[0].Read("a", &a);
  EXPECT_EQ(a, 1);
  kids[1].Read("a", &a);
  EXPECT_EQ(std::string(r2.status().message()), "kids[1].a: required key is missing");

  JsonReader r3(j);
  r3.Object("none");
  EXPECT_EQ(std::string(r3.status().message()), "none: required key is missing");
  const json not_object = {{"nodes", 5}};
  JsonReader r4(not_object);
  r4.Object("nodes");
  EXPECT_EQ(std::string(r4.status().message()), "nodes: must be a JSON object, got 5");
  const json array = json::array(), three = 3;
  EXPECT_EQ(std::string(JsonReader(array).status().message()), "must be a JSON object, got []");
  EXPECT_EQ(std::string(JsonReader(three, "config").status().message()),
            "config: must be a JSON object, got 3");
}

TEST(JsonReaderTest, UnknownKeysAreNamedWithTheKnownOnes) {
  const json j = {{"max_depth", 2}, {"depth", 2}};
  JsonReader r(j);
  int max_depth = 0, min_leaf = 1;
  r.ReadOptional("max_depth", &max_depth);
  r.ReadOptional("min_samples_leaf", &min_leaf);
  EXPECT_TRUE(r.ok());
  r.RejectUnknownKeys();
  EXPECT_EQ(std::string(r.status().message()),
            "depth: unknown key; known keys: max_depth, min_samples_leaf");
  // Keys looked at with Find count as known.
  const json with_null = {{"obs_normalizer", nullptr}};
  JsonReader found(with_null);
  EXPECT_NE(found.Find("obs_normalizer"), nullptr);
  EXPECT_EQ(found.Find("other"), nullptr);
  found.RejectUnknownKeys();
  EXPECT_TRUE(found.ok());
}

TEST(JsonReaderTest, FirstErrorSticks) {
  const json j = {{"a", "x"}, {"b", 2}};
  JsonReader r(j);
  int a = 0, b = 0;
  r.Read("a", &a);
  r.Read("b", &b);
  r.Read("c", &b);
  r.Fail("b", "another problem");
  r.Merge("b", absl::NotFoundError("nested"));
  EXPECT_EQ(std::string(r.status().message()), "a: must be an integer, got \"x\"");
  EXPECT_EQ(b, 0);  // reads after the error do nothing
}

TEST(JsonReaderTest, MergePrefixesNestedErrorsAndKeepsTheirCode) {
  const json j = {{"config", json::object()}};
  JsonReader r(j);
  r.Merge("config", absl::OkStatus());
  EXPECT_TRUE(r.ok());
  r.Merge("config", absl::NotFoundError("env_id: unknown environment"));
  EXPECT_EQ(r.status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(std::string(r.status().message()), "config: env_id: unknown environment");
}

TEST(JsonReaderTest, HeaderChecksFormatAndVersion) {
  auto header_error = [](const json& j) {
    JsonReader r(j);
    r.ReadHeader("xrl.decision_tree", 1, "decision tree");
    return std::string(r.status().message());
  };
  EXPECT_EQ(header_error(json{{"format", "xrl.decision_tree"}, {"version", 1}}), "");
  EXPECT_EQ(header_error(json{{"format", "xrl.dataset"}, {"version", 1}}),
            "format: must be \"xrl.decision_tree\" for a decision tree file, got \"xrl.dataset\"");
  EXPECT_EQ(header_error(json{{"format", "xrl.decision_tree"}, {"version", 2}}),
            "version: unsupported decision tree format version 2; this build reads 1");
  EXPECT_EQ(header_error(json{{"format", 7}}), "format: must be a string, got 7");
  EXPECT_EQ(header_error(json{{"format", "xrl.decision_tree"}}),
            "version: required key is missing");
  EXPECT_EQ(header_error(json{{"format", "xrl.decision_tree"}, {"version", "1"}}),
            "version: must be an integer, got \"1\"");
}

TEST(JsonReaderTest, NeverThrowsOnInvalidUtf8) {
  const json j = {{"x", std::string("\xff\xfe")}};
  std::string error;
  EXPECT_NO_THROW(error = ErrorOf<int>(j));
  EXPECT_EQ(error.substr(0, 24), "x: must be an integer, g");
}

}  // namespace
}  // namespace xrl::util
