#include "transport/channel_groups.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>

#include <charconv>
#include <stdexcept>

namespace phaselead::tools {

namespace {
constexpr const char* kUdpm = "udpm://";

template <class Int>
bool parse_int(std::string_view s, Int& out) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc{} && end == s.data() + s.size();
}

}  // namespace

LcmDirection direction_of(std::string_view prefix, std::string_view channel) noexcept {
  if (channel.substr(0, prefix.size()) != prefix) return LcmDirection::control;
  const std::string_view name = channel.substr(prefix.size());
  if (name == "LEADER_STATE") return LcmDirection::leader_to_shim;
  if (name == "LEADER_STATE_DELAYED") return LcmDirection::shim_to_follower;
  if (name == "FOLLOWER_FORCE" || name == "FOLLOWER_WEIGHTS") return LcmDirection::follower_to_shim;
  if (name == "FOLLOWER_FORCE_DELAYED" || name == "FOLLOWER_WEIGHTS_DELAYED") return LcmDirection::shim_to_leader;
  return LcmDirection::control;
}

bool splits_directions(const std::string& base_url, LcmGroups groups) {
  return groups == LcmGroups::per_direction && base_url.compare(0, 7, kUdpm) == 0;
}

std::string direction_url(const std::string& base_url, LcmDirection d, LcmGroups groups) {
  if (!splits_directions(base_url, groups)) return base_url;
  const UdpmGroup g = *parse_udpm_url(base_url);  // address and port checked there
  if (g.port + kLcmDirectionCount - 1 > 65535)
    throw std::invalid_argument("--lcm-url '" + base_url + "': port + " + std::to_string(kLcmDirectionCount - 1) +
                                " (the per-direction groups) passes 65535");
  const std::size_t q = base_url.find('?');
  std::string opts = q == std::string::npos ? "" : base_url.substr(q + 1);
  if (("&" + opts).find("&recv_buf_size=") == std::string::npos)
    opts += (opts.empty() ? "" : "&") + std::string("recv_buf_size=") + std::to_string(kRecvBufBytes);
  return kUdpm + g.address + ":" + std::to_string(g.port + static_cast<int>(d)) + "?" + opts;
}

std::optional<UdpmGroup> parse_udpm_url(const std::string& url) {
  constexpr std::string_view kScheme = "udpm://";
  if (url.compare(0, kScheme.size(), kScheme) != 0) return std::nullopt;
  UdpmGroup g;
  const std::string_view rest = std::string_view(url).substr(kScheme.size());
  const std::size_t q = rest.find('?');
  const std::string_view hostport = rest.substr(0, q);
  const std::size_t colon = hostport.rfind(':');
  if (const std::string_view a = hostport.substr(0, colon); !a.empty()) g.address = std::string(a);
  if (colon != std::string_view::npos && (!parse_int(hostport.substr(colon + 1), g.port) || g.port < 1 || g.port > 65535))
    throw std::invalid_argument("LCM URL '" + url + "': the port is not a number in 1..65535");
  std::string_view opts = q == std::string_view::npos ? std::string_view{} : rest.substr(q + 1);
  while (!opts.empty()) {
    const std::size_t amp = opts.find('&');
    const std::string_view kv = opts.substr(0, amp);
    opts = amp == std::string_view::npos ? std::string_view{} : opts.substr(amp + 1);
    constexpr std::string_view kBuf = "recv_buf_size=";
    if (kv.substr(0, kBuf.size()) != kBuf) continue;  // ttl= and the rest concern the sender
    if (!parse_int(kv.substr(kBuf.size()), g.recv_buf_bytes) || g.recv_buf_bytes < 1 || g.recv_buf_bytes > (1 << 30))
      throw std::invalid_argument("LCM URL '" + url + "': recv_buf_size is not a byte count in 1..2^30");
  }
  in_addr a{};
  if (inet_pton(AF_INET, g.address.c_str(), &a) != 1 || !IN_MULTICAST(ntohl(a.s_addr)))
    throw std::invalid_argument("LCM URL '" + url + "': '" + g.address + "' is not an IPv4 multicast address");
  return g;
}

}  // namespace phaselead::tools
