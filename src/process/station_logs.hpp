#pragma once
// The station processes' logs: one CSV row per tick (leader.csv / follower.csv, columns named in
// the header line; delays in s, -1 = none yet) and the leader's stale episodes for its statistics.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "process/station_runtime.hpp"

namespace phaselead::tools {

void write_leader_csv(const std::string& path, const std::vector<LeaderLogRow>& rows, std::int64_t n);
void write_follower_csv(const std::string& path, const std::vector<FollowerLogRow>& rows, std::int64_t n);
/// Stale episodes of the leader from its log: when the input went stale, when the reflected
/// force reached zero (safe state), when fresh input returned.
nlohmann::json stale_episodes(const std::vector<LeaderLogRow>& rows, std::int64_t n);
/// One episode of stale_episodes() in words: when the input went stale, when the force reached
/// zero, when data was fresh again and how long that took.
std::string describe_stale_episode(const nlohmann::json& episode);
/// Publishes a station's CSV log on LCM (transport/station_log_messages.hpp, for lcm-logger
/// recordings) when the tools can read it back (at most kMaxCsvBytes: a longer session's log,
/// about 0.9 GB per hour for the leader, stays in the file). Returns "" when published, else why not.
std::string publish_log_file(LcmComm& comm, bool leader, const std::string& path, std::int64_t config_hash,
                             std::int64_t instance_id);

}  // namespace phaselead::tools
