#pragma once
// The pre-shared session key: a 32-byte secret with a key id (for rotation: a receiver names the
// id it expects, a message under another id is rejected as unknown_key). Key file, one line:
//
//   phaselead-key v1 <key_id decimal> <64 hex digits>
//
// Made by `phaselead-keygen FILE [--key-id N]` (mode 0600, never overwrites), or equivalently
//   umask 077; printf 'phaselead-key v1 1 %s\n' "$(head -c32 /dev/urandom | od -An -tx1 | tr -d ' \n')" > FILE
// A key file that the group or others can read, that is not a regular file, or that is
// malformed is refused with a message naming the file.
#include <array>
#include <cstdint>
#include <string>

namespace phaselead::tools {

struct SessionKey {
  std::uint32_t key_id{0};
  std::array<unsigned char, 32> secret{};
};

/// Reads and checks a key file (see above). Throws ToolError.
SessionKey load_key_file(const std::string& path);

/// Creates a new key file with a random secret (libsodium randombytes), mode 0600, failing if
/// the file exists. Throws ToolError.
SessionKey create_key_file(const std::string& path, std::uint32_t key_id);

}  // namespace phaselead::tools
