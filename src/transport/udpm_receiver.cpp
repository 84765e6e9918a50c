#include "transport/udpm_receiver.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <netinet/in.h>
#include <unistd.h>

#include <stdexcept>

namespace phaselead::tools {

namespace {

[[noreturn]] void fail(const std::string& step) {
  throw std::runtime_error("udpm receive socket: " + step + " failed: " + std::strerror(errno));
}

}  // namespace

DatagramBatch::DatagramBatch()
    : storage_(std::make_unique<unsigned char[]>(static_cast<std::size_t>(kBatch) * kMaxDatagram)) {
  for (int i = 0; i < kBatch; ++i) {
    const auto k = static_cast<std::size_t>(i);
    iov_[k] = {storage_.get() + k * kMaxDatagram, kMaxDatagram};
    messages_[k].msg_hdr.msg_iov = &iov_[k];
    messages_[k].msg_hdr.msg_iovlen = 1;
    messages_[k].msg_hdr.msg_name = &sources_[k];
  }
}

int DatagramBatch::receive(int fd) noexcept {
  for (auto& m : messages_) m.msg_len = 0, m.msg_hdr.msg_namelen = sizeof(sockaddr_in);
  const int n = ::recvmmsg(fd, messages_.data(), kBatch, MSG_DONTWAIT, nullptr);
  return n < 0 ? 0 : n;  // EAGAIN: empty; any other error shows as silence, as with LCM
}

UdpmReceiver::UdpmReceiver(const UdpmGroup& group) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) fail("socket()");
  try {
    const int one = 1, zero = 0;
    if (::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one)) != 0) fail("SO_REUSEADDR");
    if (group.recv_buf_bytes > 0) {
      const int want = static_cast<int>(group.recv_buf_bytes);
      if (::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &want, sizeof(want)) != 0) fail("SO_RCVBUF");
    }
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_ANY);
    addr.sin_port = htons(static_cast<std::uint16_t>(group.port));
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0)
      fail("bind() to port " + std::to_string(group.port));
    ip_mreq mreq{};
    inet_pton(AF_INET, group.address.c_str(), &mreq.imr_multiaddr);
    mreq.imr_interface.s_addr = htonl(INADDR_ANY);
    if (::setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof(mreq)) != 0)
      fail("joining " + group.address + " (no multicast route? try: ip route add 224.0.0.0/4 dev lo)");
    // Only the group joined here, not every group some other socket of this host joined on the port.
    ::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_ALL, &zero, sizeof(zero));
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

UdpmReceiver::~UdpmReceiver() {
  if (fd_ >= 0) ::close(fd_);
}

int UdpmReceiver::granted_recv_buf() const noexcept {
  int buf = -1;
  socklen_t len = sizeof(buf);
  return ::getsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buf, &len) == 0 ? buf : -1;
}

}  // namespace phaselead::tools
