// Test helper for the hostile-traffic integration tests (tests/distributed_hostile.sh,
// hostile_* cases): a fourth process on the network that knows everything public — the message
// types, the configuration hash and instance ids it sniffs in clear, the key id — but not the
// session key. It never runs outside a test's private network namespace.
//   hostile_publisher forge-force --channel CH [--newtons 30] [--seconds 3] [--rate 1000]
//   hostile_publisher forge-done [--count 3]
//   hostile_publisher far-future --channel CH --ahead-s 25 [--ahead-s 1000 ...]
//   hostile_publisher flood --channel CH [--rate 50000] [--seconds 3]
// Prints one line: what it published.
#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "phaselead_lcm/lcmt_follower_force.hpp"
#include "phaselead_lcm/lcmt_leader_state.hpp"
#include "phaselead_lcm/lcmt_session.hpp"
#include "transport/lcm_comm.hpp"

using namespace phaselead::tools;

namespace {

constexpr std::size_t kTrailer = 20;  // key_id + auth_tag, the last bytes of every message

/// Waits for the first message on `channel` that decodes as L (and satisfies `want`).
template <class L, class Want>
L sniff(lcm::LCM& lcm, const std::string& channel, Want want) {
  struct Ctx {
    bool got = false;
    L m;
    Want want;
  } ctx{false, {}, want};
  auto* sub = lcm.subscribeFunction<Ctx*>(
      channel,
      [](const lcm::ReceiveBuffer* rb, const std::string&, Ctx* c) {
        L m;
        if (!c->got && m.decode(rb->data, 0, static_cast<int>(rb->data_size)) == static_cast<int>(rb->data_size) &&
            c->want(m)) {
          c->m = m;
          c->got = true;
        }
      },
      &ctx);
  const std::int64_t until = now_utime() + 10'000'000;
  while (!ctx.got && now_utime() < until) lcm.handleTimeout(100);
  lcm.unsubscribe(sub);
  if (!ctx.got) throw std::runtime_error("no message seen on " + channel);
  return ctx.m;
}

/// Encodes `m`; its trailer carries `key_id` and a made-up tag (the forger has no key).
template <class L>
std::vector<std::uint8_t> forged_bytes(const L& m, std::int32_t key_id, std::mt19937_64& rng) {
  std::vector<std::uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  std::uint8_t* t = b.data() + b.size() - kTrailer;
  for (int i = 0; i < 4; ++i) t[i] = static_cast<std::uint8_t>(static_cast<std::uint32_t>(key_id) >> (24 - 8 * i));
  for (std::size_t i = 4; i < kTrailer; ++i) t[i] = static_cast<std::uint8_t>(rng());
  return b;
}

void pace(std::int64_t start_us, std::int64_t k, double rate) {
  const std::int64_t due = start_us + static_cast<std::int64_t>(static_cast<double>(k) * 1e6 / rate);
  const std::int64_t now = now_utime();
  if (due > now + 200) std::this_thread::sleep_for(std::chrono::microseconds(due - now));
}

int forge_force(lcm::LCM& lcm, const std::string& ch, double newtons, double seconds, double rate) {
  std::mt19937_64 rng(7);
  const auto real = sniff<phaselead_lcm::lcmt_follower_force>(lcm, ch, [](const auto&) { return true; });
  const std::int64_t n = static_cast<std::int64_t>(seconds * rate);
  const std::int64_t t0 = now_utime();
  std::int64_t bad_tag = 0, unsigned_ = 0;
  for (std::int64_t k = 0; k < n; ++k) {
    pace(t0, k, rate);
    auto m = real;
    m.utime = now_utime();
    m.force.assign(m.force.size(), newtons);
    if (k % 2 == 0) {  // the real follower's instance, seq far ahead (the old lock-out), a guessed tag
      m.seq = real.seq + 1'000'000'000'000'000 + k;
      const auto b = forged_bytes(m, m.key_id, rng);
      lcm.publish(ch, b.data(), static_cast<unsigned>(b.size()));
      ++bad_tag;
    } else {  // a new instance id, unsigned (as --insecure would send)
      m.instance_id = real.instance_id ^ 0x5a5a5a5a;
      m.seq = k;
      const auto b = forged_bytes(m, 0, rng);
      std::vector<std::uint8_t> z = b;
      std::memset(z.data() + z.size() - kTrailer, 0, kTrailer);
      lcm.publish(ch, z.data(), static_cast<unsigned>(z.size()));
      ++unsigned_;
    }
  }
  fmt::print("forge-force: {} with a guessed tag, {} unsigned, {} N, on {}\n", bad_tag, unsigned_, newtons, ch);
  return 0;
}

int forge_done(lcm::LCM& lcm, const std::string& ch, int count) {
  std::mt19937_64 rng(11);
  const auto real = sniff<phaselead_lcm::lcmt_session>(
      lcm, ch, [](const phaselead_lcm::lcmt_session& m) { return m.role == phaselead_lcm::lcmt_session::ROLE_LEADER; });
  for (int k = 0; k < count; ++k) {
    auto m = real;
    m.utime = now_utime();
    m.seq = real.seq + 1 + k;
    m.state = phaselead_lcm::lcmt_session::STATE_DONE;
    const auto b = forged_bytes(m, m.key_id, rng);
    lcm.publish(ch, b.data(), static_cast<unsigned>(b.size()));
  }
  fmt::print("forge-done: {} STATE_DONE as leader instance {:x} on {}\n", count, real.instance_id, ch);
  return 0;
}

int far_future(lcm::LCM& lcm, const std::string& ch, const std::vector<double>& ahead) {
  std::mt19937_64 rng(13);
  const auto real = sniff<phaselead_lcm::lcmt_leader_state>(lcm, ch, [](const auto&) { return true; });
  int k = 0;
  for (double a : ahead) {
    auto m = real;
    m.utime = now_utime() + static_cast<std::int64_t>(a * 1e6);
    m.seq = real.seq + 1 + k++;
    auto b = forged_bytes(m, 0, rng);
    std::memset(b.data() + b.size() - kTrailer, 0, kTrailer);  // unsigned (the insecure case)
    lcm.publish(ch, b.data(), static_cast<unsigned>(b.size()));
  }
  fmt::print("far-future: {} packets on {}\n", ahead.size(), ch);
  return 0;
}

int flood(lcm::LCM& lcm, const std::string& ch, double rate, double seconds) {
  std::mt19937_64 rng(17);
  const std::int64_t n = static_cast<std::int64_t>(seconds * rate);
  const std::int64_t t0 = now_utime();
  std::uint8_t junk[52];
  for (std::int64_t k = 0; k < n; ++k) {
    if (k % 64 == 0) pace(t0, k, rate);
    for (auto& x : junk) x = static_cast<std::uint8_t>(rng());
    lcm.publish(ch, junk, sizeof junk);
  }
  fmt::print("flood: {} random 52-byte packets in {:.2f} s on {}\n", n, (now_utime() - t0) * 1e-6, ch);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hostile_publisher: forged and junk traffic for the hostile-traffic tests"};
  std::string ch, url = kDefaultLcmUrl;
  double newtons = 30, seconds = 3, rate = 1000;
  int count = 3;
  std::vector<double> ahead;
  app.add_option("--lcm-url", url, "the base URL of the run (the channel's group is derived from it)");
  bool shared = false;
  app.add_flag("--shared-group", shared, "the run uses --lcm-groups shared (every channel on --lcm-url)");
  auto* ff = app.add_subcommand("forge-force");
  ff->add_option("--channel", ch)->required();
  ff->add_option("--newtons", newtons);
  ff->add_option("--seconds", seconds);
  ff->add_option("--rate", rate);
  auto* fd = app.add_subcommand("forge-done");
  fd->add_option("--count", count);
  auto* fu = app.add_subcommand("far-future");
  fu->add_option("--channel", ch)->required();
  fu->add_option("--ahead-s", ahead)->required();
  auto* fl = app.add_subcommand("flood");
  fl->add_option("--channel", ch)->required();
  fl->add_option("--rate", rate);
  fl->add_option("--seconds", seconds);
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);
  try {
    // Aimed at the group that carries the channel, as the run's processes derive it.
    const std::string target = *fd ? std::string("PHASELEAD_SESSION") : ch;
    url = direction_url(url, direction_of("PHASELEAD_", target), shared ? LcmGroups::shared : LcmGroups::per_direction);
    lcm::LCM lcm(url);
    if (!lcm.good()) throw std::runtime_error("LCM init failed for " + url);
    if (*ff) return forge_force(lcm, ch, newtons, seconds, rate);
    if (*fd) return forge_done(lcm, "PHASELEAD_SESSION", count);
    if (*fu) return far_future(lcm, ch, ahead);
    if (*fl) return flood(lcm, ch, rate, seconds);
  } catch (const std::exception& e) {
    fmt::print(stderr, "hostile_publisher: {}\n", e.what());
    return 1;
  }
  return 2;
}
