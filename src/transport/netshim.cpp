#include "transport/netshim.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "phaselead/rt/periodic_loop.hpp"

namespace phaselead::tools {

NetShim::NetShim(LcmComm& comm, NetShimParams params, std::int64_t config_hash, std::string scenario)
    : comm_(comm), params_(std::move(params)), scratch_weights_(std::make_unique<WireFollowerWeights>()) {
  for (int d = 0; d < 2; ++d) {
    inbox_[d] = std::make_unique<SpscQueue<Pending, 512>>();
    line_[d] = std::make_unique<DelayLine<Raw>>(params_.capacity);
    line_[d]->construct_all_slots();  // touched now: a line widening in mid-run stalled releases by ms
  }
  session_ = std::make_unique<Session>(comm_, Session::Msg::ROLE_NETSHIM, config_hash, 1000, std::move(scenario));
  session_->set_state(Session::Msg::STATE_RUNNING);
  TimeSyncParams tsp;
  tsp.clocks_synchronised = params_.clocks_synchronised;
  sync_ = std::make_unique<TimeSync>(comm_, false, session_->instance_id(), config_hash, tsp);
  if (!params_.clocks_synchronised) comm_.set_clock(&sync_->clock());
  const char* names[3] = {"LEADER_STATE", "FOLLOWER_FORCE", "FOLLOWER_WEIGHTS"};
  const std::int8_t sender[3] = {Session::Msg::ROLE_LEADER, Session::Msg::ROLE_FOLLOWER, Session::Msg::ROLE_FOLLOWER};
  for (int i = 0; i < 3; ++i) {
    vp_[i] = params_.validation;
    vp_[i].config_hash = config_hash;
    if (i != 2) vp_[i].num_weights = 0;
    if (comm_.authenticated()) seq_[i].secure(&session_->bound_instance(sender[i]));
    channels_in_[i] = comm_.channel(names[i]);
    channels_out_[i] = comm_.channel(std::string(names[i]) + "_DELAYED");
    if (!params_.remote_data)
      comm_.subscribe_checked(channels_in_[i], [this, i](const void* d, int n) { return on_data(i, d, n); });
  }
  reset_models(0);
  event_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
}

NetShim::~NetShim() {
  if (event_fd_ >= 0) close(event_fd_);
}

void NetShim::reset_models(std::int64_t epoch) {
  models_[0] = std::make_unique<DelayModel>(params_.leader_to_follower);
  models_[1] = std::make_unique<DelayModel>(params_.follower_to_leader);
  epoch_.store(epoch);
}

// Comm thread: the stations' checks plus the time window, before anything is scheduled.
Reject NetShim::validate(int channel, const void* data, int size, std::int64_t now_us, std::int64_t& utime) {
  if (size > kMaxBytes) return Reject::wrong_size;
  Reject r = Reject::decode_failed;
  switch (channel) {
    case 0: r = decode_validate(data, size, now_us, vp_[0], seq_[0], scratch_state_); utime = scratch_state_.msg.utime; break;
    case 1: r = decode_validate(data, size, now_us, vp_[1], seq_[1], scratch_force_); utime = scratch_force_.msg.utime; break;
    case 2: r = decode_validate(data, size, now_us, vp_[2], seq_[2], *scratch_weights_); utime = scratch_weights_->msg.utime; break;
    default: break;
  }
  if (r != Reject::accepted) return r;
  // future_time was checked by decode_validate; an old payload time is not trusted either.
  if (utime < now_us - static_cast<std::int64_t>(params_.past_window_s * 1e6)) return Reject::outside_window;
  return Reject::accepted;
}

bool NetShim::on_remote_data(const std::string& channel, const void* data, int size) {
  for (int i = 0; i < 3; ++i)
    if (channel == channels_in_[i]) {
      // The bridge carries the stations' signed bytes unchanged: the same tag check as locally.
      if (comm_.authenticate(data, size) == Reject::accepted) on_data(i, data, size);
      else dirs_[direction_of_[i]].rejected.fetch_add(1, std::memory_order_relaxed);
      return true;
    }
  return false;
}

// Comm thread (bridge mode: the bridge's receive thread).
Reject NetShim::on_data(int channel, const void* data, int size) {
  const int d = direction_of_[channel];
  Direction& dir = dirs_[d];
  dir.received.fetch_add(1, std::memory_order_relaxed);
  // Times on the wire are the leader's: nothing can be checked or scheduled before we know it.
  if (!sync_->ready()) {
    dir.before_clock_sync.fetch_add(1, std::memory_order_relaxed);
    return Reject::before_clock_sync;
  }
  std::int64_t utime = 0;
  if (const Reject r = validate(channel, data, size, comm_.session_utime(), utime); r != Reject::accepted) {
    dir.rejected.fetch_add(1, std::memory_order_relaxed);
    return r;
  }
  // Real messages the kernel or the network lost before this process saw them.
  if (const std::uint64_t gap = seq_[channel].last_gap()) dir.missing.fetch_add(gap, std::memory_order_relaxed);
  // The session's epoch defines t_s; a new epoch (a new run) restarts the models, as a new
  // phaselead-sim run would. Restarted peers re-join the same epoch, so the models continue.
  const std::int64_t epoch = session_->peer(Session::Msg::ROLE_LEADER).epoch_utime;
  if (epoch == 0) {
    dir.before_session.fetch_add(1, std::memory_order_relaxed);
    return Reject::accepted;
  }
  if (epoch != epoch_.load()) reset_models(epoch);
  const double t_s = static_cast<double>(utime - epoch) * 1e-6;
  const DelayDecision dec = models_[d]->decide(t_s);
  if (dec.dropped) {
    dir.lost.fetch_add(1, std::memory_order_relaxed);
    return Reject::accepted;
  }
  if (params_.outage_s > 0 && t_s >= params_.outage_start_s && t_s < params_.outage_start_s + params_.outage_s) {
    dir.outage.fetch_add(1, std::memory_order_relaxed);
    return Reject::accepted;
  }
  static thread_local Pending p;  // comm thread only; 8 KiB kept off its stack
  p.arrival_s = t_s + dec.delay_s;
  if (params_.release_grid_s > 0)
    p.arrival_s = std::ceil(p.arrival_s / params_.release_grid_s - 1e-6) * params_.release_grid_s;
  p.msg.channel = channel;
  p.msg.size = size;
  p.msg.utime = utime;
  std::memcpy(p.msg.data, data, static_cast<std::size_t>(size));
  if (!inbox_[d]->try_push(p)) {
    dir.overflow.fetch_add(1, std::memory_order_relaxed);
    return Reject::queue_full;
  }
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(event_fd_, &one, sizeof(one));
  return Reject::accepted;
}

// Timing thread.
void NetShim::run(const std::atomic<bool>& stop) {
  prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);  // ns-accurate timeouts even without SCHED_FIFO
  auto pending = std::make_unique<Pending>();
  // Per direction, the earliest message is kept "staged" outside its line (DelayLine exposes
  // pop, not peek); a newcomer due earlier puts it back.
  std::unique_ptr<Raw> staged[2] = {std::make_unique<Raw>(), std::make_unique<Raw>()};
  double staged_arrival[2] = {0, 0};
  bool has_staged[2] = {false, false};
  pollfd pfd{event_fd_, POLLIN, 0};
  std::int64_t done_since = 0;
  while (!stop.load(std::memory_order_relaxed)) {
    // 1. Take new input into the delay lines.
    for (int d = 0; d < 2; ++d) {
      while (inbox_[d]->try_pop(*pending)) {
        if (!line_[d]->push(pending->msg, pending->arrival_s)) dirs_[d].overflow.fetch_add(1, std::memory_order_relaxed);
        if (has_staged[d] && pending->arrival_s < staged_arrival[d]) {
          ++reorders_;
          line_[d]->push(*staged[d], staged_arrival[d]);
          has_staged[d] = false;
        }
      }
      if (!has_staged[d])
        has_staged[d] = line_[d]->pop_ready(std::numeric_limits<double>::infinity(), *staged[d], &staged_arrival[d]);
    }
    // 2. Publish what is due (the earlier of the two directions first).
    const std::int64_t epoch = epoch_.load();
    const ClockMap& clock = sync_->clock();  // releases on the session (leader) clock
    const std::int64_t now_ns = clock.to_reference(monotonic_ns());
    std::int64_t wait_ns = kMaxSleepNs;
    int next = -1;
    for (int d = 0; d < 2; ++d)
      if (has_staged[d] && (next < 0 || staged_arrival[d] < staged_arrival[next])) next = d;
    if (next >= 0 && epoch != 0) {
      const std::int64_t due_ns = epoch * 1000 + static_cast<std::int64_t>(staged_arrival[next] * 1e9);
      if (now_ns >= due_ns) {
        const Raw& m = *staged[next];
        comm_.publish_raw(channels_out_[m.channel], m.data, static_cast<unsigned>(m.size));
        lateness_.record(clock.to_reference(monotonic_ns()) - due_ns);
        dirs_[next].forwarded.fetch_add(1, std::memory_order_relaxed);
        has_staged[next] = false;
        continue;
      }
      wait_ns = std::min(wait_ns, due_ns - now_ns);
    }
    // 3. Exit some time after the leader finished, if asked to.
    if (params_.idle_exit_s > 0) {
      const auto leader = session_->peer(Session::Msg::ROLE_LEADER);
      const bool done = leader.heard && (leader.state == Session::Msg::STATE_DONE || leader.state == Session::Msg::STATE_ABORTED);
      const bool empty = !has_staged[0] && !has_staged[1] && line_[0]->size() == 0 && line_[1]->size() == 0;
      if (done && empty) {
        if (done_since == 0) done_since = now_ns;
        if (now_ns - done_since > static_cast<std::int64_t>(params_.idle_exit_s * 1e9)) break;
      } else {
        done_since = 0;
      }
    }
    // 4. Sleep until then or until new input, never longer than kMaxSleepNs.
    timespec ts{static_cast<time_t>(wait_ns / 1'000'000'000), static_cast<long>(wait_ns % 1'000'000'000)};
    if (ppoll(&pfd, 1, &ts, nullptr) > 0) {
      std::uint64_t v;
      [[maybe_unused]] const ssize_t n = ::read(event_fd_, &v, sizeof(v));
    }
  }
}

