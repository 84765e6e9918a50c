#pragma once
// One name table per enum, the only place its spellings live: to_string, parsing and the "a|b|c"
// list in error messages all read it. One name per value (no aliases).
//   inline constexpr EnumNames<Colour, 2> kColourNames{{{Colour::red, "red"}, {Colour::blue, "blue"}}};
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace phaselead::detail {

template <class E>
struct EnumName {
  E value;
  std::string_view name;
};

template <class E, std::size_t N>
using EnumNames = std::array<EnumName<E>, N>;

/// The name of `v` ("?" if the table lacks it).
template <class E, std::size_t N>
constexpr const char* name_of(const EnumNames<E, N>& table, E v) noexcept {
  for (const auto& e : table)
    if (e.value == v) return e.name.data();
  return "?";
}

/// The value named exactly `s`, or nullopt.
template <class E, std::size_t N>
constexpr std::optional<E> value_named(const EnumNames<E, N>& table, std::string_view s) noexcept {
  for (const auto& e : table)
    if (e.name == s) return e.value;
  return std::nullopt;
}

/// "a|b|c": every accepted name, for error messages and --help.
template <class E, std::size_t N>
std::string names_list(const EnumNames<E, N>& table) {
  std::string out;
  for (const auto& e : table) {
    if (!out.empty()) out += '|';
    out += e.name;
  }
  return out;
}

}  // namespace phaselead::detail
