#include "transport/lcm_comm.hpp"

#include "phaselead/rt/periodic_loop.hpp"
#include "phaselead/rt/realtime_policy.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/prctl.h>
#include <sys/eventfd.h>
#include <time.h>
#include <unistd.h>

#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace phaselead::tools {

std::int64_t now_utime() noexcept { return monotonic_ns() / 1000; }

namespace {
constexpr int kDrainBatches = 8;  // recvmmsg() calls per group per wake-up (8 x 16 datagrams)
}  // namespace

LcmComm::LcmComm(Params params) : params_(std::move(params)) {
  const int n = splits_directions(params_.url, params_.groups) ? kLcmDirectionCount : 1;
  for (int d = 0; d < n; ++d) {
    // Publishing only creates a send socket; LCM joins the group and binds on the first subscribe.
    const std::string url = direction_url(params_.url, static_cast<LcmDirection>(d), params_.groups);
    lcms_.push_back(std::make_unique<lcm::LCM>(url));
    if (!lcms_.back()->good())
      throw std::runtime_error("LCM initialisation failed for '" + url +
                               "' (no multicast route? try: ip route add 224.0.0.0/4 dev lo)");
    urls_.push_back(url);
  }
  receiving_.assign(lcms_.size(), false);
  receivers_.resize(lcms_.size());
  routes_.resize(lcms_.size());
  event_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (event_fd_ < 0) throw std::runtime_error("eventfd failed");
}

LcmComm::~LcmComm() {
  stop();
  for (auto& in : inbound_)
    if (in->sub) lcm_of(in->channel).unsubscribe(in->sub);
  if (event_fd_ >= 0) close(event_fd_);
  if (rx_fd_ >= 0) close(rx_fd_);
}

int LcmComm::enable_receive_fd() {
  if (rx_fd_ < 0) rx_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  return rx_fd_;
}

void LcmComm::signal_receive() noexcept {
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(rx_fd_, &one, sizeof(one));
}

bool LcmComm::wait_receive(std::int64_t timeout_ns) noexcept {
  pollfd p{rx_fd_, POLLIN, 0};
  timespec ts{static_cast<time_t>(timeout_ns / 1'000'000'000), static_cast<long>(timeout_ns % 1'000'000'000)};
  if (ppoll(&p, 1, &ts, nullptr) <= 0) return false;
  std::uint64_t v;
  [[maybe_unused]] const ssize_t n = ::read(rx_fd_, &v, sizeof(v));
  return true;
}

ChannelCounters& LcmComm::add_inbound(const std::string& channel, std::unique_ptr<Inbound> in) {
  in->channel = channel;
  Inbound* raw = in.get();
  const std::size_t g = group_of(channel);
  receiving_[g] = true;
  if (std::optional<UdpmGroup> group = parse_udpm_url(urls_[g])) {
    if (group->recv_buf_bytes == 0) group->recv_buf_bytes = kRecvBufBytes;  // --lcm-groups shared, unset
    if (!receivers_[g]) receivers_[g] = std::make_unique<UdpmReceiver>(*group);
    routes_[g].push_back(raw);
    inbound_.push_back(std::move(in));
    return *raw->counters;
  }
  raw->sub = lcms_[g]->subscribeFunction<Inbound*>(
      channel,
      [](const lcm::ReceiveBuffer* rbuf, const std::string&, Inbound* ctx) {
        ctx->handle(rbuf->data, static_cast<int>(rbuf->data_size));
      },
      raw);
  raw->sub->setQueueCapacity(1000);  // LCM's own per-subscription queue (comm-thread side)
  inbound_.push_back(std::move(in));
  return *raw->counters;
}

ChannelCounters& LcmComm::subscribe_checked(const std::string& channel, std::function<Reject(const void*, int)> cb) {
  auto in = std::make_unique<Inbound>();
  in->counters = std::make_unique<ChannelCounters>();
  in->validated = true;
  ChannelCounters* c = in->counters.get();
  const std::string* name = &in->channel;
  in->handle = [this, c, name, cb = std::move(cb)](const void* data, int size) {
    c->received.fetch_add(1, std::memory_order_relaxed);
    Reject r = authenticate(data, size);
    if (r == Reject::accepted) r = cb(data, size);
    if (r == Reject::accepted) c->last_receive_utime.store(now_utime(), std::memory_order_relaxed);
    count(*c, *name, r);
  };
  return add_inbound(channel, std::move(in));
}

void LcmComm::sign(unsigned char* data, std::size_t size) const noexcept {
  if (params_.auth) {
    params_.auth->sign_encoded(data, size);
  } else {
    std::memset(data + size - MessageAuthenticator::kTrailerBytes, 0, MessageAuthenticator::kTrailerBytes);
  }
}

void LcmComm::count(ChannelCounters& c, const std::string& channel, Reject r) const {
  if (is_security_alarm(r) && c.get(r) == 0)
    fmt::print(stderr, "phaselead: SECURITY ALARM on {}: a message was rejected as '{}' (later ones are counted, see the statistics)\n",
               channel, to_string(r));
  c.count(r);
}

void LcmComm::subscribe_raw(const std::string& channel, std::function<void(const void*, int)> cb) {
  auto in = std::make_unique<Inbound>();
  in->handle = std::move(cb);
  in->counters = std::make_unique<ChannelCounters>();
  add_inbound(channel, std::move(in));
}

