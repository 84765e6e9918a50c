#include "transport/udp_bridge.hpp"

#include "transport/lcm_comm.hpp"
#include "transport/udpm_receiver.hpp"

#include <arpa/inet.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace phaselead::tools {

namespace {
constexpr char kMagic[4] = {'P', 'L', 'B', '1'};
constexpr std::size_t kEchoRing = 1024;

std::uint64_t hash_message(const std::string& channel, const void* data, int size) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const unsigned char* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) { h ^= p[i]; h *= 1099511628211ull; }
  };
  mix(reinterpret_cast<const unsigned char*>(channel.data()), channel.size());
  mix(static_cast<const unsigned char*>(data), static_cast<std::size_t>(size));
  return h | 1;  // never 0 (0 = empty ring slot)
}
}  // namespace

sockaddr_in parse_udp_endpoint(const std::string& s) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos) throw std::invalid_argument("bridge endpoint '" + s + "': expected address:port");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  if (inet_pton(AF_INET, s.substr(0, colon).c_str(), &a.sin_addr) != 1)
    throw std::invalid_argument("bridge endpoint '" + s + "': not an IPv4 address");
  const std::string port = s.substr(colon + 1);
  char* end = nullptr;
  const long v = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end != '\0' || v < 1 || v > 65535)
    throw std::invalid_argument("bridge endpoint '" + s + "': port must be 1..65535");
  a.sin_port = htons(static_cast<std::uint16_t>(v));
  return a;
}

UdpBridge::UdpBridge(LcmComm& comm, UdpBridgeParams params, RemoteHandler on_remote)
    : comm_(comm), p_(std::move(params)), on_remote_(std::move(on_remote)), echoes_(kEchoRing, 0) {
  const sockaddr_in local = parse_udp_endpoint(p_.listen);
  peer_ = parse_udp_endpoint(p_.peer);
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("bridge: socket: ") + std::strerror(errno));
  const int buf = 4 << 20;
  ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buf, sizeof(buf));
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&local), sizeof(local)) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error("bridge: cannot listen on " + p_.listen + ": " + err);
  }
  // Connected to the peer: the kernel delivers only the peer's address and port to this socket
  // and drops anything else before it takes receive-buffer space (the source check below stays
  // for the record). Until the peer listens, sends may fail (ICMP unreachable): counted.
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&peer_), sizeof(peer_)) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error("bridge: cannot connect to " + p_.peer + ": " + err);
  }
  for (const auto& ch : p_.forward)
    comm_.subscribe_raw(ch, [this, ch](const void* d, int n) { forward(ch, d, n); });
}

UdpBridge::~UdpBridge() {
  stop();
  if (fd_ >= 0) ::close(fd_);
}

bool UdpBridge::take_echo(std::uint64_t h) {
  std::lock_guard lk(echo_mu_);
  auto it = std::find(echoes_.begin(), echoes_.end(), h);
  if (it == echoes_.end()) return false;
  *it = 0;
  return true;
}

// Comm thread: a local message on a forwarded channel.
void UdpBridge::forward(const std::string& channel, const void* data, int size) {
  if (take_echo(hash_message(channel, data, size))) {
    echoes_suppressed_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const std::size_t n = 5 + channel.size() + static_cast<std::size_t>(size);
  if (channel.size() > 255 || n > static_cast<std::size_t>(kMaxDatagram)) {
    too_large_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  thread_local std::vector<unsigned char> buf;
  buf.resize(n);
  std::memcpy(buf.data(), kMagic, 4);
  buf[4] = static_cast<unsigned char>(channel.size());
  std::memcpy(buf.data() + 5, channel.data(), channel.size());
  std::memcpy(buf.data() + 5 + channel.size(), data, static_cast<std::size_t>(size));
  const ssize_t r = ::send(fd_, buf.data(), n, 0);
  if (r == static_cast<ssize_t>(n)) sent_.fetch_add(1, std::memory_order_relaxed);
  else send_errors_.fetch_add(1, std::memory_order_relaxed);
}

void UdpBridge::republish(const std::string& channel, const void* data, int size) {
  {
    std::lock_guard lk(echo_mu_);
    echoes_[echo_head_] = hash_message(channel, data, size);
    echo_head_ = (echo_head_ + 1) % echoes_.size();
  }
  comm_.publish_raw(channel, data, static_cast<unsigned>(size));
}

void UdpBridge::start() {
  stop_ = false;
  rx_ = std::thread([this] { receive_loop(); });
}

void UdpBridge::stop() {
  stop_ = true;
  if (rx_.joinable()) rx_.join();
}

void UdpBridge::receive_loop() {
  DatagramBatch batch;  // batched reads and the flood pause, as for the udpm groups (udpm_receiver.hpp)
  FloodPause flood;
  std::string channel;
  pollfd p{fd_, POLLIN, 0};
  while (!stop_.load(std::memory_order_relaxed)) {
    flood.before_wait(now_utime());
    if (::poll(&p, 1, 50) <= 0) continue;
    const int got = batch.receive(fd_);
    flood.count(got);
    received_.fetch_add(static_cast<std::uint64_t>(got), std::memory_order_relaxed);
    for (int i = 0; i < got; ++i) {
      const unsigned char* buf = batch.data(i);
      const auto n = static_cast<ssize_t>(batch.size(i));
      // Only the configured peer, and well-formed frames.
      if (batch.source(i).sin_addr.s_addr != peer_.sin_addr.s_addr || n < 5 || n > kMaxDatagram ||
          std::memcmp(buf, kMagic, 4) != 0 || 5 + static_cast<ssize_t>(buf[4]) > n || buf[4] == 0) {
        malformed_.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      const std::size_t len = buf[4];
      channel.assign(reinterpret_cast<const char*>(buf + 5), len);
      on_remote_(channel, buf + 5 + len, static_cast<int>(n - 5 - static_cast<ssize_t>(len)));
    }
  }
}

nlohmann::json UdpBridge::statistics() const {
  return {{"listen", p_.listen}, {"peer", p_.peer}, {"forwarded_channels", p_.forward},
          {"sent", sent_.load()}, {"send_errors", send_errors_.load()}, {"received", received_.load()},
          {"malformed", malformed_.load()}, {"echoes_suppressed", echoes_suppressed_.load()},
          {"too_large", too_large_.load()}};
}

}  // namespace phaselead::tools
