#pragma once
// Which LCM multicast group (udpm port) carries which channel.
//
// Why: with one group every socket receives every channel, so junk aimed at any channel costs
// every process its receive buffer and CPU (a 50 000 packet/s flood dropped ~16 % of the real
// data of all three processes). Per direction, a process's data socket hears only what it
// consumes; the kernel discards packets for ports nobody bound before any process sees them.
//
// One configuration, so the processes agree: the --lcm-url is the base; each direction is the
// same address at a fixed port offset (the table below). Channels not in the table (session,
// time transfer, link status, station logs) stay on the base port, which every process consumes.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "phaselead/detail/enum_names.hpp"

namespace phaselead::tools {

/// --lcm-groups: how channels map onto multicast groups.
enum class LcmGroups {
  per_direction,  ///< one port per data direction (the table below), control on the base port
  shared,         ///< every channel on the base URL (LCM's usual single group)
};
inline constexpr detail::EnumNames<LcmGroups, 2> kLcmGroupsNames{{
    {LcmGroups::per_direction, "per-direction"}, {LcmGroups::shared, "shared"}}};

/// Port offsets from the base URL's port, one per direction of the data.
enum class LcmDirection : int {
  control = 0,           ///< SESSION, TIMESYNC, LINK_STATUS, station logs: every process
  leader_to_shim = 1,    ///< LEADER_STATE: the netshim
  shim_to_follower = 2,  ///< LEADER_STATE_DELAYED: the follower
  follower_to_shim = 3,  ///< FOLLOWER_FORCE, FOLLOWER_WEIGHTS: the netshim
  shim_to_leader = 4,    ///< FOLLOWER_FORCE_DELAYED, FOLLOWER_WEIGHTS_DELAYED: the leader
};
inline constexpr int kLcmDirectionCount = 5;

/// Kernel receive buffer asked for on every phaselead udpm socket (LCM's recv_buf_size) unless
/// the URL names one: a 100 ms stall of a comm thread at 2 kHz inbound (force + weights) is 200
/// datagrams of up to a few KiB of kernel memory each. Capped by net.core.rmem_max.
inline constexpr std::int64_t kRecvBufBytes = 2 * 1024 * 1024;

/// The direction of `channel` (full name, `prefix` + base name). No allocation (publish paths).
LcmDirection direction_of(std::string_view prefix, std::string_view channel) noexcept;

/// What a udpm URL names: udpm://ADDRESS:PORT?recv_buf_size=BYTES&... (LCM's syntax).
struct UdpmGroup {
  std::string address{"239.255.76.67"};
  int port{7667};
  std::int64_t recv_buf_bytes{0};  ///< 0: the kernel's default
};

/// The group of a udpm:// URL; nullopt for other providers (memq://, file://). Throws
/// std::invalid_argument for a udpm URL with a bad port or receive buffer size.
std::optional<UdpmGroup> parse_udpm_url(const std::string& url);

/// The URL of direction `d` for the base URL: udpm://ADDR:PORT?OPTS -> udpm://ADDR:(PORT+d)?OPTS,
/// with recv_buf_size added unless given. Other providers (memq://, file://) and
/// LcmGroups::shared: the base URL for every direction. Throws std::invalid_argument for a
/// udpm URL whose port is not a number or whose last direction would pass 65535.
std::string direction_url(const std::string& base_url, LcmDirection d, LcmGroups groups);

/// True when `base_url` is split into directions at all (udpm and per_direction).
bool splits_directions(const std::string& base_url, LcmGroups groups);

}  // namespace phaselead::tools
