#pragma once
// One row of a CSV split at the commas outside double quotes (epochs.csv quotes its reasons),
// for the tests that recount what a command wrote.
#include <string>
#include <vector>

namespace imgiv::testing {

inline std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) out.emplace_back();
    else out.back() += c;
  }
  return out;
}

}  // namespace imgiv::testing
