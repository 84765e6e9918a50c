#pragma once
// The in-flight messages of one network direction, ordered by arrival time (DelayLine): what the
// simulator's channels (network/delay_models.hpp, SimulatedChannel) and phaselead-netshim hold
// between a message's send and its arrival.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <stdexcept>
#include <utility>

namespace phaselead {

/// Fixed-capacity buffer of in-flight messages, kept sorted by arrival time (stable: equal
/// arrival times keep send order). Insertion is O(1) for in-order traffic, O(k) when a message
/// overtakes k others. Allocation-free after construction; overflow drops the new message and is
/// counted.
///
/// The storage for `capacity` slots is allocated at construction, but slots are constructed (and
/// their memory touched) only as the number in flight needs them: the ring starts with 64 slots
/// and doubles, up to `capacity`, when it fills. A 2048-slot line carrying 100 ms of 1 kHz traffic
/// so touches 128 slots instead of cycling through all 2048 (a fresh page costs a page fault).
/// A real-time user constructs them all up front instead (construct_all_slots()).
template <class Msg>
class DelayLine {
 public:
  struct Slot {
    double arrival_s = 0.0;
    Msg msg{};
  };

  explicit DelayLine(std::size_t capacity) : capacity_(capacity) {
    if (capacity == 0) throw std::invalid_argument("delay line: capacity must be > 0");
    slots_ = std::allocator<Slot>().allocate(capacity);
    grow_to(std::min<std::size_t>(capacity, kInitialSlots));
  }
  ~DelayLine() { release(); }
  DelayLine(DelayLine&& o) noexcept
      : capacity_(o.capacity_), slots_(std::exchange(o.slots_, nullptr)), ring_(std::exchange(o.ring_, 0)),
        head_(o.head_), size_(o.size_), overflows_(o.overflows_) {}
  DelayLine& operator=(DelayLine&& o) noexcept {
    if (this != &o) {
      release();
      capacity_ = o.capacity_;
      slots_ = std::exchange(o.slots_, nullptr);
      ring_ = std::exchange(o.ring_, 0);
      head_ = o.head_;
      size_ = o.size_;
      overflows_ = o.overflows_;
    }
    return *this;
  }
  DelayLine(const DelayLine&) = delete;
  DelayLine& operator=(const DelayLine&) = delete;

  /// Enqueues `msg` to arrive at `arrival_s`. Returns false (and counts) when full.
  bool push(const Msg& msg, double arrival_s) noexcept {
    if (size_ == capacity_) { ++overflows_; return false; }
    if (size_ == ring_) widen();
    std::size_t k = size_;  // logical index of the new slot; shift later arrivals back
    while (k > 0 && at(k - 1).arrival_s > arrival_s) {
      at(k) = at(k - 1);
      --k;
    }
    at(k).arrival_s = arrival_s;
    at(k).msg = msg;
    ++size_;
    return true;
  }

  /// Pops the earliest message if it has arrived by `now_s`.
  bool pop_ready(double now_s, Msg& out, double* arrival_s = nullptr) noexcept {
    if (size_ == 0 || at(0).arrival_s > now_s) return false;
    out = at(0).msg;
    if (arrival_s) *arrival_s = at(0).arrival_s;
    advance_head();
    return true;
  }

  /// Calls `f(msg, arrival_s)` for every message arrived by `now_s`, in arrival order.
  template <class F>
  std::size_t deliver(double now_s, F&& f) noexcept {
    std::size_t n = 0;
    while (size_ > 0 && at(0).arrival_s <= now_s) {
      f(static_cast<const Msg&>(at(0).msg), at(0).arrival_s);
      advance_head();
      ++n;
    }
    return n;
  }

  /// Constructs every slot now (messages in flight keep their order), so no later push touches
  /// fresh memory. For a real-time loop that must not take page faults (phaselead-netshim: at
  /// 8 KiB a slot, the doubling from 64 to 128 slots cost about 2 ms of faults in mid-run); the
  /// simulator's lines grow lazily.
  void construct_all_slots() noexcept {
    if (ring_ == capacity_) return;
    std::rotate(slots_, slots_ + head_, slots_ + ring_);
    head_ = 0;
    grow_to(capacity_);
  }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  /// Slots constructed so far (the ring's current length, ≤ capacity()).
  [[nodiscard]] std::size_t slots_in_use() const noexcept { return ring_; }
  [[nodiscard]] std::uint64_t overflows() const noexcept { return overflows_; }
  void clear() noexcept { size_ = 0; head_ = 0; }

 private:
  static constexpr std::size_t kInitialSlots = 64;

  // head_ < ring_ and k < ring_, so one conditional subtraction replaces the modulo.
  Slot& at(std::size_t k) noexcept {
    const std::size_t i = head_ + k;
    return slots_[i >= ring_ ? i - ring_ : i];
  }
  void advance_head() noexcept {
    head_ = (head_ + 1 == ring_) ? 0 : head_ + 1;
    --size_;
  }
  void grow_to(std::size_t n) noexcept {
    for (std::size_t i = ring_; i < n; ++i) ::new (static_cast<void*>(slots_ + i)) Slot();
    ring_ = n;
  }
  // The ring is full: rotate it so the earliest message sits in slot 0, then extend it (the
  // logical order is unchanged; no allocation, the storage exists).
  void widen() noexcept {
    std::rotate(slots_, slots_ + head_, slots_ + ring_);
    head_ = 0;
    grow_to(std::min(capacity_, 2 * ring_));
  }
  void release() noexcept {
    if (!slots_) return;
    std::destroy_n(slots_, ring_);
    std::allocator<Slot>().deallocate(slots_, capacity_);
    slots_ = nullptr;
    ring_ = 0;
  }

  std::size_t capacity_ = 0;
  Slot* slots_ = nullptr;
  std::size_t ring_ = 0, head_ = 0, size_ = 0;
  std::uint64_t overflows_ = 0;
};

}  // namespace phaselead
