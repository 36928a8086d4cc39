// csv::forEachRow / csv::readTable on small files written here: the values of a valid file
// against the literal numbers written, and each kind of malformed field or row rejected with
// the file, line, character column and column name in the message.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "imgiv/csv/csv_table.h"

namespace imgiv::csv {
namespace {

namespace fs = std::filesystem;

const TableFormat kFormat{{"t_ns", "id", "x"}};

struct Sample {
  std::int64_t t_ns;
  std::uint64_t id;
  double x;
};

// A file of this test process holding text.
std::string file(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("imgiv_csv_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

std::vector<Sample> read(const std::string& path) {
  return readTable<Sample>(path, kFormat, [](const Row& r) { return Sample{r.integer(0), r.unsignedInteger(1), r.real(2)}; });
}

// The message of the runtime_error that reading text throws.
std::string errorOf(const std::string& name, const std::string& text) {
  const std::string path = file(name, text);
  try {
    read(path);
  } catch (const std::runtime_error& e) {
    fs::remove(path);
    return e.what();
  }
  fs::remove(path);
  ADD_FAILURE() << name << ": did not throw";
  return {};
}

bool has(const std::string& message, const std::string& part) { return message.find(part) != std::string::npos; }

// Reading text must throw a message that contains expected.
void expectError(const std::string& name, const std::string& text, const std::string& expected) {
  const std::string message = errorOf(name, text);
  EXPECT_TRUE(has(message, expected)) << message;
}

TEST(CsvTable, ReadsAValidFileExactly) {
  const std::string path = file("valid.csv",
                                "t_ns,id,x\n"
                                "# a comment, with commas\n"
                                "1403636579758555648,0,0.1\n"
                                "\n"
                                "  -42 ,\t18446744073709551615 , -2.5e-3\r\n"
                                "9223372036854775807,7,1.7976931348623157e308\n"
                                "-9223372036854775808,8,4.9406564584124654e-324\n"
                                "1,9,nan\n");
  const std::vector<Sample> rows = read(path);
  fs::remove(path);
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].t_ns, 1403636579758555648LL);
  EXPECT_EQ(rows[0].id, 0u);
  EXPECT_EQ(rows[0].x, 0.1);
  EXPECT_EQ(rows[1].t_ns, -42);
  EXPECT_EQ(rows[1].id, 18446744073709551615ULL);
  EXPECT_EQ(rows[1].x, -2.5e-3);
  EXPECT_EQ(rows[2].t_ns, std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(rows[2].x, std::numeric_limits<double>::max());
  EXPECT_EQ(rows[3].t_ns, std::numeric_limits<std::int64_t>::min());
  EXPECT_EQ(rows[3].x, std::numeric_limits<double>::denorm_min());
  EXPECT_TRUE(std::isnan(rows[4].x));
}

TEST(CsvTable, TimeInSecondsIsRejectedWithFileLineAndColumn) {
  expectError("seconds.csv", "#t_ns,id,x\n1403636579758000000,1,2.0\n1403636579.758,1,2.0\n",
              "seconds.csv:3:1: t_ns: '1403636579.758' has a decimal point: expected an integer (time stamps are "
              "integer nanoseconds, not seconds)");
  expectError("exponent.csv", "1,1,2.0\n14036365797e8,1,2.0\n",
              "exponent.csv:2:1: t_ns: '14036365797e8' has an exponent");
}

TEST(CsvTable, TrailingJunkIsRejected) {
  expectError("junk_int.csv", "1,2,3.0\n  17ns, 2, 3.0\n",
              "junk_int.csv:2:3: t_ns: '17ns' has 'ns' after the integer");
  expectError("junk_id.csv", "1,2x,3.0\n", "junk_id.csv:1:3: id: '2x' has 'x' after the integer");
  expectError("junk_real.csv", "1,2,3.0.1\n", "junk_real.csv:1:5: x: '3.0.1' has '.1' after the number");
  expectError("signed_id.csv", "1,-2,3.0\n", "signed_id.csv:1:3: id: '-2' is not an unsigned 64-bit integer");
}

TEST(CsvTable, MissingAndExtraColumnsAreRejected) {
  expectError("missing.csv", "1,2,3.0\n4,5\n",
              "missing.csv:2:4: x: missing; expected 3 fields (t_ns,id,x), found 2");
  expectError("empty.csv", "1,2,\n", "empty.csv:1:5: x: empty field");
  expectError("extra.csv", "1,2,3.0,4\n", "extra.csv:1:9: field 4: expected 3 fields (t_ns,id,x), found 4");
}

TEST(CsvTable, OutOfRangeValuesAreRejected) {
  expectError("big_int.csv", "9223372036854775808,1,2.0\n",
              "big_int.csv:1:1: t_ns: '9223372036854775808' is out of the range of a 64-bit integer");
  expectError("big_real.csv", "1,1,-1e309\n",
              "big_real.csv:1:5: x: '-1e309' is beyond the range of a double");
}

TEST(CsvTable, OnlyTheFirstLineCanBeANamedHeader) {
  expectError("late_header.csv", "1,2,3.0\nt_ns,id,x\n",
              "late_header.csv:2:1: t_ns: 't_ns' is not a 64-bit integer");
}

TEST(CsvTable, MissingFileIsNamed) {
  try {
    read("/nonexistent/imu.csv");
    FAIL() << "must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/imu.csv: cannot open");
  }
}

}  // namespace
}  // namespace imgiv::csv
