#include "client/json_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "core/random/pcg64.h"

namespace xrl::client {
namespace {

TEST(JsonWriterTest, ShortestDoubleLooksLikePython) {
  EXPECT_EQ(ShortestDouble(1.0), "1.0");
  EXPECT_EQ(ShortestDouble(0.0), "0.0");
  EXPECT_EQ(ShortestDouble(-110.0), "-110.0");
  EXPECT_EQ(ShortestDouble(0.1), "0.1");
  EXPECT_EQ(ShortestDouble(0.20943951023931953), "0.20943951023931953");
  EXPECT_EQ(ShortestDouble(std::numeric_limits<double>::infinity()), "\"inf\"");
}

// Round trip: every double written parses back (strtod, as nlohmann does) to the same bits.
TEST(JsonWriterTest, DoublesRoundTripExactly) {
  random::Pcg64 rng(5);
  std::vector<double> values = {5e-324, 1.7976931348623157e308, -0.0, 1e-17, 123456.789};
  for (int i = 0; i < 2000; ++i) {
    const uint64_t bits = rng.NextUint64();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (std::isfinite(v)) values.push_back(v);
  }
  JsonWriter w;
  w.Doubles(values);
  const auto parsed = nlohmann::json::parse(w.str()).get<std::vector<double>>();
  ASSERT_EQ(parsed.size(), values.size());
  for (size_t i = 0; i < values.size(); ++i) {
    EXPECT_EQ(std::signbit(parsed[i]), std::signbit(values[i]));
    EXPECT_EQ(parsed[i], values[i]) << w.str().substr(0, 200);
  }
}

TEST(JsonWriterTest, NestsObjectsAndEscapesStrings) {
  JsonWriter w;
  w.BeginObject()
      .Key("name")
      .String("say \"hi\"\n")
      .Key("xs")
      .BeginArray()
      .Int(1)
      .Bool(true)
      .Null()
      .EndArray()
      .Key("f")
      .Float(0.1f)
      .EndObject();
  const auto j = nlohmann::json::parse(w.str());
  EXPECT_EQ(j["name"], "say \"hi\"\n");
  EXPECT_EQ(j["xs"].size(), 3u);
  EXPECT_EQ(static_cast<float>(j["f"].get<double>()), 0.1f);
  EXPECT_EQ(j["f"].get<double>(), static_cast<double>(0.1f));
}

}  // namespace
}  // namespace xrl::client
