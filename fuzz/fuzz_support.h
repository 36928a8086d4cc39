#pragma once
// Shared by the libFuzzer targets. A reader given garbage must throw an exception
// derived from std::exception: that is the expected outcome and the target swallows it. Any
// other outcome — a crash, a sanitizer report, a hang, an exception not derived from
// std::exception (it escapes and aborts) — is a bug that libFuzzer reports.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <unistd.h>

namespace imgiv::fuzz {

/// Writes the input to a per-process scratch file, for the readers that take a path.
/// The file is rewritten on every input (one process runs one input at a time).
inline const std::string& writeScratch(const std::uint8_t* data, std::size_t size, const char* suffix) {
  static const std::string path = [suffix] {
    const char* dir = std::getenv("IMGIV_FUZZ_SCRATCH");
    std::string d = dir && *dir ? dir : (std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp");
    return d + "/imgiv-fuzz-" + std::to_string(::getpid()) + suffix;
  }();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::logic_error("fuzz harness: cannot write " + path);  // harness failure: not caught
  if (size > 0 && std::fwrite(data, 1, size, f) != size) {
    std::fclose(f);
    throw std::logic_error("fuzz harness: short write to " + path);
  }
  std::fclose(f);
  return path;
}

/// Runs one reader call; std::exception (the readers' clean rejection) is the expected
/// behaviour on garbage and is swallowed.
template <typename F>
void expectCleanOutcome(F&& f) {
  try {
    f();
  } catch (const std::logic_error& e) {
    // A logic_error from the harness itself must not be hidden.
    if (std::string(e.what()).rfind("fuzz harness:", 0) == 0) throw;
  } catch (const std::exception&) {
  }
}

}  // namespace imgiv::fuzz
