#include "csv.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <system_error>
#include <thread>

#include "format17.h"
#include "parallel.h"

namespace jk {
namespace csv {
namespace {

std::string location(const std::string &file, int line, int column,
                     const std::string &column_name) {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  if (line > 0 && column > 0)
    s += ":" + std::to_string(column) + ": column \"" + column_name + "\"";
  return s;
}

// The cell without surrounding spaces and tabs.
std::string_view trim(std::string_view s) {
  std::size_t begin = 0, end = s.size();
  while (begin < end && (s[begin] == ' ' || s[begin] == '\t')) begin++;
  while (end > begin && (s[end - 1] == ' ' || s[end - 1] == '\t')) end--;
  return s.substr(begin, end - begin);
}

// Cells of a line, trimmed, into cells (cleared first).
void split(std::string_view line, std::vector<std::string_view> *cells) {
  cells->clear();
  for (;;) {
    const std::size_t comma = line.find(',');
    cells->push_back(trim(line.substr(0, comma)));
    if (comma == std::string_view::npos) return;
    line.remove_prefix(comma + 1);
  }
}

// The whole file: mapped when it is a regular file (no copy, no zero fill:
// the text of a long trial is read once, where it lies), else read.
class FileText {
 public:
  explicit FileText(const std::string &path) {
    const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw Error(path, 0, 0, "", std::string("cannot open: ") + std::strerror(errno));
    struct stat st;
    if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
      void *p = mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ,
                     MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (p != MAP_FAILED) {
        map_ = p;
        size_ = static_cast<std::size_t>(st.st_size);
        text_ = std::string_view(static_cast<const char *>(p), size_);
        close(fd);
        return;
      }
    }
    char block[1 << 16];
    ssize_t got;
    while ((got = ::read(fd, block, sizeof block)) > 0) copy_.append(block, static_cast<std::size_t>(got));
    const int err = errno;
    close(fd);
    if (got < 0) throw Error(path, 0, 0, "", std::string("read error: ") + std::strerror(err));
    text_ = copy_;
  }
  ~FileText() {
    if (map_) munmap(map_, size_);
  }
  FileText(const FileText &) = delete;
  FileText &operator=(const FileText &) = delete;
  std::string_view text() const { return text_; }

 private:
  void *map_ = nullptr;
  std::size_t size_ = 0;
  std::string copy_;
  std::string_view text_;
};

// Lines of the text without their '\n' or "\r\n".
std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  lines.reserve(std::count(text.begin(), text.end(), '\n') + 1);
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    if (nl == std::string_view::npos) break;
    text.remove_prefix(nl + 1);
  }
  // trailing empty lines are allowed (and dropped)
  while (!lines.empty() && trim(lines.back()).empty()) lines.pop_back();
  return lines;
}

// Parses one cell or says why not. from_chars first (fast, correctly
// rounded, as strtod is); what it refuses goes to strtod, whose reading of
// a leading '+', hex and out-of-range values decides, as it always did.
bool parse_number(std::string_view cell, double *value, std::string *why) {
  if (cell.empty()) {
    *why = "empty cell";
    return false;
  }
  double v = 0;
  const std::from_chars_result fast = std::from_chars(cell.data(), cell.data() + cell.size(), v);
  if (fast.ec != std::errc() || fast.ptr != cell.data() + cell.size()) {
    // (a number read whole has no quote: looked for only here)
    if (cell.find('"') != std::string_view::npos) {
      *why = "quoted cells are not supported: " + std::string(cell);
      return false;
    }
    const std::string text(cell);
    char *end = nullptr;
    v = std::strtod(text.c_str(), &end);
    // the whole cell: strtod stops at a NUL, which must not end a number early
    if (end == text.c_str() || end != text.c_str() + text.size()) {
      *why = "not a number: \"" + text + "\"";
      return false;
    }
  }
  // overflow gives HUGE_VAL = Inf; underflow a tiny finite value, accepted
  if (!std::isfinite(v)) {
    *why = "non-finite value \"" + std::string(cell) + "\"";
    return false;
  }
  *value = v;
  return true;
}

}  // namespace

Error::Error(const std::string &file_, int line_, int column_,
             const std::string &column_name_, const std::string &message)
    : std::runtime_error(location(file_, line_, column_, column_name_) + ": " + message),
      file(file_), line(line_), column(column_), column_name(column_name_) {}

Error::Error(const std::string &where, const std::string &message)
    : std::runtime_error(where + ": " + message), file(where), line(0), column(0) {}

int Table::find(const std::string &name) const {
  for (std::size_t c = 0; c < names.size(); c++)
    if (names[c] == name) return static_cast<int>(c);
  return -1;
}

void Table::fail_cell(std::size_t row, std::size_t col, const std::string &message) const {
  if (row_where) throw Error(row_where(row) + ": \"" + names.at(col) + "\"", message);
  throw Error(file, line(row), static_cast<int>(col) + 1, names.at(col), message);
}

void Table::fail_header(std::size_t col, const std::string &message) const {
  if (row_where) throw Error(file + ": \"" + names.at(col) + "\"", message);
  throw Error(file, 1, static_cast<int>(col) + 1, names.at(col), message);
}

void Table::fail_row(std::size_t row, const std::string &message) const {
  if (row_where) throw Error(row_where(row), message);
  throw Error(file, line(row), 0, "", message);
}

void Table::fail_header_row(const std::string &message) const {
  if (row_where) throw Error(file, message);
  throw Error(file, 1, 0, "", message);
}

