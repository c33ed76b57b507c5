#include "server/csv_row_counter.h"

#include <algorithm>

namespace xrl::server {

void CsvRowCounter::Add(std::string_view bytes) {
  for (const char c : bytes) {
    if (c == '\n') {
      if (line_has_text_) ++lines_;
      line_has_text_ = false;
    } else if (c != ' ' && c != '\t' && c != '\r') {
      line_has_text_ = true;
    }
  }
}

int64_t CsvRowCounter::rows() const {
  const int64_t lines = lines_ + (line_has_text_ ? 1 : 0);
  return std::max<int64_t>(lines - 1, 0);  // the first line is the header
}

}  // namespace xrl::server
