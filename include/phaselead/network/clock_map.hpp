#pragma once
// Mapping between this process's clock and the session's reference clock (the leader's), as
// a line: reference = local + offset + skew · (local − local_ref). Identity until set.
//
// Written by one thread (the time-sync client, ~20 Hz), read by any number of threads, among
// them the 1 kHz loop: two slots, each under a sequence number (odd while written); the writer
// fills the inactive slot and then flips which one is active. Readers are lock-free and
// allocation-free, never see half an update, and never wait for a writer they preempted (the
// 1 kHz thread outranks the comm thread that writes: a plain seqlock could spin forever there).
// ReferenceClock runs a PeriodicLoop (rt/periodic_loop.hpp) on the reference clock: deadlines on
// the session's time base, slept on this host's clock through the current mapping.
#include <atomic>
#include <cmath>
#include <cstdint>

#include "phaselead/rt/periodic_loop.hpp"

namespace phaselead {

/// One snapshot of the mapping.
struct ClockLine {
  std::int64_t local_ref_ns{0};  ///< local time the offset refers to
  std::int64_t offset_ns{0};     ///< reference − local at local_ref_ns
  double skew{0.0};              ///< d(reference − local)/d(local): +1e-4 = reference 100 ppm fast

  [[nodiscard]] std::int64_t to_reference(std::int64_t local_ns) const noexcept {
    const double d = static_cast<double>(local_ns - local_ref_ns);
    return local_ns + offset_ns + static_cast<std::int64_t>(std::llround(skew * d));
  }
  /// Inverse of to_reference (exact up to 1 ns rounding).
  [[nodiscard]] std::int64_t to_local(std::int64_t reference_ns) const noexcept {
    // reference = local (1 + skew) + offset − skew·local_ref  →  solve for local.
    const double d = static_cast<double>(reference_ns - offset_ns - local_ref_ns) / (1.0 + skew);
    return local_ref_ns + static_cast<std::int64_t>(std::llround(d));
  }
};

class ClockMap {
 public:
  /// Writer side (one thread): fills the inactive slot, then makes it the active one.
  void set(const ClockLine& l) noexcept {
    const int w = 1 - active_.load(std::memory_order_relaxed);
    Slot& sl = slots_[w];
    const std::uint32_t s = sl.seq.load(std::memory_order_relaxed);
    sl.seq.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    sl.local_ref.store(l.local_ref_ns, std::memory_order_relaxed);
    sl.offset.store(l.offset_ns, std::memory_order_relaxed);
    sl.skew.store(l.skew, std::memory_order_relaxed);
    sl.seq.store(s + 2, std::memory_order_release);
    active_.store(w, std::memory_order_release);
    valid_.store(true, std::memory_order_release);
  }
  /// Consistent snapshot (any thread, RT-safe). The active slot is never being written, so a
  /// reader that preempted the writer does not wait for it; a retry happens only if two updates
  /// completed during one read.
  [[nodiscard]] ClockLine get() const noexcept {
    ClockLine l;
    for (;;) {
      const Slot& sl = slots_[active_.load(std::memory_order_acquire)];
      const std::uint32_t s0 = sl.seq.load(std::memory_order_acquire);
      if (s0 & 1u) continue;
      l.local_ref_ns = sl.local_ref.load(std::memory_order_relaxed);
      l.offset_ns = sl.offset.load(std::memory_order_relaxed);
      l.skew = sl.skew.load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (sl.seq.load(std::memory_order_relaxed) == s0) return l;
    }
  }
  /// True once set() was called (an identity map that was never estimated is not "valid").
  [[nodiscard]] bool valid() const noexcept { return valid_.load(std::memory_order_acquire); }
  [[nodiscard]] std::int64_t to_reference(std::int64_t local_ns) const noexcept { return get().to_reference(local_ns); }
  [[nodiscard]] std::int64_t to_local(std::int64_t reference_ns) const noexcept { return get().to_local(reference_ns); }

 private:
  struct Slot {
    std::atomic<std::uint32_t> seq{0};
    std::atomic<std::int64_t> local_ref{0}, offset{0};
    std::atomic<double> skew{0.0};
  };
  Slot slots_[2];
  std::atomic<int> active_{0};
  std::atomic<bool> valid_{false};
};

/// The reference clock as seen from this host (a PeriodicLoop clock).
struct ReferenceClock {
  const ClockMap* map;
  std::int64_t now_ns() const noexcept { return map->to_reference(monotonic_ns()); }
  void sleep_until_ns(std::int64_t reference_ns) const noexcept {
    // +1 ns: to_local rounds, and the loop must never wake before the reference deadline.
    phaselead::sleep_until_ns(map->to_local(reference_ns) + 1);
  }
};

}  // namespace phaselead
