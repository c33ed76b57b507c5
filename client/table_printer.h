// Aligned plain-text tables for `-o table`.
#ifndef XRL_CLIENT_TABLE_PRINTER_H_
#define XRL_CLIENT_TABLE_PRINTER_H_

#include <ostream>
#include <string>
#include <vector>

namespace xrl::client {

class TablePrinter {
 public:
  explicit TablePrinter(std::vector<std::string> headers) : headers_(std::move(headers)) {}

  // `row` should have as many cells as there are headers; missing cells print empty.
  void AddRow(std::vector<std::string> row) { rows_.push_back(std::move(row)); }

  // Columns padded to their widest cell, separated by two spaces.
  void Print(std::ostream& out) const;

 private:
  std::vector<std::string> headers_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace xrl::client

#endif  // XRL_CLIENT_TABLE_PRINTER_H_
