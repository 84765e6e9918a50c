#include "station/station_logs.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <fmt/format.h>

#include "config/atomic_write.hpp"

namespace phaselead::tools {

namespace {
double finite_or(double v, double none = -1.0) { return std::isfinite(v) ? v : none; }
}  // namespace

void write_leader_csv(const std::string& path, const std::vector<LeaderLogRow>& rows, std::int64_t n) {
  write_file_atomically(path, [&](std::FILE* f) {
  std::fputs("tick,t,intention,xl,vl,vl_meas,f_operator,f_received,f_compensated,f_applied,alpha,energy,"
             "energy_after,delay_f2l,stale_gain,compensator_on,saturated,stale_leader,wake_latency_us,"
             "delay_f2l_meas,delay_f2l_meas_filtered,delay_f2l_est\n", f);
  for (std::int64_t i = 0; i < n; ++i) {
    const auto& r = rows[static_cast<std::size_t>(i)];
    // 17 significant digits: the values round-trip exactly, so phaselead-report can tell
  // bit-identical ticks from merely close ones.
  fmt::print(f, "{},{:.3f},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.6g},{:.6g},{},{},{},{:.3f},{:.6f},{:.6f},{:.6f}\n",
               r.tick, r.t, r.intention, r.xl, r.vl, r.vl_meas, r.f_operator, r.f_received, r.f_compensated,
               r.f_applied, r.alpha, r.energy, r.energy_after, std::isfinite(r.delay_f2l) ? r.delay_f2l : -1.0, r.stale_gain, int(r.compensator_on),
               int(r.saturated), int(r.stale), r.wake_latency_ns / 1000.0, finite_or(r.delay_f2l_meas),
               finite_or(r.delay_f2l_meas_filtered), finite_or(r.delay_f2l_est));
  }
  });
}

void write_follower_csv(const std::string& path, const std::vector<FollowerLogRow>& rows, std::int64_t n) {
  write_file_atomically(path, [&](std::FILE* f) {
  std::fputs("tick,t,xf,vf,f_env,f_env_meas,target,delay_l2f,stale_follower,wake_latency_us,delay_l2f_meas,delay_l2f_meas_filtered\n", f);
  for (std::int64_t i = 0; i < n; ++i) {
    const auto& r = rows[static_cast<std::size_t>(i)];
    fmt::print(f, "{},{:.3f},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.6g},{},{:.3f},{:.6f},{:.6f}\n", r.tick, r.t, r.xf, r.vf, r.f_env,
               r.f_env_meas, r.target, std::isfinite(r.delay_l2f) ? r.delay_l2f : -1.0, int(r.stale), r.wake_latency_ns / 1000.0,
               finite_or(r.delay_l2f_meas), finite_or(r.delay_l2f_meas_filtered));
  }
  });
}

nlohmann::json stale_episodes(const std::vector<LeaderLogRow>& rows, std::int64_t n) {
  nlohmann::json eps = nlohmann::json::array();
  bool in = false;
  nlohmann::json cur;
  for (std::int64_t i = 0; i < n; ++i) {
    const auto& r = rows[static_cast<std::size_t>(i)];
    if (r.stale && !in) {
      in = true;
      cur = {{"stale_at_s", r.t}, {"zero_force_at_s", nullptr}, {"fresh_again_at_s", nullptr}};
    }
    if (in && r.stale_gain <= 0.0 && cur["zero_force_at_s"].is_null()) cur["zero_force_at_s"] = r.t;
    if (in && !r.stale) {
      cur["fresh_again_at_s"] = r.t;
      eps.push_back(cur);
      in = false;
    }
  }
  if (in) eps.push_back(cur);
  return eps;
}

}  // namespace phaselead::tools
