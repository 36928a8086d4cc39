// libFuzzer target: csv::forEachRow, the reader under every dataset CSV reader, on tables of 1
// to 17 columns (the first byte chooses). Each field is read as one of the types the readers ask
// for, chosen by its column and line (one conversion a field: a rejected field throws, and
// exceptions are what costs time under the sanitizers).
#include <string>

#include "fuzz_support.h"
#include "imgiv/csv/csv_table.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  imgiv::csv::TableFormat format;
  const std::size_t columns = 1 + data[0] % 17;
  for (std::size_t c = 0; c < columns; ++c) format.columns.push_back(c == 0 ? "t_ns" : "c" + std::to_string(c));
  const std::string& path = imgiv::fuzz::writeScratch(data + 1, size - 1, "-table.csv");
  imgiv::fuzz::expectCleanOutcome([&] {
    imgiv::csv::forEachRow(path, format, [&](const imgiv::csv::Row& row) {
      for (std::size_t c = 0; c < columns; ++c)
        imgiv::fuzz::expectCleanOutcome([&] {
          switch ((c + row.line()) % 4) {
            case 0: (void)row.integer(c); break;
            case 1: (void)row.unsignedInteger(c); break;
            case 2: (void)row.real(c); break;
            default: (void)row.text(c); break;
          }
        });
    });
  });
  return 0;
}
