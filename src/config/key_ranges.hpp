#pragma once
// The documented range of every numeric configuration key (scenario, device, delay and
// [rbmflc] tables). The loaders look each key up here, so the table below IS the
// documentation: `phaselead-sim --list-keys` prints it. A value outside its range, NaN or Inf
// is rejected with one message naming the file, the section and the key.
#include <span>
#include <string>
#include <string_view>

namespace phaselead::tools {

struct KeyRange {
  std::string_view table;  ///< "scenario", "device", "operator", ..., "delay", "rbmflc"
  std::string_view key;
  double lo, hi;           ///< inclusive bounds (lo exclusive when lo_open)
  bool lo_open;            ///< true: the value must be > lo
  bool integer;            ///< true: the value must be a whole number
  std::string_view unit;
};

/// Every key; table names are the generic ones ("device" for [devices.leader], [devices.follower]
/// and the device file; "delay" for every [delay.*] direction).
std::span<const KeyRange> key_ranges() noexcept;

/// The range of `table.key`; throws std::logic_error for a key that is not in the table (a loader
/// reading an undocumented key is a bug, found by the tests).
const KeyRange& key_range(std::string_view table, std::string_view key);

/// Returns v if finite and within the range, else throws ToolError
/// "<where>: <key> = <v> is out of range <range> <unit>" (where = "FILE [section]").
double checked_value(const KeyRange& r, double v, const std::string& where);

/// "[lo, hi]" / "(lo, hi]" with the unit, for messages and --list-keys.
std::string describe(const KeyRange& r);

/// A key whose value is one of a few names: an enum's name table (phaselead/detail/enum_names.hpp)
/// read with TomlReader::choice, which rejects anything else, naming the choices.
struct ChoiceKey {
  std::string_view table, key;
  std::string choices;        ///< "a|b|c", the enum's table
  std::string_view fallback;  ///< the value when the key is absent
  std::string_view meaning;
};

/// The choice keys, for `phaselead-sim --list-keys` and TomlReader::choice (which refuses an
/// undocumented one).
std::span<const ChoiceKey> choice_keys();

/// The choice key `table.key`; throws std::logic_error for one that is not documented (a bug).
const ChoiceKey& choice_key(std::string_view table, std::string_view key);

}  // namespace phaselead::tools
