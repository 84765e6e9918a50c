#pragma once
// The receiver's own recent commands as the CommandHistory a bank member reads
// (members/member_context.hpp): a ring of the newest `capacity` commands (source time [µs],
// position and velocity per DOF) stored twice, at slot i and at slot i + capacity, so that the
// newest ones are always one contiguous run of each array and view() is three spans, without a
// copy. The leader station keeps one for the model member (members/model_member.hpp) when its
// bank has one. Allocation at construction only; push() and view() are noexcept and
// allocation-free. Times must increase (a push not after the newest is ignored).
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "phaselead/compensation/members/member_context.hpp"

namespace phaselead {

class CommandWindow {
 public:
  CommandWindow() = default;
  CommandWindow(int capacity, int dof) : cap_(capacity), dof_(dof) {
    if (capacity < 2 || capacity > (1 << 24)) throw std::invalid_argument("command window: capacity must be in [2, 2^24]");
    if (dof < 1) throw std::invalid_argument("command window: dof must be >= 1");
    const auto n = static_cast<std::size_t>(2 * capacity);
    utimes_.assign(n, 0);
    positions_.assign(n * static_cast<std::size_t>(dof), 0.0);
    velocities_.assign(n * static_cast<std::size_t>(dof), 0.0);
  }

  void reset() noexcept { head_ = size_ = 0; }

  /// The command sent at `utime` [µs]: dof() positions and velocities (any indexable vectors).
  template <class P, class Q>
  void push(std::int64_t utime, const P& position, const Q& velocity) noexcept {
    if (cap_ == 0 || (size_ > 0 && utime <= utimes_[static_cast<std::size_t>(head_ + cap_ - 1)])) return;
    for (const int slot : {head_, head_ + cap_}) {
      utimes_[static_cast<std::size_t>(slot)] = utime;
      for (int d = 0; d < dof_; ++d) {
        positions_[static_cast<std::size_t>(slot * dof_ + d)] = static_cast<double>(position[d]);
        velocities_[static_cast<std::size_t>(slot * dof_ + d)] = static_cast<double>(velocity[d]);
      }
    }
    head_ = head_ + 1 == cap_ ? 0 : head_ + 1;
    if (size_ < cap_) ++size_;
  }

  /// The kept commands, oldest first (empty before the first push or without capacity).
  [[nodiscard]] CommandHistory view() const noexcept {
    if (size_ == 0) return CommandHistory{{}, {}, {}, dof_ < 1 ? 1 : dof_};
    const auto first = static_cast<std::size_t>(head_ + cap_ - size_);
    const auto n = static_cast<std::size_t>(size_), d = static_cast<std::size_t>(dof_);
    return CommandHistory{std::span<const std::int64_t>(utimes_).subspan(first, n),
                          std::span<const double>(positions_).subspan(first * d, n * d),
                          std::span<const double>(velocities_).subspan(first * d, n * d), dof_};
  }

  [[nodiscard]] int capacity() const noexcept { return cap_; }
  [[nodiscard]] int size() const noexcept { return size_; }
  [[nodiscard]] int dof() const noexcept { return dof_; }

 private:
  int cap_ = 0, dof_ = 0, head_ = 0, size_ = 0;
  std::vector<std::int64_t> utimes_;
  std::vector<double> positions_, velocities_;
};

}  // namespace phaselead
