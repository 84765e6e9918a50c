// The channel -> multicast group table: every process derives the same ports from one --lcm-url;
// and the receive path of a group (batched reads, sorting by the LCM header in place).
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <unistd.h>

#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "transport/channel_groups.hpp"
#include "transport/udpm_receiver.hpp"

using namespace phaselead::tools;

TEST(ChannelGroups, EachDataDirectionHasItsOwnPortAndControlStaysOnTheBase) {
  const std::string base = "udpm://239.255.76.67:7667?ttl=0";
  auto url = [&](const char* ch) { return direction_url(base, direction_of("PHASELEAD_", ch), LcmGroups::per_direction); };
  EXPECT_EQ(url("PHASELEAD_SESSION"), "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=2097152");
  EXPECT_EQ(url("PHASELEAD_TIMESYNC"), url("PHASELEAD_SESSION"));
  EXPECT_EQ(url("PHASELEAD_LEADER_LOG"), url("PHASELEAD_SESSION"));
  EXPECT_EQ(url("PHASELEAD_LEADER_STATE"), "udpm://239.255.76.67:7668?ttl=0&recv_buf_size=2097152");
  EXPECT_EQ(url("PHASELEAD_LEADER_STATE_DELAYED"), "udpm://239.255.76.67:7669?ttl=0&recv_buf_size=2097152");
  EXPECT_EQ(url("PHASELEAD_FOLLOWER_FORCE"), "udpm://239.255.76.67:7670?ttl=0&recv_buf_size=2097152");
  EXPECT_EQ(url("PHASELEAD_FOLLOWER_WEIGHTS"), url("PHASELEAD_FOLLOWER_FORCE"));
  EXPECT_EQ(url("PHASELEAD_FOLLOWER_FORCE_DELAYED"), "udpm://239.255.76.67:7671?ttl=0&recv_buf_size=2097152");
  EXPECT_EQ(url("PHASELEAD_FOLLOWER_WEIGHTS_DELAYED"), url("PHASELEAD_FOLLOWER_FORCE_DELAYED"));
  std::set<std::string> all;
  for (int d = 0; d < kLcmDirectionCount; ++d)
    all.insert(direction_url(base, static_cast<LcmDirection>(d), LcmGroups::per_direction));
  EXPECT_EQ(all.size(), static_cast<std::size_t>(kLcmDirectionCount));
  // Another prefix: its own channels map, a foreign one is control.
  EXPECT_EQ(direction_of("X_", "X_LEADER_STATE"), LcmDirection::leader_to_shim);
  EXPECT_EQ(direction_of("X_", "PHASELEAD_LEADER_STATE"), LcmDirection::control);
}

TEST(ChannelGroups, SharedOtherProvidersAndExplicitBufferKeepTheUrl) {
  EXPECT_EQ(direction_url("udpm://239.255.76.67:7667?ttl=0", LcmDirection::shim_to_leader, LcmGroups::shared),
            "udpm://239.255.76.67:7667?ttl=0");
  EXPECT_EQ(direction_url("memq://", LcmDirection::shim_to_leader, LcmGroups::per_direction), "memq://");
  EXPECT_FALSE(splits_directions("memq://", LcmGroups::per_direction));
  EXPECT_EQ(direction_url("udpm://239.255.76.68:7000?recv_buf_size=65536", LcmDirection::leader_to_shim,
                          LcmGroups::per_direction),
            "udpm://239.255.76.68:7001?recv_buf_size=65536");
  EXPECT_EQ(direction_url("udpm://", LcmDirection::leader_to_shim, LcmGroups::per_direction),
            "udpm://239.255.76.67:7668?recv_buf_size=2097152");
}

TEST(ChannelGroups, PortsThatDoNotFitAreRefused) {
  EXPECT_THROW(direction_url("udpm://239.255.76.67:65533", LcmDirection::control, LcmGroups::per_direction),
               std::invalid_argument);
  EXPECT_THROW(direction_url("udpm://239.255.76.67:76x7", LcmDirection::control, LcmGroups::per_direction),
               std::invalid_argument);
  EXPECT_NO_THROW(direction_url("udpm://239.255.76.67:65531", LcmDirection::shim_to_leader, LcmGroups::per_direction));
}

// ---- The udpm receive path (transport/udpm_receiver.hpp) ----

TEST(UdpmReceiver, ParsesTheGroupOfAUdpmUrlAndRejectsBadOnes) {
  const auto g = parse_udpm_url("udpm://239.255.76.68:7001?ttl=0&recv_buf_size=65536");
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->address, "239.255.76.68");
  EXPECT_EQ(g->port, 7001);
  EXPECT_EQ(g->recv_buf_bytes, 65536);
  const auto d = parse_udpm_url("udpm://");
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->address, "239.255.76.67");
  EXPECT_EQ(d->port, 7667);
  EXPECT_EQ(d->recv_buf_bytes, 0);
  EXPECT_FALSE(parse_udpm_url("memq://").has_value());
  EXPECT_FALSE(parse_udpm_url("file:///tmp/x.lcmlog").has_value());
  EXPECT_THROW(parse_udpm_url("udpm://239.255.76.67:70000"), std::invalid_argument);
  EXPECT_THROW(parse_udpm_url("udpm://239.255.76.67:x"), std::invalid_argument);
  EXPECT_THROW(parse_udpm_url("udpm://239.255.76.67:7667?recv_buf_size=-1"), std::invalid_argument);
  EXPECT_THROW(parse_udpm_url("udpm://239.255.76.67:7667?recv_buf_size=1e6"), std::invalid_argument);
  EXPECT_THROW(parse_udpm_url("udpm://10.0.0.1:7667"), std::invalid_argument);  // not multicast
}

