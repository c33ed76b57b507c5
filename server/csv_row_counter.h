// Counts the data rows of a CSV upload as its bytes arrive, so that a row limit can refuse an
// upload before it is all buffered (the parser sees the text only once it is complete).
#ifndef XRL_SERVER_CSV_ROW_COUNTER_H_
#define XRL_SERVER_CSV_ROW_COUNTER_H_

#include <cstdint>
#include <string_view>

namespace xrl::server {

// Lines that hold anything but blanks (spaces, tabs, '\r') count; the first such line is the
// header, every later one a data row. An upper bound of the rows the dataset parser keeps (it
// refuses, and never adds, a malformed line). Not thread-safe.
class CsvRowCounter {
 public:
  // Feeds the next bytes of the text (chunks may split lines anywhere).
  void Add(std::string_view bytes);
  // Data rows seen so far, the unterminated last line included.
  int64_t rows() const;

 private:
  int64_t lines_ = 0;           // complete non-blank lines
  bool line_has_text_ = false;  // the current, unterminated line holds a non-blank byte
};

}  // namespace xrl::server

#endif  // XRL_SERVER_CSV_ROW_COUNTER_H_
