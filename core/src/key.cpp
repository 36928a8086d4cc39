#include "imgiv/core/key.h"

#include <cctype>

namespace imgiv {

std::string keyToString(Key key) {
  const char c = symbolChr(key);
  if (std::isprint(static_cast<unsigned char>(c)) && c != ' ') {
    std::string s = std::to_string(symbolIndex(key));
    s.insert(s.begin(), c);
    return s;
  }
  return std::to_string(key);
}

}  // namespace imgiv
