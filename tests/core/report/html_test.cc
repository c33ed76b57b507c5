#include "core/report/html.h"

#include <gtest/gtest.h>

namespace xrl::report {
namespace {

TEST(HtmlTest, EscapesMarkup) {
  EXPECT_EQ(HtmlEscape("<a href=\"x\">&'"), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;");
  const std::string table = HtmlTable({"a", "b"}, {{"1", "2"}}, {false, true});
  EXPECT_NE(table.find("<th class=\"num\">b</th>"), std::string::npos);
  EXPECT_NE(table.find("<td class=\"num\">2</td>"), std::string::npos);
}

}  // namespace
}  // namespace xrl::report
