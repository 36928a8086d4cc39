#pragma once
// The exception of the RINEX readers: names the file, the line and what was expected there.
#include <stdexcept>
#include <string>

namespace imgiv::gnss {

class RinexError : public std::runtime_error {
 public:
  RinexError(const std::string& file, int line, const std::string& what)
      : std::runtime_error(file + ":" + std::to_string(line) + ": " + what), file_(file), line_(line) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

}  // namespace imgiv::gnss
