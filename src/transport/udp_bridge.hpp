#pragma once
// Bridge mode of phaselead-netshim: carries LCM channels between two sites over unicast UDP,
// for networks where multicast does not route (the paper's delays are WAN delays). One endpoint
// per site: it forwards the named local channels to the peer endpoint, and hands what the peer
// sends to a callback (the netshim applies the delay model to data arriving at its site, and
// republishes session / time-transfer / link-status messages as they are).
//
// Datagram: "PLB1" | u8 channel-name length | name | LCM payload. Messages this endpoint
// republished on its own LCM come back through its subscription (multicast loopback): their
// hashes are remembered briefly and such echoes are not sent back (no ping-pong).
// Threads: LCM callbacks (comm thread) send; one receive thread calls the callback.
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <netinet/in.h>

#include "phaselead/detail/enum_names.hpp"
#include "transport/lcm_comm.hpp"

namespace phaselead::tools {

/// "a.b.c.d:port" → sockaddr (IPv4 literal, no name lookup). Throws std::invalid_argument.
sockaddr_in parse_udp_endpoint(const std::string& s);

/// phaselead-netshim --site: the site whose raw data a bridge endpoint forwards to the peer.
enum class BridgeSite { leader, follower };
inline constexpr detail::EnumNames<BridgeSite, 2> kBridgeSiteNames{{
    {BridgeSite::leader, "leader"}, {BridgeSite::follower, "follower"}}};

struct UdpBridgeParams {
  std::string listen;                 ///< local address:port to receive on
  std::string peer;                   ///< the other endpoint's address:port
  std::vector<std::string> forward;   ///< local channels (full names) sent to the peer
};

class UdpBridge {
 public:
  using RemoteHandler = std::function<void(const std::string& channel, const void* data, int size)>;
  static constexpr int kMaxDatagram = 65000;

  /// Binds the socket and subscribes the forwarded channels on `comm` (before comm.start()).
  UdpBridge(LcmComm& comm, UdpBridgeParams params, RemoteHandler on_remote);
  ~UdpBridge();
  UdpBridge(const UdpBridge&) = delete;
  UdpBridge& operator=(const UdpBridge&) = delete;

  /// Publishes a peer's message on the local LCM (marking it so its echo is not sent back).
  void republish(const std::string& channel, const void* data, int size);
  void start();
  void stop();
  nlohmann::json statistics() const;

 private:
  void forward(const std::string& channel, const void* data, int size);
  void receive_loop();
  bool take_echo(std::uint64_t h);

  LcmComm& comm_;
  UdpBridgeParams p_;
  RemoteHandler on_remote_;
  int fd_{-1};
  sockaddr_in peer_{};
  std::thread rx_;
  std::atomic<bool> stop_{false};
  std::mutex echo_mu_;
  std::vector<std::uint64_t> echoes_;  ///< ring of hashes of republished messages
  std::size_t echo_head_{0};
  std::atomic<std::uint64_t> sent_{0}, send_errors_{0}, received_{0}, malformed_{0}, echoes_suppressed_{0},
      too_large_{0};
};

}  // namespace phaselead::tools
