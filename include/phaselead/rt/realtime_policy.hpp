#pragma once
// Real-time setup of the calling thread: SCHED_FIFO priority, mlockall, prefaulted stack,
// optional CPU pin, under an explicit policy.
//
// Why: a 1 kHz haptic loop needs these, but developer machines and CI containers often lack
// the privileges. Like libfranka's RealtimeConfig (kEnforce/kIgnore), the caller chooses:
//   require     — any failed step is an error (the app refuses to run);
//   best-effort — failed steps are reported as warnings and the run continues;
//   off         — nothing is attempted (the loop still uses absolute deadlines).
// Each step returns success plus a readable reason (ros2 realtime_tools style). Call this once,
// from the real-time thread itself, before its loop starts (it may allocate: it is setup code).
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "phaselead/detail/enum_names.hpp"

namespace phaselead {

enum class RealtimePolicy { require, best_effort, off };

inline constexpr detail::EnumNames<RealtimePolicy, 3> kRealtimePolicyNames{{
    {RealtimePolicy::require, "require"},
    {RealtimePolicy::best_effort, "best-effort"},
    {RealtimePolicy::off, "off"},
}};

/// Parses "require" | "best-effort" | "off".
inline std::optional<RealtimePolicy> parse_realtime_policy(std::string_view s) noexcept {
  return detail::value_named(kRealtimePolicyNames, s);
}
inline const char* to_string(RealtimePolicy p) noexcept { return detail::name_of(kRealtimePolicyNames, p); }

struct RealtimeParams {
  RealtimePolicy policy{RealtimePolicy::best_effort};
  int priority{80};                         ///< SCHED_FIFO priority (1..99); 80 = cyclictest -p 80
  bool lock_memory{true};                   ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  std::size_t prefault_stack_bytes{256 * 1024};  ///< touched once so no page fault in the loop
  int cpu{-1};                              ///< pin to this CPU; -1 = no pinning
};

/// Outcome of one setup step.
struct RealtimeStep {
  std::string name;
  bool ok{false};
  std::string message;
};

struct RealtimeReport {
  RealtimePolicy policy{RealtimePolicy::off};
  std::vector<RealtimeStep> steps;
  /// False only when the policy is `require` and a step failed.
  bool ok{true};
  /// True when every attempted step succeeded (the thread really is real-time).
  bool fully_realtime{false};
  std::string summary() const {
    std::string s = std::string("realtime policy ") + to_string(policy) + ":";
    for (const auto& st : steps) s += " [" + st.name + (st.ok ? " ok" : " FAILED") + ": " + st.message + "]";
    return s;
  }
};

/// SCHED_FIFO at `priority` for the calling thread.
inline RealtimeStep set_fifo_priority(int priority) {
  RealtimeStep st{"sched_fifo", false, {}};
  const int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
  if (priority < lo || priority > hi) {
    st.message = "priority " + std::to_string(priority) + " outside [" + std::to_string(lo) + ", " +
                 std::to_string(hi) + "]";
    return st;
  }
  sched_param sp{};
  sp.sched_priority = priority;
  if (const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); rc != 0) {
    st.message = std::string("pthread_setschedparam(SCHED_FIFO, ") + std::to_string(priority) +
                 ") failed: " + std::strerror(rc) +
                 (rc == EPERM ? " (needs root, CAP_SYS_NICE or an rtprio limit; cgroup RT budget?)" : "");
    return st;
  }
  st.ok = true;
  st.message = "SCHED_FIFO priority " + std::to_string(priority);
  return st;
}

/// Locks current and future pages in RAM so the loop never waits on a page fault.
inline RealtimeStep lock_all_memory() {
  RealtimeStep st{"mlockall", false, {}};
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const int e = errno;
    st.message = std::string("mlockall failed: ") + std::strerror(e) +
                 (e == ENOMEM || e == EPERM ? " (RLIMIT_MEMLOCK too low or not privileged)" : "");
    return st;
  }
  st.ok = true;
  st.message = "current and future pages locked";
  return st;
}

/// Touches `bytes` of the calling thread's stack so later growth does not fault.
inline RealtimeStep prefault_stack(std::size_t bytes) {
  RealtimeStep st{"prefault_stack", false, {}};
  rlimit rl{};
  if (getrlimit(RLIMIT_STACK, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY && bytes + 64 * 1024 > rl.rlim_cur) {
    st.message = "requested " + std::to_string(bytes) + " B exceeds the stack limit";
    return st;
  }
  // Not a VLA/alloca: a fixed 4 KiB frame touched recursively keeps this portable and bounded.
  struct Toucher {
    static void touch(std::size_t remaining) {
      volatile unsigned char page[4096];
      for (std::size_t i = 0; i < sizeof(page); i += 64) page[i] = 0;
      if (remaining > sizeof(page)) touch(remaining - sizeof(page));
      page[0] = page[0];
    }
  };
  Toucher::touch(bytes);
  st.ok = true;
  st.message = std::to_string(bytes / 1024) + " KiB prefaulted";
  return st;
}

/// Pins the calling thread to one CPU.
inline RealtimeStep pin_to_cpu(int cpu) {
  RealtimeStep st{"cpu_pin", false, {}};
  if (cpu < 0 || cpu >= CPU_SETSIZE) {
    st.message = "invalid cpu " + std::to_string(cpu);
    return st;
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (const int rc = pthread_setaffinity_np(pthread_self(), sizeof(set), &set); rc != 0) {
    st.message = "pthread_setaffinity_np(cpu " + std::to_string(cpu) + ") failed: " + std::strerror(rc);
    return st;
  }
  st.ok = true;
  st.message = "pinned to cpu " + std::to_string(cpu);
  return st;
}

/// Applies `params` to the calling thread according to its policy.
inline RealtimeReport apply_realtime_policy(const RealtimeParams& params) {
  RealtimeReport rep;
  rep.policy = params.policy;
  if (params.policy == RealtimePolicy::off) {
    rep.steps.push_back({"policy", true, "off: no real-time setup attempted"});
    return rep;
  }
  if (params.lock_memory) rep.steps.push_back(lock_all_memory());
  if (params.prefault_stack_bytes > 0) rep.steps.push_back(prefault_stack(params.prefault_stack_bytes));
  if (params.cpu >= 0) rep.steps.push_back(pin_to_cpu(params.cpu));
  rep.steps.push_back(set_fifo_priority(params.priority));
  bool all = true;
  for (const auto& s : rep.steps) all = all && s.ok;
  rep.fully_realtime = all;
  rep.ok = all || params.policy == RealtimePolicy::best_effort;
  return rep;
}

}  // namespace phaselead
