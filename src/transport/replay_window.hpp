#pragma once
// Sliding anti-replay window over 64-bit sequence numbers, RFC 6479 style: a ring of 64-bit
// blocks, so advancing by any amount costs at most kBlocks block clears and a check is O(1).
// The caller checks first and updates ONLY after the message's tag verified: a forged message
// with a huge sequence number is rejected by its tag and never moves the window, so it cannot
// lock the real sender out. Allocation-free, noexcept (used on the communication thread).
#include <array>
#include <cstdint>

namespace phaselead::tools {

class ReplayWindow {
 public:
  static constexpr int kBlocks = 16;                                ///< 1024 bits of history
  static constexpr std::uint64_t kSize = (kBlocks - 1) * 64;        ///< accepted lag behind the newest: 960

  enum class Verdict { fresh, duplicate, too_old };

  /// Would `seq` be accepted? (No state change.)
  [[nodiscard]] Verdict check(std::uint64_t seq) const noexcept {
    if (!started_ || seq > newest_) return Verdict::fresh;
    if (newest_ - seq >= kSize) return Verdict::too_old;
    return (blocks_[block(seq)] >> (seq & 63)) & 1u ? Verdict::duplicate : Verdict::fresh;
  }

  /// Records `seq` (call only for an authenticated message that check() called fresh).
  void update(std::uint64_t seq) noexcept {
    if (!started_) {
      started_ = true;
      newest_ = seq;
      blocks_.fill(0);
    } else if (seq > newest_) {
      const std::uint64_t from = newest_ >> 6, to = seq >> 6;
      const std::uint64_t clear = to - from < kBlocks ? to - from : kBlocks;
      for (std::uint64_t i = 1; i <= clear; ++i) blocks_[(from + i) % kBlocks] = 0;
      newest_ = seq;
    }
    blocks_[block(seq)] |= std::uint64_t{1} << (seq & 63);
  }

  [[nodiscard]] bool started() const noexcept { return started_; }
  [[nodiscard]] std::uint64_t newest() const noexcept { return newest_; }

 private:
  static std::size_t block(std::uint64_t seq) noexcept { return static_cast<std::size_t>((seq >> 6) % kBlocks); }
  std::array<std::uint64_t, kBlocks> blocks_{};
  std::uint64_t newest_{0};
  bool started_{false};
};

}  // namespace phaselead::tools
