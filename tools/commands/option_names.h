#pragma once
// The command-line names of an enum option, from one table of (name, value) pairs: the choices
// for CLI11's IsMember, the name of a value, and the value of a name (an unknown one is an error
// that lists the choices). Header only (the tools glob only *_command.cpp).
#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace imgiv::tools {

template <typename E, std::size_t N>
using OptionNames = std::array<std::pair<const char*, E>, N>;

template <typename E, std::size_t N>
std::vector<std::string> optionChoices(const OptionNames<E, N>& names) {
  std::vector<std::string> out;
  for (const auto& [name, value] : names) out.emplace_back(name);
  return out;
}

/// what: the option's name in messages ("landmark exit").
template <typename E, std::size_t N>
std::string optionName(const OptionNames<E, N>& names, E value, const char* what) {
  for (const auto& [name, v] : names)
    if (v == value) return name;
  throw std::logic_error(std::string("a ") + what + " without a command-line name");
}

template <typename E, std::size_t N>
E optionValue(const OptionNames<E, N>& names, const std::string& name, const char* what) {
  for (const auto& [n, value] : names)
    if (name == n) return value;
  std::string list;
  for (std::size_t i = 0; i < N; ++i) list += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(names[i].first);
  throw std::invalid_argument("unknown " + std::string(what) + " '" + name + "' (" + list + ")");
}

}  // namespace imgiv::tools
