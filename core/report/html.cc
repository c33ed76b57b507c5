#include "core/report/html.h"

#include "absl/strings/str_cat.h"

namespace xrl::report {

std::string HtmlEscape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string HtmlTable(const std::vector<std::string>& header,
                      const std::vector<std::vector<std::string>>& rows,
                      const std::vector<bool>& numeric) {
  auto align = [&](size_t i) { return i < numeric.size() && numeric[i] ? " class=\"num\"" : ""; };
  std::string out = "<table>\n<thead><tr>";
  for (size_t i = 0; i < header.size(); ++i) {
    absl::StrAppend(&out, "<th", align(i), ">", HtmlEscape(header[i]), "</th>");
  }
  absl::StrAppend(&out, "</tr></thead>\n<tbody>\n");
  for (const std::vector<std::string>& row : rows) {
    absl::StrAppend(&out, "<tr>");
    for (size_t i = 0; i < row.size(); ++i) {
      absl::StrAppend(&out, "<td", align(i), ">", row[i], "</td>");
    }
    absl::StrAppend(&out, "</tr>\n");
  }
  absl::StrAppend(&out, "</tbody>\n</table>\n");
  return out;
}

}  // namespace xrl::report