void Table::fail_table(const std::string &message) const { throw Error(file, 0, 0, "", message); }

std::string Table::header_where(std::size_t col) const {
  return row_where ? file : file + ":1:" + std::to_string(col + 1);
}

Table read(const std::string &path) {
  const FileText file(path);
  const std::string_view data = file.text();
  Table t;
  t.file = path;
  // a NUL is binary data, never text: refused where it is (it would cut a
  // name or a number short in C strings)
  const std::size_t nul = data.find('\0');
  if (nul != std::string_view::npos) {
    const std::size_t start = data.rfind('\n', nul) + 1;  // npos + 1 = 0
    const int line = 1 + static_cast<int>(std::count(data.begin(), data.begin() + start, '\n'));
    const int column = 1 + static_cast<int>(std::count(data.begin() + start, data.begin() + nul, ','));
    throw Error(path, line, column, "",
                "NUL byte at character " + std::to_string(nul - start + 1) + ": not a text CSV file");
  }
  const std::vector<std::string_view> lines = split_lines(data);
  if (lines.empty()) throw Error(path, 1, 0, "", "empty file, expected a header row");
  std::vector<std::string_view> cells;
  split(lines[0], &cells);
  for (std::string_view c : cells) t.names.emplace_back(c);
  for (std::size_t c = 0; c < t.names.size(); c++) {
    if (t.names[c].empty()) t.fail_header(c, "empty column name");
    for (std::size_t k = 0; k < c; k++)
      if (t.names[k] == t.names[c])
        t.fail_header(c, "duplicate column (also column " + std::to_string(k + 1) + ")");
  }
  const std::size_t rows = lines.size() - 1;
  t.columns.resize(t.names.size());
  for (std::vector<double> &c : t.columns) c.resize(rows);
  // rows are parsed on every core, a range each (parallel.h: the first bad
  // row is the one reported, as with one thread)
  for_each_range(rows, 20000, [&](std::size_t r0, std::size_t r1) {
    std::vector<std::string_view> row_cells;
    std::string why;
    for (std::size_t r = r0; r < r1; r++) {
      const std::string_view line = lines[r + 1];
      if (trim(line).empty()) t.fail_row(r, "empty line (allowed only at the end of the file)");
      split(line, &row_cells);
      if (row_cells.size() != t.names.size())
        t.fail_row(r, "row has " + std::to_string(row_cells.size()) + " cells, the header has " +
                          std::to_string(t.names.size()));
      for (std::size_t c = 0; c < row_cells.size(); c++)
        if (!parse_number(row_cells[c], &t.columns[c][r], &why)) t.fail_cell(r, c, why);
    }
  });
  return t;
}

bool write(std::FILE *out, const Table &t) {
  if (t.columns.size() != t.names.size())
    throw std::invalid_argument("csv::write: names and columns differ in number");
  for (const std::vector<double> &col : t.columns)
    if (col.size() != t.rows()) throw std::invalid_argument("csv::write: ragged columns");
  for (const std::string &name : t.names)
    if (name.find_first_of(",\"\r\n") != std::string::npos || name.find('\0') != std::string::npos)
      throw std::invalid_argument("csv::write: column name \"" + name +
                                  "\" holds a comma, quote, line break or NUL");
  std::string header;
  for (std::size_t c = 0; c < t.names.size(); c++) header += (c ? "," : "") + t.names[c];
  header += '\n';
  if (std::fwrite(header.data(), 1, header.size(), out) != header.size()) return false;
  // format17 is printf's %.17g, digit for digit, yet a large part of a
  // large write's time: blocks of rows are formatted on every core, each
  // into its own buffer, and written in order (the same bytes as one
  // thread); a table of one block starts no thread
  constexpr std::size_t kBlockBytes = 2u << 20, kNumber = kFormat17Max + 1;  // and its ','
  const std::size_t ncol = t.columns.size(), rows = t.rows(), row_bytes = kNumber * ncol + 1;
  const std::size_t block_rows = std::max<std::size_t>(1, kBlockBytes / row_bytes);
  // buffers for what the table needs: a small one gets one of its own size
  const std::size_t nblock = std::min(cores(), (rows + block_rows - 1) / block_rows);
  std::vector<std::vector<char>> block(nblock, std::vector<char>(std::min(block_rows, rows) * row_bytes));
  std::vector<std::size_t> used(nblock);
  auto format = [&](std::size_t k, std::size_t r0) {
    char *const begin = block[k].data();
    char *p = begin;
    for (std::size_t r = r0; r < std::min(rows, r0 + block_rows); r++) {
      for (std::size_t c = 0; c < ncol; c++) {
        if (c) *p++ = ',';
        p = format17(p, t.columns[c][r]);
      }
      *p++ = '\n';
    }
    used[k] = static_cast<std::size_t>(p - begin);
  };
  for (std::size_t r0 = 0; r0 < rows; r0 += nblock * block_rows) {
    const std::size_t n = std::min(nblock, (rows - r0 + block_rows - 1) / block_rows);
    for_each_range(n, 1, [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; k++) format(k, r0 + k * block_rows);
    });
    for (std::size_t k = 0; k < n; k++)
      if (std::fwrite(block[k].data(), 1, used[k], out) != used[k]) return false;
  }
  return std::fflush(out) == 0 && !std::ferror(out);
}

}  // namespace csv
}  // namespace jk
