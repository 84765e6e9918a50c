#pragma once
// Replay protection for the two-way time transfer (TIMESYNC). Tags prove who sent a message,
// not that it is new: a recorded request or response of this session replays with a valid tag.
//  - The reference (leader) answers each requester's request seq at most once (a ReplayWindow per
//    requester instance), so a replayed request does not produce a second, genuine answer.
//  - A requester accepts at most one answer per request it sent (the answer echoes t1): a replayed
//    response would otherwise enter the offset filter with a longer round trip, bias the offset
//    and, repeated, make the filter restart from the attacker's sample.
// Both return the verdict; the caller counts `replayed` as a security alarm. Allocation-free.
#include <array>
#include <cstdint>

#include "transport/replay_window.hpp"

namespace phaselead::tools {

/// Requester side: the t1 of the last kSlots requests, each answered at most once.
class PendingTimeRequests {
 public:
  static constexpr int kSlots = 64;  ///< 0.64 s at 100 Hz, longer than any accepted round trip
  enum class Match { first_answer, duplicate, unknown };

  void sent(std::int64_t t1) noexcept {
    slots_[next_] = {t1, false, true};
    next_ = (next_ + 1) % kSlots;
  }

  /// `unknown`: not a request of ours in the last kSlots (late, or another requester's).
  Match answer(std::int64_t t1) noexcept {
    for (auto& s : slots_) {
      if (!s.used || s.t1 != t1) continue;
      if (s.answered) return Match::duplicate;
      s.answered = true;
      return Match::first_answer;
    }
    return Match::unknown;
  }

 private:
  struct Slot {
    std::int64_t t1{0};
    bool answered{false}, used{false};
  };
  std::array<Slot, kSlots> slots_{};
  int next_{0};
};

/// Reference side: each requester instance's request seq is answered at most once.
class AnsweredTimeRequests {
 public:
  static constexpr int kRequesters = 8;  ///< follower, netshim(s), restarts of either
  enum class Verdict { fresh, replayed };

  Verdict check_and_record(std::int64_t requester_instance, std::int64_t seq) noexcept {
    if (seq < 0) return Verdict::replayed;
    Entry* e = nullptr;
    for (auto& x : entries_)
      if (x.used && x.instance == requester_instance) e = &x;
    if (!e) {  // a new requester takes a free slot, else the least recently seen one
      e = &entries_[0];
      for (auto& x : entries_)
        if (!x.used || x.last_use < e->last_use) e = &x;
      *e = Entry{requester_instance, {}, 0, true};
    }
    e->last_use = ++clock_;
    if (e->window.check(static_cast<std::uint64_t>(seq)) != ReplayWindow::Verdict::fresh) return Verdict::replayed;
    e->window.update(static_cast<std::uint64_t>(seq));
    return Verdict::fresh;
  }

 private:
  struct Entry {
    std::int64_t instance{0};
    ReplayWindow window{};
    std::uint64_t last_use{0};
    bool used{false};
  };
  std::array<Entry, kRequesters> entries_{};
  std::uint64_t clock_{0};
};

}  // namespace phaselead::tools
