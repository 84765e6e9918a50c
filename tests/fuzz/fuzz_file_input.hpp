#pragma once
// The loaders under fuzz read files: each input is written to one private temporary file
// (in /dev/shm when there is one) that the harness passes to the loader.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include <unistd.h>

namespace phaselead::fuzz {

/// Writes `data` to this process's file "<dir>/phaselead_fuzz_<pid><suffix>" and returns its path.
inline std::string input_file(const std::uint8_t* data, std::size_t size, const char* suffix) {
  static const std::string dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  const std::string path = dir + "/phaselead_fuzz_" + std::to_string(::getpid()) + suffix;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return path;
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

}  // namespace phaselead::fuzz
