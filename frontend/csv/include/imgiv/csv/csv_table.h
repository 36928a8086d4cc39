#pragma once
// The strict reader of the numeric CSV tables of a dataset (imu.csv, groundtruth.csv,
// cam0/features.csv, cam0/data.csv, cam0/landmarks.csv; docs/dataset-format.md), shared by
// every module that reads one.
//
// A table has a fixed list of columns. Its lines are read in order:
//   * blank lines and lines whose first non-blank character is '#' are skipped (EuRoC writes
//     its header as such a comment line: "#timestamp [ns],...");
//   * the file's first line is also skipped when its first field is the first column's name
//     (the header imgiv's own writers emit without '#', e.g. "t_ns,feature_id,u,v");
//   * every other line is a row of exactly as many comma-separated fields as there are
//     columns; blanks and tabs around a field, and a '\r' at the end of the line, are ignored.
// A field is converted only when a reader asks for it, and the conversion must consume the
// whole field (Row::integer, Row::unsignedInteger, Row::real, Row::text). Every error is a
// std::runtime_error whose message starts with "path:line:column: ", the column being the
// 1-based character position of the field in the line, followed by the column's name.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace imgiv::csv {

/// The columns of a table, in file order: their number is the field count of every row, their
/// names appear in the error messages (e.g. {"t_ns", "w_x", "w_y", "w_z", "a_x", "a_y", "a_z"}).
struct TableFormat {
  std::vector<std::string> columns;
};

/// One row of a table, valid during the call that receives it.
class Row {
 public:
  /// 1-based line number in the file.
  std::size_t line() const { return line_; }

  /// A base-10 integer in the range of int64 (an optional '-' then digits, nothing else):
  /// nanosecond time stamps and ids. A decimal point or an exponent is rejected as such (a time
  /// in seconds where nanoseconds are expected), so is anything after the digits.
  std::int64_t integer(std::size_t column) const;
  /// The same for an unsigned 64-bit integer (no sign allowed).
  std::uint64_t unsignedInteger(std::size_t column) const;
  /// A decimal floating-point number (std::strtod syntax, "nan" and "inf" included) that takes
  /// the whole field; a value beyond the range of double is rejected. One that underflows reads
  /// as strtod returns it (the nearest subnormal or zero).
  double real(std::size_t column) const;
  /// The field as text, blanks trimmed; it must not be empty.
  std::string_view text(std::size_t column) const;

  /// Throws the message "path:line:column: <column name>: what" for this row's field.
  [[noreturn]] void fail(std::size_t column, const std::string& what) const;

 private:
  friend void forEachRow(const std::string& path, const TableFormat& format,
                         const std::function<void(const Row&)>& on_row);
  Row(const std::string& path, const TableFormat& format) : path_(path), format_(format) {}
  std::string_view field(std::size_t column) const;

  const std::string& path_;
  const TableFormat& format_;
  std::size_t line_ = 0;
  std::string_view text_;                                   // the line, without its '\r'
  std::vector<std::pair<std::size_t, std::size_t>> fields_;  // trimmed (offset, length) per field
};

/// Calls on_row for every row of the file at path, in file order. Throws std::runtime_error
/// "path: cannot open" when the file cannot be read, and the errors described above (a row with
/// too few or too many fields names the line and the column where the first missing or extra
/// field is); exceptions thrown by on_row pass through.
void forEachRow(const std::string& path, const TableFormat& format, const std::function<void(const Row&)>& on_row);

/// The rows of the file converted by row_to_value(const Row&) → T, in file order.
template <typename T, typename RowToValue>
std::vector<T> readTable(const std::string& path, const TableFormat& format, RowToValue&& row_to_value) {
  std::vector<T> values;
  forEachRow(path, format, [&](const Row& row) { values.push_back(row_to_value(row)); });
  return values;
}

}  // namespace imgiv::csv
