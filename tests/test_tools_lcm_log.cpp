// Decodes an lcm-logger log recorded during a distributed run (path in $PHASELEAD_LCM_LOG, set
// by tests/distributed_integration.sh lcm_logger) with the generated types: every event on a
// phaselead channel must decode completely, and every message type must be present.
// ctest: driven by tests/distributed_integration.sh (distributed.lcm_logger), not discovered alone.
#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>

#include <cstdlib>
#include <map>
#include <string>

#include "phaselead_lcm/lcmt_follower_force.hpp"
#include "phaselead_lcm/lcmt_follower_weights.hpp"
#include "phaselead_lcm/lcmt_leader_state.hpp"
#include "phaselead_lcm/lcmt_session.hpp"

template <class M>
bool decodes(const lcm::LogEvent* e) {
  M m;
  return m.decode(e->data, 0, e->datalen) == e->datalen;
}

TEST(LcmLog, DecodesWithGeneratedTypes) {
  const char* path = std::getenv("PHASELEAD_LCM_LOG");
  ASSERT_NE(path, nullptr) << "PHASELEAD_LCM_LOG not set (run by distributed_integration.sh lcm_logger)";
  lcm::LogFile log(path, "r");
  ASSERT_TRUE(log.good()) << path;
  std::map<std::string, int> ok, bad;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    const std::string& ch = e->channel;
    bool d = false;
    if (ch.rfind("PHASELEAD_LEADER_STATE", 0) == 0) d = decodes<phaselead_lcm::lcmt_leader_state>(e);
    else if (ch.rfind("PHASELEAD_FOLLOWER_FORCE", 0) == 0) d = decodes<phaselead_lcm::lcmt_follower_force>(e);
    else if (ch.rfind("PHASELEAD_FOLLOWER_WEIGHTS", 0) == 0) d = decodes<phaselead_lcm::lcmt_follower_weights>(e);
    else if (ch == "PHASELEAD_SESSION") d = decodes<phaselead_lcm::lcmt_session>(e);
    else continue;
    (d ? ok : bad)[ch]++;
  }
  for (const auto& [ch, n] : ok) std::printf("%-36s %d decoded\n", ch.c_str(), n);
  EXPECT_TRUE(bad.empty());
  for (const char* ch : {"PHASELEAD_LEADER_STATE", "PHASELEAD_LEADER_STATE_DELAYED", "PHASELEAD_FOLLOWER_FORCE",
                         "PHASELEAD_FOLLOWER_FORCE_DELAYED"})
    EXPECT_GT(ok[ch], 1000) << ch;  // 1 kHz for 3 s
  EXPECT_GT(ok["PHASELEAD_SESSION"], 10);  // 10 Hz heartbeats
}
