// libFuzzer harness: decode + validation of every message a station or the shim receives
// (transport/message_validation.hpp) and the SESSION decoder. The first byte picks the type;
// the rest is the received buffer. First byte 0xA5: the tag check every message gets first on
// an authenticated link (transport/message_auth.hpp); it must accept only what the key signed,
// so the fuzzer may mutate a signed seed but never produce an accepted variant of it. Checks: no crash, no sanitizer report, and an accepted
// message really satisfies what validation promises (finite, in range, right sizes).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "phaselead_lcm/lcmt_session.hpp"
#include "transport/message_auth.hpp"
#include "transport/message_validation.hpp"
#include "transport/session.hpp"

using namespace phaselead::tools;

namespace {
constexpr std::int64_t kHash = 0x1dc989b94c4f4dc2;
constexpr std::int64_t kNowUs = 1'000'000'000;

ValidationParams params(int weights) {
  ValidationParams p;
  p.config_hash = kHash;
  p.num_dof = 1;
  p.num_weights = weights;
  return p;
}
void require(bool ok) {
  if (!ok) std::abort();  // a broken promise of decode_validate: reported as a crash
}
template <std::size_t N>
void finite_within(const std::array<double, N>& v, int n, double limit) {
  for (int i = 0; i < n; ++i) require(std::isfinite(v[static_cast<std::size_t>(i)]) && std::abs(v[static_cast<std::size_t>(i)]) <= limit);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > (1u << 20)) return 0;
  const int n = static_cast<int>(size - 1);
  const std::uint8_t* buf = data + 1;
  SequenceTracker seq;
  if (data[0] == 0xA5) {
    static const MessageAuthenticator auth{[] {
      SessionKey k;  // the key of the committed seeds auth_*: bytes 0..31, key id 1
      k.key_id = 1;
      for (std::size_t i = 0; i < k.secret.size(); ++i) k.secret[i] = static_cast<unsigned char>(i);
      return k;
    }()};
    const Reject r = auth.check_encoded(buf, size - 1);
    if (r == Reject::accepted) {
      // sign and check agree: re-signing an accepted message reproduces it byte for byte.
      static unsigned char copy[1 << 12];
      require(size - 1 <= sizeof copy);
      std::memcpy(copy, buf, size - 1);
      auth.sign_encoded(copy, size - 1);
      require(std::memcmp(copy, buf, size - 1) == 0);
    }
    return 0;
  }
  switch (data[0] % 4) {
    case 0: {
      WireLeaderState out;
      const ValidationParams p = params(0);
      if (decode_validate(buf, n, kNowUs, p, seq, out) == Reject::accepted) {
        require(out.msg.num_dof == 1);
        finite_within(out.msg.position, 1, p.max_abs_position_m);
        finite_within(out.msg.velocity, 1, p.max_abs_velocity_mps);
        require(out.msg.utime <= kNowUs + p.future_tolerance_us);
      }
      break;
    }
    case 1: {
      WireFollowerForce out;
      const ValidationParams p = params(0);
      if (decode_validate(buf, n, kNowUs, p, seq, out) == Reject::accepted) {
        require(out.msg.num_dof == 1);
        finite_within(out.msg.force, 1, p.max_abs_force_n);
        finite_within(out.msg.position, 1, p.max_abs_position_m);
      }
      break;
    }
    case 2: {
      static WireFollowerWeights out;  // 6 kB: not on the fuzzer's stack
      const ValidationParams p = params(61);
      if (decode_validate(buf, n, kNowUs, p, seq, out) == Reject::accepted) {
        require(out.msg.num_weights == 61 && out.msg.num_dof == 1);
        for (int k = 0; k < 61; ++k) require(std::isfinite(out.msg.weights[static_cast<std::size_t>(k)]));
        finite_within(out.msg.force, 1, p.max_abs_force_n);
      }
      break;
    }
    default: {
      phaselead_lcm::lcmt_session m;  // what Session::on_message decodes with (never throws)
      const Reject r = Session::decode(buf, n, m);
      require(r == Reject::accepted || r == Reject::decode_failed || r == Reject::wrong_size);
      break;
    }
  }
  return 0;
}
