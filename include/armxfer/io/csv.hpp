#pragma once
/// @file
/// @brief CSV results: a writer with fixed columns (saved atomically) and a reader of numeric tables.
///
/// Numbers are written in the shortest form that reads back to the same value (`std::to_chars`);
/// NaN and infinities as `nan`, `inf`, `-inf`; booleans as `1` / `0`. A text cell is quoted (with
/// `"` doubled) when it holds a comma, a quote, a line break, or leading or trailing spaces.
/// Lines end with `\n`.
#include <charconv>
#include <concepts>
#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <ranges>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "armxfer/core/error.hpp"
#include "armxfer/core/reflect.hpp"
#include "armxfer/io/binary.hpp"

namespace armxfer {

/// One value a CSV cell can hold: a number, a `bool`, or text.
template <class T>
concept CsvCell = std::is_arithmetic_v<std::remove_cvref_t<T>> || std::convertible_to<const T&, std::string_view>;

namespace detail {

/// `text` as a CSV cell, quoted when it needs to be.
inline std::string csv_quote(std::string_view text) {
  const bool needs = text.find_first_of(",\"\r\n") != std::string_view::npos ||
                     (!text.empty() && (text.front() == ' ' || text.back() == ' '));
  if (!needs) return std::string(text);
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

/// The text of one CSV cell.
template <class T>
std::string csv_cell(const T& value) {
  using V = std::remove_cvref_t<T>;
  if constexpr (std::is_same_v<V, bool>) {
    return value ? "1" : "0";
  } else if constexpr (std::is_arithmetic_v<V>) {
    return format_number(value);
  } else {
    return csv_quote(std::string_view(value));
  }
}

}  // namespace detail

/// Builds a CSV table in memory, one row at a time, with the columns fixed at construction.
///
/// ```
/// CsvWriter csv({"step", "return", "success"});
/// csv.row(1000, 3.5, 0.25);
/// csv.save(dir / "curve.csv");
/// ```
class CsvWriter {
 public:
  /// A table with these column names; throws `std::invalid_argument` when there are none or a
  /// name repeats.
  explicit CsvWriter(std::vector<std::string> columns) : columns_(std::move(columns)) {
    if (columns_.empty()) throw std::invalid_argument("CsvWriter: at least one column is required");
    for (std::size_t i = 0; i < columns_.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        if (columns_[i] == columns_[j]) {
          throw std::invalid_argument(concat("CsvWriter: column \"", columns_[i], "\" appears twice"));
        }
      }
      if (i) text_ += ',';
      text_ += detail::csv_quote(columns_[i]);
    }
    text_ += '\n';
  }

  /// Appends one row of cells (numbers, booleans, text); throws `std::invalid_argument` naming
  /// both counts unless there is one value per column.
  template <class... Ts>
    requires(sizeof...(Ts) > 0 && (CsvCell<Ts> && ...))
  CsvWriter& row(const Ts&... values) {
    check_count(sizeof...(Ts));
    std::string line;
    bool first = true;
    ((line += (first ? "" : ","), line += detail::csv_cell(values), first = false), ...);
    text_ += line;
    text_ += '\n';
    ++rows_;
    return *this;
  }

  /// Appends one row from a range of numbers (`std::vector<double>`, `std::span<const float>`, ...);
  /// throws `std::invalid_argument` naming both counts unless there is one value per column.
  template <std::ranges::forward_range R>
    requires std::is_arithmetic_v<std::ranges::range_value_t<R>> && (!std::convertible_to<const R&, std::string_view>)
  CsvWriter& row(const R& values) {
    check_count(static_cast<std::size_t>(std::ranges::distance(values)));
    bool first = true;
    for (const auto& v : values) {
      if (!first) text_ += ',';
      first = false;
      text_ += detail::csv_cell(v);
    }
    text_ += '\n';
    ++rows_;
    return *this;
  }

  /// `row` for a braced list of numbers: `csv.row({1.0, 2.0})`.
  CsvWriter& row(std::initializer_list<double> values) { return row(std::span<const double>(values.begin(), values.size())); }

  /// The column names.
  [[nodiscard]] const std::vector<std::string>& columns() const noexcept { return columns_; }
  /// Number of rows appended so far.
  [[nodiscard]] std::size_t row_count() const noexcept { return rows_; }
  /// The whole table as CSV text, header first.
  [[nodiscard]] const std::string& str() const noexcept { return text_; }
  /// Writes the table to `path` atomically (see `write_file_atomic`).
  void save(const std::filesystem::path& path) const { write_file_atomic(path, std::string_view(text_)); }

 private:
  void check_count(std::size_t n) const {
    if (n != columns_.size()) {
      throw std::invalid_argument(concat("CsvWriter: row ", rows_ + 1, " has ", n, " values, the header has ",
                                         columns_.size(), " columns"));
    }
  }
  std::vector<std::string> columns_;
  std::string text_;
  std::size_t rows_ = 0;
};

/// A numeric CSV table: a header and rows of doubles.
struct CsvTable {
  std::vector<std::string> header;           ///< Column names.
  std::vector<std::vector<double>> rows;     ///< One vector per row, one value per column.

