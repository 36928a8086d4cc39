#include "imgiv/core/key.h"

#include <cctype>

namespace imgiv {

std::string keyToString(Key key) {
  const char c = symbolChr(key);
  if (std::isprint(static_cast<unsigned char>(c)) && c != ' ')
    return std::string(1, c) + std::to_string(symbolIndex(key));
  return std::to_string(key);
}

}  // namespace imgiv
