// Benchmarks of the shipped default compensator (issue 9): the whole one-port tick (receive +
// output, whole bank, AdaptiveParams::defaults()), each bank member alone, the start-up transient
// tick, the paper method's one-port tick at its shipped default (RbmflcParams{}), the bank with
// the model member a bilateral one-port session adds (members/model_member.hpp), and the adaptive
// two-port's halves: the follower's update (bank + scoring + collapse), the leader's regeneration.
// Each reports allocs/iter from the malloc-counting hook (must be 0).
// Run: build/bench/bench_adaptive --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "phaselead/compensation/adaptive_compensator.hpp"
#include "phaselead/compensation/adaptive_two_port.hpp"
#include "phaselead/compensation/command_window.hpp"
#include "phaselead/compensation/delay_compensator.hpp"
#include "phaselead/devices/viscoelastic_wall.hpp"
#include "phaselead/signals/signal_corpus.hpp"

using namespace phaselead;

namespace {

constexpr double kDt = 1e-3;
constexpr double kDelay = 0.1;  // [s] one-way delay of the tick's newest sample

const std::vector<double>& corpus_signal() {
  static const std::vector<double> y = signals::generate_signal(signals::SignalKind::kMixture, 1, 60.0, 1000.0);
  return y;
}

void report_allocs(benchmark::State& state, std::int64_t allocs) {
  state.counters["allocs/iter"] = benchmark::Counter(static_cast<double>(allocs), benchmark::Counter::kAvgIterations);
}

// One 1 kHz receiver tick: the sample taken kDelay ago arrives, then the output for now.
template <typename C, typename Scalar, int Dof>
void run_ticks(benchmark::State& state, C& c, std::int64_t warm) {
  const auto& y = corpus_signal();
  Eigen::Matrix<Scalar, Dof, 1> in, out;
  std::int64_t n = 0;
  auto tick = [&] {
    in.setConstant(static_cast<Scalar>(y[static_cast<std::size_t>(n) % y.size()]));
    const double ts = static_cast<double>(n) * kDt;
    c.receive(in, ts, n, ts + kDelay);
    c.output(ts + kDelay, out);
    ++n;
  };
  for (; n < warm;) tick();
  phaselead::testing::AllocationCounter allocs;
  for (auto _ : state) {
    tick();
    benchmark::DoNotOptimize(out.data());
  }
  report_allocs(state, allocs.count());
}

// Steady state: warmed through every gain sequence's start-up transient (60 s of samples).
template <typename Scalar, int Dof>
void BM_DefaultTick(benchmark::State& state) {
  AdaptiveCompensator<Scalar, Dof> c(AdaptiveParams::defaults(kDt));
  run_ticks<decltype(c), Scalar, Dof>(state, c, 60000);
  state.counters["members"] = c.bank().size();
  state.counters["gain_sequences"] = c.bank().gain_sequences();
}
BENCHMARK_TEMPLATE(BM_DefaultTick, double, 1);
BENCHMARK_TEMPLATE(BM_DefaultTick, float, 1);
BENCHMARK_TEMPLATE(BM_DefaultTick, double, 3);

// The first second after construction: the fast gain modes still run their O(N²) transient.
void BM_DefaultTickFirstSecond(benchmark::State& state) {
  AdaptiveCompensator<double, 1> c(AdaptiveParams::defaults(kDt));
  const auto& y = corpus_signal();
  Eigen::Matrix<double, 1, 1> in, out;
  std::int64_t n = 0;
  phaselead::testing::AllocationCounter allocs;
  for (auto _ : state) {
    if (n == 1000) {
      state.PauseTiming();
      c.reset();
      n = 0;
      state.ResumeTiming();
    }
    in[0] = y[static_cast<std::size_t>(n)];
    const double ts = static_cast<double>(n) * kDt;
    c.receive(in, ts, n, ts + kDelay);
    c.output(ts + kDelay, out);
    benchmark::DoNotOptimize(out.data());
    ++n;
  }
  report_allocs(state, allocs.count());
}
BENCHMARK(BM_DefaultTickFirstSecond);

// The paper method's one-port tick at its shipped default (RbmflcParams{}: N = 31, rotating).
void BM_PaperOnePortTick(benchmark::State& state) {
  CompensatorParams p;
  OnePortCompensator<double> c(p);
  run_ticks<decltype(c), double, 1>(state, c, 20000);
}
BENCHMARK(BM_PaperOnePortTick);

// The leader's tick with the shipped bank plus the model member, fed its contexts: the command
// sent now goes into the window, the follower sample of `delay` ago arrives with its state (on
// the command it tracked `delay` before that, pressing 0.23 .. 0.27 m into the paper's wall at
// 0.22 m), the model member re-simulates `delay` of follower ticks. Arg: one-way delay [ms].
void BM_BankWithModelTick(benchmark::State& state) {
  const double delay = static_cast<double>(state.range(0)) * 1e-3;
  AdaptiveParams a = AdaptiveParams::defaults(kDt);
  a.bank.of<ModelMember>() = {ModelMemberParams{}};
  AdaptiveCompensator<double, 1> c(a);
  CommandWindow window(a.bank.of<ModelMember>()[0].model.history_capacity, 1);
  const ViscoelasticWall<double, 1> wall{};
  Eigen::Matrix<double, 1, 1> x, v, f, out;
  auto press = [&](double t) {
    x[0] = 0.25 + 0.02 * std::sin(2 * M_PI * t);
    v[0] = 0.02 * 2 * M_PI * std::cos(2 * M_PI * t);
  };
  std::int64_t n = 0;
  auto tick = [&] {
    const double t = static_cast<double>(n) * kDt;
    press(t);
    window.push(to_utime(t), x, v);
    const CommandHistory h = window.view();
    const double ts = t - delay, tracked = ts - delay;
    if (tracked >= 0) {
      press(tracked);
      f[0] = wall.magnitude(x, v);
      const RemoteState remote{{x.data(), 1}, {v.data(), 1}, to_utime(tracked)};
      c.receive(f, ts, n, t, &remote, &h);
    }
    c.output(t, out, &h);
    ++n;
  };
  for (; n < 60000;) tick();
  if (!c.bank().members<ModelMember>()[0].model().environment().has_model()) state.SkipWithError("no contact model after warm-up");
  phaselead::testing::AllocationCounter allocs;
  for (auto _ : state) {
    tick();
    benchmark::DoNotOptimize(out.data());
  }
  report_allocs(state, allocs.count());
  state.counters["members"] = c.bank().size();
}
BENCHMARK(BM_BankWithModelTick)->Arg(60)->Arg(100);

// Each member alone (a one-member bank, mixer included), at the shipped parameters.
void BM_Member(benchmark::State& state) {
  AdaptiveParams p = AdaptiveParams::defaults(kDt);
  p.bank = p.bank.only(static_cast<int>(state.range(0)));
  AdaptiveCompensator<double, 1> c(p);
  state.SetLabel(c.bank().name(0));
  run_ticks<decltype(c), double, 1>(state, c, 60000);
}
BENCHMARK(BM_Member)->DenseRange(0, AdaptiveParams::defaults().bank.size() - 1);

// The bank's two halves in the steady state: update every member, predict every member.
void BM_BankReceive(benchmark::State& state) {
  PredictorBank<double, 1> b(AdaptiveParams::defaults(kDt).bank);
  const auto& y = corpus_signal();
  Eigen::Matrix<double, 1, 1> in;
  std::int64_t n = 0;
  for (; n < 60000; ++n) {
    in[0] = y[static_cast<std::size_t>(n)];
    b.receive(in, static_cast<double>(n) * kDt);
  }
  phaselead::testing::AllocationCounter allocs;
  for (auto _ : state) {
    in[0] = y[static_cast<std::size_t>(n) % y.size()];
    b.receive(in, static_cast<double>(n) * kDt);
    ++n;
  }
  report_allocs(state, allocs.count());
}
BENCHMARK(BM_BankReceive);

void BM_BankPredict(benchmark::State& state) {
  PredictorBank<double, 1> b(AdaptiveParams::defaults(kDt).bank);
  Eigen::Matrix<double, 1, 1> in;
  for (std::int64_t n = 0; n < 3000; ++n) {
    in[0] = corpus_signal()[static_cast<std::size_t>(n)];
    b.receive(in, static_cast<double>(n) * kDt);
  }
  PredictorBank<double, 1>::Predictions out(b.size(), 1);
  double t = 3.0;
  phaselead::testing::AllocationCounter allocs;
  for (auto _ : state) {
    b.predict(t, out);
    t += 1e-6;
    benchmark::DoNotOptimize(out.data());
  }
  report_allocs(state, allocs.count());
}
BENCHMARK(BM_BankPredict);

// Adaptive two-port, follower side: one source sample (score, update, predict at D̂, collapse).
void BM_TwoPortSourceUpdate(benchmark::State& state) {
  AdaptiveTwoPortSource<double, 1> src(AdaptiveParams::defaults(kDt), kDelay);
  const auto& y = corpus_signal();
  Eigen::Matrix<double, 1, 1> in;
  std::int64_t n = 0;
  for (; n < 60000; ++n) {
    in[0] = y[static_cast<std::size_t>(n)];
    src.update(in, static_cast<double>(n) * kDt);
  }
  phaselead::testing::AllocationCounter allocs;
  for (auto _ : state) {
    in[0] = y[static_cast<std::size_t>(n) % y.size()];
    src.update(in, static_cast<double>(n) * kDt);
    ++n;
    benchmark::DoNotOptimize(src.coefficients().data());
  }
  report_allocs(state, allocs.count());
  state.counters["numbers/dof"] = src.layout().size;
}
BENCHMARK(BM_TwoPortSourceUpdate);

// Adaptive two-port, leader side: one tick's receive + output of the mixture.
void BM_TwoPortRegeneratorTick(benchmark::State& state) {
  const AdaptiveParams a = AdaptiveParams::defaults(kDt);
  AdaptiveTwoPortSource<double, 1> src(a, kDelay);
  AdaptiveTwoPortRegenerator<double, 1> regen(a);
  Eigen::Matrix<double, 1, 1> in, out;
  for (std::int64_t n = 0; n < 3000; ++n) {
    in[0] = corpus_signal()[static_cast<std::size_t>(n)];
    src.update(in, static_cast<double>(n) * kDt);
  }
  double t = 3.0;
  phaselead::testing::AllocationCounter allocs;
  for (auto _ : state) {
    regen.receive(src.coefficients(), t - kDelay);
    regen.output(t, out);
    t += 1e-3;
    benchmark::DoNotOptimize(out.data());
  }
  report_allocs(state, allocs.count());
}
BENCHMARK(BM_TwoPortRegeneratorTick);

}  // namespace