namespace {
std::vector<unsigned char> lcm_short_message(const std::string& channel, const std::string& payload) {
  std::vector<unsigned char> d = {'L', 'C', '0', '2', 0, 0, 0, 7};
  d.insert(d.end(), channel.begin(), channel.end());
  d.push_back(0);
  d.insert(d.end(), payload.begin(), payload.end());
  return d;
}
}  // namespace

TEST(UdpmReceiver, SortsDatagramsByTheirLcmHeaderInPlace) {
  const auto m = lcm_short_message("PHASELEAD_FOLLOWER_FORCE", "abc");
  const LcmDatagram d = sort_lcm_datagram(m.data(), m.size());
  ASSERT_EQ(d.kind, LcmDatagram::Kind::message);
  EXPECT_EQ(d.channel, "PHASELEAD_FOLLOWER_FORCE");
  EXPECT_EQ(d.size, 3);
  EXPECT_EQ(d.payload, m.data() + m.size() - 3);  // no copy
  EXPECT_EQ(sort_lcm_datagram(lcm_short_message("C", "").data(), 10).size, 0);
  auto not_lcm = [](std::vector<unsigned char> v) {
    return sort_lcm_datagram(v.data(), v.size()).kind == LcmDatagram::Kind::not_lcm;
  };
  EXPECT_TRUE(not_lcm({'L', 'C', '0', '3', 0, 0, 0, 1, 'C', 0, 1}));  // a fragment
  EXPECT_TRUE(not_lcm({'X', 'C', '0', '2', 0, 0, 0, 1, 'C', 0, 1}));  // wrong magic
  EXPECT_TRUE(not_lcm({'L', 'C', '0', '2', 0, 0, 0, 1}));             // header only
  EXPECT_TRUE(not_lcm({'L', 'C', '0', '2', 0, 0, 0, 1, 0, 1}));       // empty channel name
  EXPECT_TRUE(not_lcm({'L', 'C', '0', '2', 0, 0, 0, 1, 'C', 'D'}));   // no terminator
  EXPECT_TRUE(not_lcm(lcm_short_message(std::string(64, 'C'), "x")));  // name over 63 characters
  EXPECT_FALSE(not_lcm(lcm_short_message(std::string(63, 'C'), "x")));
}

TEST(UdpmReceiver, ABatchReadsEveryQueuedDatagramWithoutAllocating) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_DGRAM, 0, sv), 0);
  DatagramBatch batch;
  EXPECT_EQ(batch.receive(sv[1]), 0);  // nothing queued: returns at once
  const int n = DatagramBatch::kBatch + 3;
  for (int i = 0; i < n; ++i) {
    const auto m = lcm_short_message("CH" + std::to_string(i), std::string(static_cast<std::size_t>(i), 'x'));
    ASSERT_EQ(::send(sv[0], m.data(), m.size(), 0), static_cast<ssize_t>(m.size()));
  }
  int first = 0, second = 0;
  PHASELEAD_EXPECT_NO_ALLOC(first = batch.receive(sv[1]));
  EXPECT_EQ(first, DatagramBatch::kBatch);
  const LcmDatagram d5 = sort_lcm_datagram(batch.data(5), batch.size(5));
  EXPECT_EQ(d5.channel, "CH5");
  EXPECT_EQ(d5.size, 5);
  PHASELEAD_EXPECT_NO_ALLOC(second = batch.receive(sv[1]));
  EXPECT_EQ(second, 3);
  EXPECT_EQ(sort_lcm_datagram(batch.data(2), batch.size(2)).channel, "CH" + std::to_string(n - 1));
  ::close(sv[0]);
  ::close(sv[1]);
}

TEST(UdpmReceiver, FloodModeOnlyAboveTheFloodRate) {
  FloodPause p;
  p.count(FloodPause::kDatagramsPerMs);  // at the limit over the first millisecond: no flood
  EXPECT_FALSE(p.flooding(1000));
  p.count(FloodPause::kDatagramsPerMs + 1);
  EXPECT_FALSE(p.flooding(1500));  // the window is not over yet
  EXPECT_TRUE(p.flooding(2000));   // over the rate: a flood
  EXPECT_TRUE(p.flooding(2500));   // stays for the next window
  EXPECT_FALSE(p.flooding(3000));  // a quiet millisecond ends it
  p.count(FloodPause::kDatagramsPerMs * 3);
  EXPECT_FALSE(p.flooding(6000));  // the same count spread over 3 ms is the normal rate
}