nlohmann::json NetShim::statistics() const {
  nlohmann::json j;
  const char* names[2] = {"leader_to_follower", "follower_to_leader"};
  for (int d = 0; d < 2; ++d) {
    const Direction& x = dirs_[d];
    j[names[d]] = {{"received", x.received.load()},   {"forwarded", x.forwarded.load()},
                   {"lost_by_model", x.lost.load()},  {"overflow", x.overflow.load()},
                   {"rejected", x.rejected.load()}, {"before_session", x.before_session.load()},
                   {"before_clock_sync", x.before_clock_sync.load()}, {"missing", x.missing.load()},
                   {"outage", x.outage.load()},
                   {"fifo_compatible", models_[d]->fifo_compatible()}};
  }
  auto us = [](double ns) { return ns / 1000.0; };
  j["lateness_us"] = {{"count", lateness_.count()},
                      {"min", us(lateness_.min_ns())},
                      {"avg", us(lateness_.mean_ns())},
                      {"p50", us(lateness_.quantile_ns(0.5))},
                      {"p99", us(lateness_.quantile_ns(0.99))},
                      {"p99_9", us(lateness_.quantile_ns(0.999))},
                      {"max", us(lateness_.max_ns())}};
  if (params_.outage_s > 0) j["outage"] = {{"start_s", params_.outage_start_s}, {"duration_s", params_.outage_s}};
  j["reorders_handled"] = reorders_;
  j["clock"] = to_json(sync_->status());
  j["in_flight_at_exit"] = line_[0]->size() + line_[1]->size();
  j["capacity_per_direction"] = params_.capacity;
  return j;
}

}  // namespace phaselead::tools
