// Strict numeric CSV for the offline tools: a header row of column names,
// then rows of finite numbers. Every error says where: file, line (1-based,
// the header is line 1) and column (1-based, with the column's name).
//
// Format: cells separated by ',', no quoting; spaces and tabs around a cell
// are ignored; CRLF line ends are accepted; empty lines are allowed only at
// the end of the file. Numbers must be the whole cell and finite (no NaN,
// Inf or overflow); they are read as strtod reads them in the "C" locale
// (std::from_chars, and strtod itself for what from_chars refuses: a leading
// '+', hex) and written as printf's %.17g (format17.h, std::to_chars for
// what it leaves). These ignore the locale, and strtod follows LC_NUMERIC
// only after a setlocale call, which the tools never make: LC_ALL=de_DE
// cannot turn '.' into ','.
#ifndef JK_TOOLS_CSV_H
#define JK_TOOLS_CSV_H

#include <cstddef>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace jk {
namespace csv {

// A located error. line 0 means the whole file, column 0 the whole line.
// what() is "FILE:LINE:COLUMN: column \"NAME\": message", shortened to
// "FILE:LINE: message" or "FILE: message" where there is no line or column.
class Error : public std::runtime_error {
 public:
  Error(const std::string &file, int line, int column, const std::string &column_name,
        const std::string &message);
  // An error located by a description rather than a line (a message in a
  // bag): what() is "WHERE: message"; line and column are 0.
  Error(const std::string &where, const std::string &message);
  std::string file;
  int line;
  int column;
  std::string column_name;
};

// A whole file, column by column. A table may also come from elsewhere (a
// bag's topic): then `file` names that source and row_where locates rows.
struct Table {
  std::string file;                         // path as given, for messages
  std::vector<std::string> names;           // header cells, in file order
  std::vector<std::vector<double>> columns; // columns[c][row], one per name
  // Not a file's lines: where data row `row` came from (e.g. "TRIAL.bag:
  // /joint_states at stamp 12.000000001"); empty for a file, whose rows are
  // lines row + 2 and whose header is line 1.
  std::function<std::string(std::size_t row)> row_where;

  std::size_t rows() const { return columns.empty() ? 0 : columns[0].size(); }
  // Index of the column called name, or -1.
  int find(const std::string &name) const;
  // Line number of data row `row` (0-based): row + 2.
  static int line(std::size_t row) { return static_cast<int>(row) + 2; }
  // Located errors about data cell (row, col), a header cell, or a whole row.
  [[noreturn]] void fail_cell(std::size_t row, std::size_t col,
                              const std::string &message) const;
  [[noreturn]] void fail_header(std::size_t col, const std::string &message) const;
  [[noreturn]] void fail_row(std::size_t row, const std::string &message) const;
  // ... about the header as a whole (a missing column) and the whole table.
  [[noreturn]] void fail_header_row(const std::string &message) const;
  [[noreturn]] void fail_table(const std::string &message) const;
  // "FILE:1:COLUMN" for a file's header cell, "FILE" for another source.
  std::string header_where(std::size_t col) const;
};

// Reads and checks a whole file. Throws Error (including for a file that
// cannot be opened, has no header, or has ragged rows). Zero data rows is not
// an error here; callers state how many they need.
Table read(const std::string &path);

// Writes t (header, then every row) with 17 significant digits, enough to
// read every double back exactly; a large table's rows are formatted on
// every core (std::thread), the bytes the same. Returns false on a write
// error (errno set).
// Throws std::invalid_argument if a name holds ',', '"' or a line break, or
// columns differ in length.
bool write(std::FILE *out, const Table &t);

}  // namespace csv
}  // namespace jk

#endif
