// Small helpers for writing HTML by hand.
#ifndef XRL_CORE_REPORT_HTML_H_
#define XRL_CORE_REPORT_HTML_H_

#include <string>
#include <vector>

namespace xrl::report {

// Escapes & < > " ' for text and attribute values.
std::string HtmlEscape(const std::string& s);

// A <table>: `header` cells, then `rows` (cells already escaped HTML). `numeric` columns are
// right-aligned.
std::string HtmlTable(const std::vector<std::string>& header,
                      const std::vector<std::vector<std::string>>& rows,
                      const std::vector<bool>& numeric = {});

}  // namespace xrl::report

#endif  // XRL_CORE_REPORT_HTML_H_
