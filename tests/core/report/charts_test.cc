#include "core/report/charts.h"

#include <gtest/gtest.h>

namespace xrl::report {
namespace {

TEST(ChartsTest, ScriptsQuoteLabelsAndCoverEveryValue) {
  EXPECT_EQ(GnuplotQuote("a \"b\" \\c"), "\"a \\\"b\\\" \\\\c\"");
  BarChart chart;
  chart.title = "MountainCar-v0";
  chart.categories = {"PPO teacher", "tree d1"};
  chart.values = {-101.5, -120.0};
  chart.errors = {4.0, 10.0};
  chart.reference = -110.0;
  chart.reference_label = "solved: -110";
  const std::string script = GnuplotScript(chart, "/tmp/a.svg", "/tmp/a.png");
  EXPECT_NE(script.find("\"PPO teacher\" -101.5 4.0 "), std::string::npos) << script;
  EXPECT_NE(script.find("set output \"/tmp/a.svg\""), std::string::npos);
  EXPECT_NE(script.find("set output \"/tmp/a.png\""), std::string::npos);
  // All negative: the range runs from below the lowest bar minus its error bar up to zero.
  EXPECT_NE(script.find("set yrange [-140.4:0.0]"), std::string::npos) << script;
  EXPECT_NE(script.find("first -110.0 to graph 1"), std::string::npos);

  GroupedBarChart grouped;
  grouped.categories = {"x", "y"};
  grouped.series = {"left", "right"};
  grouped.values = {{1.0, -2.0}, {0.5, 3.0}};
  const std::string g = GnuplotScript(grouped, "g.svg", "g.png");
  EXPECT_NE(g.find("\"x\" 1.0 0.5\n\"y\" -2.0 3.0\n"), std::string::npos) << g;
  EXPECT_NE(g.find("for [i=2:3]"), std::string::npos);
}

}  // namespace
}  // namespace xrl::report