void LcmComm::add_periodic(std::int64_t period_us, std::function<void()> fn) {
  periodic_.push_back({period_us, 0, std::move(fn)});
}

std::size_t LcmComm::group_of(std::string_view channel) const noexcept {
  return lcms_.size() == 1 ? 0 : static_cast<std::size_t>(direction_of(params_.prefix, channel));
}

lcm::LCM& LcmComm::lcm_of(std::string_view channel) noexcept { return *lcms_[group_of(channel)]; }

bool LcmComm::deliver(std::size_t g, std::string_view channel, const void* data, int size) {
  bool any = false;  // every subscription of the channel gets it, as with LCM
  for (Inbound* in : routes_[g]) {
    if (in->channel == channel) {
      in->handle(data, size);
      any = true;
    }
  }
  return any;
}

int LcmComm::publish_raw(const std::string& channel, const void* data, unsigned size) {
  return lcm_publish(lcm_of(channel).getUnderlyingLCM(), channel.c_str(), data, size);
}

std::vector<LcmComm::ReceiveGroup> LcmComm::receive_groups() const {
  std::vector<ReceiveGroup> v;
  for (std::size_t i = 0; i < lcms_.size(); ++i) {
    if (!receiving_[i]) continue;
    if (receivers_[i]) v.push_back({urls_[i], receivers_[i]->granted_recv_buf(), &receivers_[i]->counters()});
    else v.push_back({urls_[i], -1, nullptr});
  }
  return v;
}

void LcmComm::notify() noexcept {
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(event_fd_, &one, sizeof(one));
}

bool LcmComm::inject(const std::string& channel, const void* data, int size) {
  for (auto& in : inbound_) {
    if (in->channel == channel) {
      in->handle(data, size);
      return true;
    }
  }
  return false;
}

std::vector<std::pair<std::string, const ChannelCounters*>> LcmComm::channel_counters() const {
  std::vector<std::pair<std::string, const ChannelCounters*>> v;
  for (const auto& in : inbound_)
    if (in->validated) v.emplace_back(in->channel, in->counters.get());
  return v;
}

void LcmComm::start() {
  if (running_.exchange(true)) return;
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void LcmComm::stop() {
  if (!running_.load()) return;
  stop_ = true;
  notify();
  if (thread_.joinable()) thread_.join();
  running_ = false;
}

std::string LcmComm::realtime_message() const {
  std::lock_guard lk(rt_mu_);
  return rt_message_;
}

void LcmComm::run() {
  if (params_.rt_priority > 0) {
    const RealtimeStep st = set_fifo_priority(params_.rt_priority);
    prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
    std::lock_guard lk(rt_mu_);
    rt_message_ = (st.ok ? "comm thread " : "comm thread (best effort, continuing): ") + st.message;
  }
  // fds[0]: the eventfd; then one per group this process receives (its LCM instance).
  std::vector<pollfd> fds{{event_fd_, POLLIN, 0}};
  std::vector<std::size_t> rx;  // [fds index - 1]: the group
  for (std::size_t i = 0; i < lcms_.size(); ++i) {
    if (!receiving_[i]) continue;
    fds.push_back({receivers_[i] ? receivers_[i]->fd() : lcms_[i]->getFileno(), POLLIN, 0});
    rx.push_back(i);
  }
  const std::int64_t t0 = now_utime();
  for (auto& p : periodic_) p.next_us = t0;
  FloodPause flood;
  while (!stop_.load(std::memory_order_relaxed)) {
    // Periodic jobs, and the time until the next one bounds the wait.
    std::int64_t now = now_utime();
    int timeout_ms = 100;
    for (auto& p : periodic_) {
      if (now >= p.next_us) {
        p.fn();
        p.next_us += p.period_us;
        if (p.next_us < now) p.next_us = now + p.period_us;
      }
      timeout_ms = std::min<int>(timeout_ms, static_cast<int>((p.next_us - now + 999) / 1000));
    }
    for (auto& out : outbound_) out();  // anything queued before we slept
    flood.before_wait(now);
    const int rc = ::poll(fds.data(), static_cast<nfds_t>(fds.size()), std::max(timeout_ms, 0));
    if (rc <= 0) continue;
    if (fds[0].revents & POLLIN) {
      std::uint64_t v;
      [[maybe_unused]] const ssize_t n = ::read(event_fd_, &v, sizeof(v));
      for (auto& out : outbound_) out();
    }
    for (std::size_t k = 0; k < rx.size(); ++k) {
      if (!(fds[k + 1].revents & POLLIN)) continue;
      const std::size_t g = rx[k];
      if (receivers_[g]) {
        // At most kDrainBatches reads, then the periodic and outbound work again: under a flood
        // the socket stays readable and poll() returns at once.
        flood.count(receivers_[g]->drain(
            [this, g](std::string_view ch, const void* d, int n) { return deliver(g, ch, d, n); }, kDrainBatches));
      } else {
        while (lcms_[g]->handleTimeout(0) > 0) {  // everything LCM has buffered, without blocking
        }
      }
    }
  }
  for (auto& out : outbound_) out();  // flush on shutdown
}

}  // namespace phaselead::tools
