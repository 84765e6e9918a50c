#include "transport/message_validation.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <vector>

namespace phaselead::tools {

const char* to_string(Reject r) noexcept {
  switch (r) {
    case Reject::accepted: return "accepted";
    case Reject::decode_failed: return "decode_failed";
    case Reject::wrong_size: return "wrong_size";
    case Reject::wrong_hash: return "wrong_hash";
    case Reject::non_finite: return "non_finite";
    case Reject::out_of_range: return "out_of_range";
    case Reject::future_time: return "future_time";
    case Reject::seq_backwards: return "seq_backwards";
    case Reject::stale_instance: return "stale_instance";
    case Reject::queue_full: return "queue_full";
    case Reject::before_session: return "before_session";
    case Reject::unauthenticated: return "unauthenticated";
    case Reject::unknown_key: return "unknown_key";
    case Reject::bad_tag: return "bad_tag";
    case Reject::replayed: return "replayed";
    case Reject::unbound_instance: return "unbound_instance";
    case Reject::outside_window: return "outside_window";
    case Reject::before_clock_sync: return "before_clock_sync";
    case Reject::kCount: break;
  }
  return "?";
}

namespace {

// Checks shared by every data message, in order of cheapness; sequence tracking last so a
// rejected message never advances it.
template <class L>
Reject header_checks(const L& m, std::int64_t now_us, const ValidationParams& p) {
  if (m.config_hash != p.config_hash) return Reject::wrong_hash;
  if (m.num_dof != p.num_dof || m.num_dof < 1 || m.num_dof > kWireMaxDof) return Reject::wrong_size;
  if (m.utime > now_us + p.future_tolerance_us) return Reject::future_time;
  return Reject::accepted;
}

Reject values(const std::vector<double>& v, double limit) {
  for (double x : v) {
    if (!std::isfinite(x)) return Reject::non_finite;
  }
  for (double x : v) {
    if (std::abs(x) > limit) return Reject::out_of_range;
  }
  return Reject::accepted;
}

// The LCM-generated decoders resize their arrays to the count fields before they check the
// buffer length: a 60-byte packet claiming num_dof = 2^31 - 1 would allocate tens of GB, and a
// negative count throws std::length_error on the comm thread (found by fuzz/fuzz_message_decode).
// So the counts are read from the raw big-endian bytes and bounded before decoding.
constexpr int kNumDofOffset = 8 + 5 * 8;  // fingerprint, utime, seq, config_hash, tick, instance_id
std::int32_t be32(const unsigned char* p) noexcept {
  return static_cast<std::int32_t>((std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) |
                                   (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]});
}
Reject bounded_counts(const void* data, int size, bool has_weights, std::int64_t fingerprint) noexcept {
  const int need = kNumDofOffset + (has_weights ? 8 : 4);
  if (!data || size < need) return Reject::decode_failed;
  const auto* b = static_cast<const unsigned char*>(data);
  std::uint64_t fp = 0;
  for (int i = 0; i < 8; ++i) fp = (fp << 8) | b[i];
  if (static_cast<std::int64_t>(fp) != fingerprint) return Reject::decode_failed;  // another type
  const std::int32_t dof = be32(b + kNumDofOffset);
  if (dof < 1 || dof > kWireMaxDof) return Reject::wrong_size;
  if (has_weights) {
    const std::int32_t w = be32(b + kNumDofOffset + 4);
    if (w < 1 || w > kWireMaxWeights) return Reject::wrong_size;
  }
  return Reject::accepted;
}

template <class L>
Reject decode(const void* data, int size, L& m) {
  constexpr bool kWeights = std::is_same_v<L, phaselead_lcm::lcmt_follower_weights>;
  if (const Reject r = bounded_counts(data, size, kWeights, L::getHash()); r != Reject::accepted) return r;
  const int used = m.decode(data, 0, size);
  if (used < 0) return Reject::decode_failed;
  if (used != size) return Reject::wrong_size;
  return Reject::accepted;
}

template <class L, class W>
void fill_header(const L& m, std::int64_t now_us, W& out) {
  out.h.utime = m.utime;
  out.h.seq = m.seq;
  out.h.tick = m.tick;
  out.h.instance_id = m.instance_id;
  out.h.receive_utime = now_us;
  out.h.num_dof = m.num_dof;
}

#define PHASELEAD_CHECK(expr)                          \
  do {                                                 \
    if (const Reject r_ = (expr); r_ != Reject::accepted) return r_; \
  } while (0)

// One bounded per-DOF vector of a message: its LCM field, its wire twin and the bound on |x|.
template <class L, class W>
struct DofVectorField {
  std::vector<double> L::*lcm;
  std::array<double, kWireMaxDof> W::*wire;
  double ValidationParams::*limit;
};

// The two messages made of per-DOF vectors, field by field, in the order they are checked.
constexpr DofVectorField<phaselead_lcm::lcmt_leader_state, WireLeaderState> kLeaderStateFields[] = {
    {&phaselead_lcm::lcmt_leader_state::position, &WireLeaderState::position, &ValidationParams::max_abs_position_m},
    {&phaselead_lcm::lcmt_leader_state::velocity, &WireLeaderState::velocity, &ValidationParams::max_abs_velocity_mps},
};
constexpr DofVectorField<phaselead_lcm::lcmt_follower_force, WireFollowerForce> kFollowerForceFields[] = {
    {&phaselead_lcm::lcmt_follower_force::force, &WireFollowerForce::force, &ValidationParams::max_abs_force_n},
    {&phaselead_lcm::lcmt_follower_force::position, &WireFollowerForce::position, &ValidationParams::max_abs_position_m},
};

// decode -> header -> every field's values -> sequence (last: a rejected message never advances
// it) -> copy out.
template <class L, class W, std::size_t N>
Reject decode_validate_vectors(const void* data, int size, std::int64_t now_us, const ValidationParams& p,
                               SequenceTracker& seq, W& out, const DofVectorField<L, W> (&fields)[N]) {
  L m;
  PHASELEAD_CHECK(decode(data, size, m));
  PHASELEAD_CHECK(header_checks(m, now_us, p));
  for (const auto& f : fields) PHASELEAD_CHECK(values(m.*f.lcm, p.*f.limit));
  PHASELEAD_CHECK(seq.check(m.instance_id, m.seq, m.utime));
  fill_header(m, now_us, out);
  for (const auto& f : fields) std::copy_n((m.*f.lcm).begin(), m.num_dof, (out.*f.wire).begin());
  return Reject::accepted;
}

template <class W, class L, std::size_t N>
void vectors_to_lcm(const W& in, const DofVectorField<L, W> (&fields)[N], L& out) {
  for (const auto& f : fields) (out.*f.lcm).assign((in.*f.wire).begin(), (in.*f.wire).begin() + in.h.num_dof);
}

}  // namespace

