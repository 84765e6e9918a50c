#include "transport/message_auth.hpp"

#include <cstring>

#include <sodium.h>

namespace phaselead::tools {

MessageAuthenticator::MessageAuthenticator(const SessionKey& key) noexcept : key_id_(key.key_id) {
  std::memcpy(secret_, key.secret.data(), sizeof secret_);
}

MessageAuthenticator::~MessageAuthenticator() { sodium_memzero(secret_, sizeof secret_); }

void MessageAuthenticator::tag(const void* data, std::size_t n, unsigned char (&out)[kTagBytes]) const noexcept {
  crypto_generichash(out, kTagBytes, static_cast<const unsigned char*>(data), n, secret_, sizeof secret_);
}

bool MessageAuthenticator::sign_encoded(unsigned char* data, std::size_t size) const noexcept {
  if (size < kFingerprintBytes + kTrailerBytes) return false;
  unsigned char* id = data + size - kTrailerBytes;
  id[0] = static_cast<unsigned char>(key_id_ >> 24);
  id[1] = static_cast<unsigned char>(key_id_ >> 16);
  id[2] = static_cast<unsigned char>(key_id_ >> 8);
  id[3] = static_cast<unsigned char>(key_id_);
  unsigned char t[kTagBytes];
  tag(data, size - kTagBytes, t);
  std::memcpy(data + size - kTagBytes, t, kTagBytes);
  return true;
}

Reject MessageAuthenticator::check_encoded(const void* data, std::size_t size) const noexcept {
  if (!data || size < kFingerprintBytes + kTrailerBytes) return Reject::decode_failed;
  const auto* b = static_cast<const unsigned char*>(data);
  const unsigned char* id = b + size - kTrailerBytes;
  const std::uint32_t kid = (std::uint32_t{id[0]} << 24) | (std::uint32_t{id[1]} << 16) |
                            (std::uint32_t{id[2]} << 8) | std::uint32_t{id[3]};
  if (kid == 0) return Reject::unauthenticated;
  if (kid != key_id_) return Reject::unknown_key;
  unsigned char expect[kTagBytes];
  tag(b, size - kTagBytes, expect);
  return sodium_memcmp(expect, b + size - kTagBytes, kTagBytes) == 0 ? Reject::accepted : Reject::bad_tag;
}

}  // namespace phaselead::tools
