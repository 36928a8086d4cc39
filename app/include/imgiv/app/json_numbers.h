#pragma once
// Numbers in the JSON files of imgiv (summary.json, montecarlo.json, table.json,
// consistency.json), written and read with nlohmann::json. JSON has no NaN or infinity: a
// non-finite double (an undefined value, such as a mean over no epoch or an unbounded PEB) is
// written as null, and a field that can be undefined reads null back as NaN. Finite doubles are
// written with the shortest text that reads back to the same double (nlohmann's dump).
#include <cmath>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

namespace imgiv::app {

/// x as a JSON value: the number, or null when x is NaN or ±inf.
inline nlohmann::ordered_json jsonNumber(double x) {
  if (!std::isfinite(x)) return nullptr;
  return x;
}

/// The text of a JSON document, indented by 2; a string that is not valid UTF-8 (a path, say)
/// has its bad bytes replaced by U+FFFD instead of making the dump throw.
inline std::string jsonText(const nlohmann::ordered_json& j) {
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

/// The number at j[key], NaN when it is null; throws nlohmann::json::exception when the key is
/// missing or holds something else.
inline double numberOrNaN(const nlohmann::json& j, const std::string& key) {
  const nlohmann::json& v = j.at(key);
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  return v.get<double>();
}

}  // namespace imgiv::app
