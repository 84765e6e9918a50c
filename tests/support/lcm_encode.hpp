#pragma once
// An LCM message's wire bytes, for the tests that feed encoded messages to the receive path.
#include <cstdint>
#include <vector>

namespace phaselead::testing {

template <class L>
std::vector<std::uint8_t> encode(const L& m) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

}  // namespace phaselead::testing