Reject decode_validate(const void* data, int size, std::int64_t now_us, const ValidationParams& p,
                       SequenceTracker& seq, WireLeaderState& out) {
  return decode_validate_vectors<phaselead_lcm::lcmt_leader_state>(data, size, now_us, p, seq, out, kLeaderStateFields);
}

Reject decode_validate(const void* data, int size, std::int64_t now_us, const ValidationParams& p,
                       SequenceTracker& seq, WireFollowerForce& out) {
  return decode_validate_vectors<phaselead_lcm::lcmt_follower_force>(data, size, now_us, p, seq, out,
                                                                     kFollowerForceFields);
}

Reject decode_validate(const void* data, int size, std::int64_t now_us, const ValidationParams& p,
                       SequenceTracker& seq, WireFollowerWeights& out) {
  phaselead_lcm::lcmt_follower_weights m;
  PHASELEAD_CHECK(decode(data, size, m));
  PHASELEAD_CHECK(header_checks(m, now_us, p));
  if (m.num_weights != p.num_weights || m.num_weights < 1 || m.num_weights > kWireMaxWeights)
    return Reject::wrong_size;
  for (const auto& row : m.weights) PHASELEAD_CHECK(values(row, p.max_abs_weight));
  PHASELEAD_CHECK(values(m.force, p.max_abs_force_n));
  PHASELEAD_CHECK(seq.check(m.instance_id, m.seq, m.utime));
  fill_header(m, now_us, out);
  out.num_weights = m.num_weights;
  for (int i = 0; i < m.num_dof; ++i) {
    for (int k = 0; k < m.num_weights; ++k) out.weights[i * kWireMaxWeights + k] = m.weights[i][k];
    out.force[i] = m.force[i];
  }
  return Reject::accepted;
}

template <class W, class L>
static void header_to_lcm(const W& in, std::int64_t hash, L& out) {
  out.utime = in.h.utime;
  out.seq = in.h.seq;
  out.config_hash = hash;
  out.tick = in.h.tick;
  out.instance_id = in.h.instance_id;
  out.num_dof = in.h.num_dof;
}

void to_lcm(const WireLeaderState& in, std::int64_t hash, phaselead_lcm::lcmt_leader_state& out) {
  header_to_lcm(in, hash, out);
  vectors_to_lcm(in, kLeaderStateFields, out);
}
void to_lcm(const WireFollowerForce& in, std::int64_t hash, phaselead_lcm::lcmt_follower_force& out) {
  header_to_lcm(in, hash, out);
  vectors_to_lcm(in, kFollowerForceFields, out);
}
void to_lcm(const WireFollowerWeights& in, std::int64_t hash, phaselead_lcm::lcmt_follower_weights& out) {
  header_to_lcm(in, hash, out);
  out.num_weights = in.num_weights;
  out.weights.resize(in.h.num_dof);
  for (int i = 0; i < in.h.num_dof; ++i)
    out.weights[i].assign(in.weights.begin() + i * kWireMaxWeights,
                          in.weights.begin() + i * kWireMaxWeights + in.num_weights);
  out.force.assign(in.force.begin(), in.force.begin() + in.h.num_dof);
}

}  // namespace phaselead::tools