  /// Index of column `name`; throws `std::invalid_argument` listing the columns when absent.
  [[nodiscard]] std::size_t column_index(std::string_view name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return i;
    }
    std::string list;
    for (const auto& h : header) list += (list.empty() ? "" : ", ") + h;
    throw std::invalid_argument(concat("CSV has no column \"", name, "\"; columns: ", list));
  }

  /// All values of column `name`, top to bottom.
  [[nodiscard]] std::vector<double> column(std::string_view name) const {
    const std::size_t j = column_index(name);
    std::vector<double> out;
    out.reserve(rows.size());
    for (const auto& r : rows) out.push_back(r[j]);
    return out;
  }
};

namespace detail {

/// Splits CSV text into records of raw cells (quotes removed); `line` of each record's start.
struct CsvRecord {
  std::vector<std::string> cells;  ///< The cells.
  std::vector<bool> quoted;        ///< Whether each cell was quoted.
  std::size_t line = 0;            ///< 1-based line where the record starts.
};

/// Splits CSV text into records; throws `FormatError` for an unterminated quote.
inline std::vector<CsvRecord> split_csv(std::string_view text, std::string_view source) {
  std::vector<CsvRecord> records;
  std::size_t i = 0;
  std::size_t line = 1;
  while (i < text.size()) {
    CsvRecord rec;
    rec.line = line;
    while (true) {
      std::string cell;
      bool quoted = false;
      if (i < text.size() && text[i] == '"') {
        quoted = true;
        const std::size_t open_line = line;
        ++i;
        while (true) {
          if (i >= text.size()) throw FormatError(concat(source, ":", open_line, ": unterminated quoted CSV cell"));
          const char c = text[i++];
          if (c == '"') {
            if (i < text.size() && text[i] == '"') {
              cell += '"';
              ++i;
            } else {
              break;
            }
          } else {
            if (c == '\n') ++line;
            cell += c;
          }
        }
        if (i < text.size() && text[i] != ',' && text[i] != '\n' && text[i] != '\r') {
          throw FormatError(concat(source, ":", line, ": text after a closing quote in a CSV cell"));
        }
      } else {
        while (i < text.size() && text[i] != ',' && text[i] != '\n' && text[i] != '\r') cell += text[i++];
      }
      rec.cells.push_back(std::move(cell));
      rec.quoted.push_back(quoted);
      if (i < text.size() && text[i] == ',') {
        ++i;
        continue;
      }
      if (i < text.size() && text[i] == '\r') ++i;
      if (i < text.size() && text[i] == '\n') ++i;
      ++line;
      break;
    }
    const bool blank = rec.cells.size() == 1 && rec.cells[0].empty() && !rec.quoted[0];
    if (!blank) records.push_back(std::move(rec));
  }
  return records;
}

}  // namespace detail

/// Parses CSV text: the first record is the header, every other one must have one number per
/// column (an empty cell reads as NaN; `nan`, `inf`, `-inf` are accepted; spaces around a number
/// are ignored). Blank lines are skipped. Throws `FormatError` naming `source`, the line and the
/// column for anything else.
inline CsvTable parse_csv(std::string_view text, std::string_view source = "csv") {
  const auto records = detail::split_csv(text, source);
  if (records.empty()) throw FormatError(concat(source, ": empty CSV, no header"));
  CsvTable table;
  table.header = records[0].cells;
  for (std::size_t k = 1; k < records.size(); ++k) {
    const auto& rec = records[k];
    if (rec.cells.size() != table.header.size()) {
      throw FormatError(concat(source, ":", rec.line, ": row has ", rec.cells.size(), " cells, the header has ",
                               table.header.size(), " columns"));
    }
    std::vector<double> row(rec.cells.size());
    for (std::size_t j = 0; j < rec.cells.size(); ++j) {
      std::string_view cell = rec.cells[j];
      while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) cell.remove_prefix(1);
      while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t')) cell.remove_suffix(1);
      if (cell.empty()) {
        row[j] = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      const auto res = std::from_chars(cell.data(), cell.data() + cell.size(), row[j]);
      if (res.ec == std::errc::result_out_of_range) {
        throw FormatError(concat(source, ":", rec.line, ": column \"", table.header[j], "\": \"", rec.cells[j],
                                 "\" is out of range for a double"));
      }
      if (res.ec != std::errc{} || res.ptr != cell.data() + cell.size()) {
        throw FormatError(concat(source, ":", rec.line, ": column \"", table.header[j], "\": \"", rec.cells[j],
                                 "\" is not a number"));
      }
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

/// Reads and parses the CSV file at `path` (see `parse_csv`); throws `IoError` when it cannot be read.
inline CsvTable read_csv(const std::filesystem::path& path) { return parse_csv(read_text_file(path), path.string()); }

}  // namespace armxfer
