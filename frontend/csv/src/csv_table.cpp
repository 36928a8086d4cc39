#include "imgiv/csv/csv_table.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace imgiv::csv {
namespace {

bool isBlank(char c) { return c == ' ' || c == '\t'; }

// The (offset, length) of each comma-separated field of line, blanks trimmed.
void splitFields(std::string_view line, std::vector<std::pair<std::size_t, std::size_t>>& fields) {
  fields.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    std::size_t end = comma == std::string_view::npos ? line.size() : comma;
    std::size_t begin = start;
    while (begin < end && isBlank(line[begin])) ++begin;
    while (end > begin && isBlank(line[end - 1])) --end;
    fields.emplace_back(begin, end - begin);
    if (comma == std::string_view::npos) return;
    start = comma + 1;
  }
}

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && isBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && isBlank(s.back())) s.remove_suffix(1);
  return s;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ",") + n;
  return s;
}

// Why the characters after an integer's digits make the field no integer.
std::string afterDigits(std::string_view field, std::size_t digits_end) {
  const char c = field[digits_end];
  std::string quoted(1, '\'');  // built by appending: GCC 12 warns falsely on "'" + std::string
  quoted.append(field).push_back('\'');
  if (c == '.') return quoted + " has a decimal point: expected an integer (time stamps are integer nanoseconds, not seconds)";
  if (c == 'e' || c == 'E') return quoted + " has an exponent: expected an integer written out in digits";
  return quoted + " has '" + std::string(field.substr(digits_end)) + "' after the integer";
}

template <typename Int>
Int parseInteger(const Row& row, std::size_t column, std::string_view field, const char* type) {
  if (field.empty()) row.fail(column, std::string("empty field: expected ") + type);
  Int value{};
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, value);
  if (ptr == field.data()) row.fail(column, "'" + std::string(field) + "' is not " + type);
  if (ec == std::errc::result_out_of_range)
    row.fail(column, "'" + std::string(field) + "' is out of the range of " + type);
  if (ptr != end) row.fail(column, afterDigits(field, static_cast<std::size_t>(ptr - field.data())));
  return value;
}

}  // namespace

std::string_view Row::field(std::size_t column) const {
  if (column >= fields_.size())
    throw std::logic_error(path_ + ": csv::Row: column " + std::to_string(column) + " asked of a table of " +
                           std::to_string(fields_.size()));
  return text_.substr(fields_[column].first, fields_[column].second);
}

void Row::fail(std::size_t column, const std::string& what) const {
  const std::size_t at = column < fields_.size() ? fields_[column].first + 1 : text_.size() + 1;
  const std::string name = column < format_.columns.size() ? format_.columns[column] : "field " + std::to_string(column + 1);
  throw std::runtime_error(path_ + ":" + std::to_string(line_) + ":" + std::to_string(at) + ": " + name + ": " + what);
}

std::int64_t Row::integer(std::size_t column) const {
  return parseInteger<std::int64_t>(*this, column, field(column), "a 64-bit integer");
}

std::uint64_t Row::unsignedInteger(std::size_t column) const {
  return parseInteger<std::uint64_t>(*this, column, field(column), "an unsigned 64-bit integer");
}

double Row::real(std::size_t column) const {
  const std::string s(field(column));  // strtod needs the terminating '\0'
  if (s.empty()) fail(column, "empty field: expected a number");
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(s.c_str(), &end);
  if (end == s.c_str()) fail(column, "'" + s + "' is not a number");
  if (end != s.c_str() + s.size()) fail(column, "'" + s + "' has '" + std::string(end) + "' after the number");
  if (errno == ERANGE && std::isinf(value)) fail(column, "'" + s + "' is beyond the range of a double");
  return value;
}

std::string_view Row::text(std::size_t column) const {
  const std::string_view s = field(column);
  if (s.empty()) fail(column, "empty field");
  return s;
}

void forEachRow(const std::string& path, const TableFormat& format, const std::function<void(const Row&)>& on_row) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  const std::size_t columns = format.columns.size();
  Row row(path, format);
  std::string line;
  while (std::getline(in, line)) {
    ++row.line_;
    std::string_view text = line;
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    const std::string_view content = trimmed(text);
    if (content.empty() || content.front() == '#') continue;
    row.text_ = text;
    splitFields(text, row.fields_);
    if (row.line_ == 1 && columns > 0 && row.field(0) == format.columns[0]) continue;  // a named header
    if (row.fields_.size() != columns) {
      const std::string what = "expected " + std::to_string(columns) + " fields (" + joined(format.columns) +
                               "), found " + std::to_string(row.fields_.size());
      const std::size_t first_wrong = std::min(row.fields_.size(), columns);
      if (row.fields_.size() > columns) row.fail(first_wrong, what);
      throw std::runtime_error(path + ":" + std::to_string(row.line_) + ":" + std::to_string(text.size() + 1) + ": " +
                               format.columns[first_wrong] + ": missing; " + what);
    }
    on_row(row);
  }
  if (in.bad()) throw std::runtime_error(path + ": read error after line " + std::to_string(row.line_));
}

}  // namespace imgiv::csv
