#pragma once
// The receive socket of one LCM udpm group, read in batches by the comm thread (lcm_comm.hpp).
//
// Why not LCM's own receive: liblcm 1.3 reads every datagram in a thread of its own, copies it
// into a 200 KB ring (and drops silently when that is full), writes one byte to a pipe per
// datagram for the application to read back, and matches the channel against every
// subscription's regex. Under 50 000 junk datagrams/s aimed at a port a process consumes that
// cost 16-37 % of the real messages (receive buffer overflows). Here one recvmmsg() reads up to
// DatagramBatch::kBatch datagrams, and each is sorted by its header and channel name in place, before any copy
// or decode; what is not addressed to a channel of this process is only counted.
//
// The wire format is LCM's (lcm/udpm_util.h): a short message is the 4-byte magic "LC02", a
// 4-byte sequence number, the NUL-terminated channel name (at most 63 characters) and the
// payload. Fragmented messages ("LC03") are sent by LCM only above 65 499 bytes, which no
// phaselead message reaches; they are counted as not_lcm. Sending stays with LCM.
#include <netinet/in.h>
#include <sys/socket.h>
#include <time.h>
#include <sys/uio.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "transport/channel_groups.hpp"

namespace phaselead::tools {

/// Up to kBatch datagrams read by one recvmmsg(), into buffers preallocated at construction (a
/// receive allocates nothing). Shared by the udpm receiver and the unicast bridge.
class DatagramBatch {
 public:
  static constexpr int kBatch = 16;                  ///< datagrams per recvmmsg()
  static constexpr std::size_t kMaxDatagram = 65536;  ///< larger than any UDP payload

  DatagramBatch();
  DatagramBatch(const DatagramBatch&) = delete;
  DatagramBatch& operator=(const DatagramBatch&) = delete;
  /// One recvmmsg(MSG_DONTWAIT) on `fd`. Returns the count (0 when nothing is queued).
  int receive(int fd) noexcept;
  const unsigned char* data(int i) const noexcept { return storage_.get() + static_cast<std::size_t>(i) * kMaxDatagram; }
  std::size_t size(int i) const noexcept { return messages_[static_cast<std::size_t>(i)].msg_len; }
  /// The sender of datagram i (IPv4).
  const sockaddr_in& source(int i) const noexcept { return sources_[static_cast<std::size_t>(i)]; }

 private:
  std::unique_ptr<unsigned char[]> storage_;  // kBatch * kMaxDatagram
  std::array<iovec, kBatch> iov_{};
  std::array<sockaddr_in, kBatch> sources_{};
  std::array<mmsghdr, kBatch> messages_{};
};

/// Flood mode of a receive thread: above kDatagramsPerMs datagrams read per millisecond (20 000/s,
/// several times what a session's channels carry), the thread pauses kPauseNs before each wait so
/// that the next read finds a batch; waking for every junk datagram would spend the CPU that the
/// 1 kHz loops need. A real message then waits at most that long; at normal rates nothing changes.
class FloodPause {
 public:
  static constexpr int kDatagramsPerMs = 20;
  static constexpr long kPauseNs = 250'000;
  void count(int datagrams) noexcept { window_datagrams_ += datagrams; }
  /// True while the last full millisecond (or more) was a flood; a window ends at `now_us`.
  bool flooding(std::int64_t now_us) noexcept {
    if (now_us - window_start_us_ >= 1000) {
      flooding_ = window_datagrams_ > kDatagramsPerMs * (now_us - window_start_us_) / 1000;
      window_start_us_ = now_us;
      window_datagrams_ = 0;
    }
    return flooding_;
  }
  /// Before each wait: pauses while flooding().
  void before_wait(std::int64_t now_us) noexcept {
    if (flooding(now_us)) {
      const timespec pause{0, kPauseNs};
      ::nanosleep(&pause, nullptr);
    }
  }

 private:
  std::int64_t window_start_us_{0};
  std::int64_t window_datagrams_{0};
  bool flooding_{false};
};

/// One datagram sorted by its LCM header, in place (no copy).
struct LcmDatagram {
  enum class Kind { message, not_lcm };
  Kind kind{Kind::not_lcm};
  std::string_view channel{};
  const unsigned char* payload{nullptr};
  int size{0};
};

/// Reads LCM's short-message header (magic "LC02", sequence number, NUL-terminated channel of
/// 1..63 characters); anything else, fragments included, is not_lcm.
inline LcmDatagram sort_lcm_datagram(const unsigned char* p, std::size_t n) noexcept {
  constexpr unsigned char kMagic[4] = {'L', 'C', '0', '2'};
  constexpr std::size_t kHeader = 8, kMaxChannel = 63;
  if (n <= kHeader || std::memcmp(p, kMagic, 4) != 0) return {};
  const auto* name = reinterpret_cast<const char*>(p + kHeader);
  const std::size_t len = strnlen(name, std::min(n - kHeader, kMaxChannel + 1));
  if (len == 0 || len > kMaxChannel || kHeader + len >= n) return {};  // no terminator, or too long
  const std::size_t off = kHeader + len + 1;
  return {LcmDatagram::Kind::message, std::string_view(name, len), p + off, static_cast<int>(n - off)};
}

/// Counters of one receive socket (read by any thread).
struct UdpmCounters {
  std::atomic<std::uint64_t> datagrams{0};      ///< read from the socket
  std::atomic<std::uint64_t> not_lcm{0};        ///< no LCM short-message header (or a fragment)
  std::atomic<std::uint64_t> other_channel{0};  ///< a channel this process does not consume
};

class UdpmReceiver {
 public:
  /// Binds the group's port (SO_REUSEADDR, as LCM does, so LCM tools can listen beside) and
  /// joins the group. Throws std::runtime_error naming the failed step.
  explicit UdpmReceiver(const UdpmGroup& group);
  ~UdpmReceiver();
  UdpmReceiver(const UdpmReceiver&) = delete;
  UdpmReceiver& operator=(const UdpmReceiver&) = delete;

  int fd() const noexcept { return fd_; }
  /// SO_RCVBUF as the kernel granted it [bytes].
  int granted_recv_buf() const noexcept;
  const UdpmCounters& counters() const noexcept { return counters_; }

  /// Reads what is queued, at most `max_batches` recvmmsg() calls (so a flood cannot keep the
  /// caller from its other work), without blocking. For every LCM short message, calls
  /// `deliver(channel, payload, size)`, which returns false for a channel it does not consume.
  /// Returns the number of datagrams read.
  template <class Deliver>
  int drain(Deliver&& deliver, int max_batches) noexcept {
    int total = 0;
    for (int b = 0; b < max_batches; ++b) {
      const int n = batch_.receive(fd_);
      if (n <= 0) break;
      total += n;
      for (int i = 0; i < n; ++i) {
        const LcmDatagram d = sort_lcm_datagram(batch_.data(i), batch_.size(i));
        if (d.kind == LcmDatagram::Kind::not_lcm) counters_.not_lcm.fetch_add(1, std::memory_order_relaxed);
        else if (!deliver(d.channel, d.payload, d.size)) counters_.other_channel.fetch_add(1, std::memory_order_relaxed);
      }
      if (n < DatagramBatch::kBatch) break;  // the queue is empty
    }
    counters_.datagrams.fetch_add(static_cast<std::uint64_t>(total), std::memory_order_relaxed);
    return total;
  }

 private:
  int fd_{-1};
  UdpmCounters counters_;
  DatagramBatch batch_;
};

}  // namespace phaselead::tools
