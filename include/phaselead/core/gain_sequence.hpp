#pragma once
// The data-independent half of the R-BMFLC update (SPEC §2, paper eq. 7 and 13):
//   R ← λ R + x xᵀ,   K = (R + δI)⁻¹ x.
// K depends only on the kernel times, never on the signal, so one GainSequence serves every DOF
// (and every signal of a tuning batch) that shares a time base.
//
// Four ways to compute it, all giving the same K (the fast ones within a stated tolerance):
//  - kReference:     the literal form: Cholesky factorisation and solve every update, O(N³).
//  - kRecursive:     O(N²), any timing: R kept up to date, K from a conjugate-gradient solve
//                    preconditioned by a Cholesky factor refreshed every cg_refactor_interval
//                    updates and warm-started with the previous gain rotated to the new time.
//  - kRotating:      O(N), uniform update times, any grid. The kernel obeys x_{n+1} = Q x_n with Q an
//                    orthogonal block rotation, so R_n = Q R_{n-1} Qᵀ + λⁿ x₀x₀ᵀ and therefore
//                    K_n = Q K_{n-1} + O(λⁿ): once the start-up transient has decayed the gain is the
//                    steady gain rotated. It is computed from an anchor, K_n = Q(t_n − t_a) K_a, so
//                    rounding never accumulates.
//  - kPeriodicTable: O(N), uniform update times, commensurate grid (SPEC §2): one converged period of
//                    the literal gains is tabulated at construction and indexed by n mod P.
// The fast modes run the recursive update (solved to rounding level) through the start-up
// transient and switch over once ‖K_n − Q K_{n−1}‖ ≤ steady_tolerance ‖K_n‖, a test that needs no
// knowledge of the steady state, or at the latest after 37 correlation memories (λⁿ < 1e-16).
#include <algorithm>
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "phaselead/core/harmonic_basis.hpp"
#include "phaselead/detail/enum_names.hpp"

namespace phaselead {

enum class GainUpdate { kReference, kRecursive, kRotating, kPeriodicTable };

inline constexpr detail::EnumNames<GainUpdate, 4> kGainUpdateNames{{
    {GainUpdate::kReference, "reference"},
    {GainUpdate::kRecursive, "recursive"},
    {GainUpdate::kRotating, "rotating"},
    {GainUpdate::kPeriodicTable, "table"},
}};

inline const char* to_string(GainUpdate u) { return detail::name_of(kGainUpdateNames, u); }
/// Throws std::invalid_argument naming the accepted spellings.
inline GainUpdate gain_update_from_string(const std::string& s) {
  if (const auto u = detail::value_named(kGainUpdateNames, s)) return *u;
  throw std::invalid_argument("unknown update '" + s + "' (" + detail::names_list(kGainUpdateNames) + ")");
}

struct GainParams {
  HarmonicGrid grid{};
  double lambda = 0.98;             ///< correlation forgetting factor per update, (0, 1]
  double delta = 0.1;               ///< regularisation δ ≥ 0 (δ = 0 needs R to become full rank)
  double update_dt = 1e-3;          ///< [s] nominal time between updates (kRotating, kPeriodicTable)
  GainUpdate update = GainUpdate::kRotating;
  double steady_tolerance = 1e-11;  ///< relative ‖K − QK_prev‖ that ends the transient (fast modes)
  double cg_tolerance = 1e-11;      ///< relative residual of the kRecursive solve
  int cg_max_iterations = 16;       ///< per update (bounded time for real-time use)
  int cg_refactor_interval = 64;    ///< kRecursive: updates between preconditioner refactorisations
  std::size_t table_max_bytes = std::size_t{256} << 20;  ///< kPeriodicTable memory cap

  void validate() const {
    grid.validate();
    if (!(lambda > 0.0 && lambda <= 1.0))
      throw std::invalid_argument("lambda must be in (0, 1] (got " + std::to_string(lambda) + ")");
    if (!(delta >= 0.0) || !std::isfinite(delta))
      throw std::invalid_argument("delta must be >= 0 (got " + std::to_string(delta) + ")");
    if (!(update_dt > 0.0) || !std::isfinite(update_dt))
      throw std::invalid_argument("update_dt must be > 0 (got " + std::to_string(update_dt) + ")");
    if (cg_max_iterations < 1) throw std::invalid_argument("cg_max_iterations must be >= 1");
    if (cg_refactor_interval < 1) throw std::invalid_argument("cg_refactor_interval must be >= 1");
  }
};

/// Period, in updates, of the kernel sequence X(n·dt): the smallest P with f_min·P·dt and
/// df·P·dt both integers (to 1e-9). Returns 0 if there is none up to `max_period`.
inline std::int64_t kernel_period(const HarmonicGrid& g, double dt, std::int64_t max_period) {
  auto is_int = [](double v) { return std::abs(v - std::round(v)) < 1e-9 * std::max(1.0, std::abs(v)); };
  for (std::int64_t p = 1; p <= max_period; ++p)
    if (is_int(g.f_min * p * dt) && is_int(g.df * p * dt)) return p;
  return 0;
}

/// One converged period of literal gains, K[n mod P] for the kernel times t_n = n·dt.
/// Built once (heap) and shared between every sequence with the same parameters.
template <typename Scalar, int L>
struct PeriodicGainTable {
  static constexpr int N = kernel_size_of(L);
  std::int64_t period = 0;
  int size = 0;
  std::vector<Scalar> gains;  // period × size, row n is K[n]
  double build_seconds = 0.0;
  std::int64_t transient_updates = 0;  // literal updates before the steady state was reached
  double closure_error = 0.0;          // ‖K_literal[P + n_c] − table[n_c mod P]‖ / ‖K‖ check

  [[nodiscard]] const Scalar* row(std::int64_t n) const noexcept {
    std::int64_t m = n % period;
    if (m < 0) m += period;
    return gains.data() + m * size;
  }
  static std::shared_ptr<const PeriodicGainTable> shared(const GainParams& p);
};

template <typename Scalar, int L = Eigen::Dynamic>
class GainSequence {
 public:
  static constexpr int N = kernel_size_of(L);
  using Basis = HarmonicBasis<Scalar, L>;
  using Kernel = typename Basis::Kernel;
  using Matrix = Eigen::Matrix<Scalar, N, N>;
  using HalfVector = Eigen::Matrix<Scalar, L, 1>;

  explicit GainSequence(const GainParams& p) : p_(p), basis_(p.grid) {
    p_.validate();
    const int n = basis_.size(), l = basis_.harmonics();
    x_ = Kernel::Zero(n);
    k_ = Kernel::Zero(n);
    k_anchor_ = Kernel::Zero(n);
    r_.setZero(n, n);
    a_.setZero(n, n);
    llt_ = Eigen::LLT<Matrix>(n);
    res_ = Kernel::Zero(n);
    z_ = Kernel::Zero(n);
    dir_ = Kernel::Zero(n);
    adir_ = Kernel::Zero(n);
    rot_sin_ = HalfVector::Zero(l);
    rot_cos_ = HalfVector::Zero(l);
    if (p_.update == GainUpdate::kPeriodicTable) table_ = PeriodicGainTable<Scalar, L>::shared(p_);
    // The preconditioner must not go stale within the correlation memory 1/(1−λ): refresh it at
    // least every tenth of a memory (and at most every cg_refactor_interval updates).
    const double memory = p_.lambda < 1.0 ? 1.0 / (1.0 - p_.lambda) : 1e12;
    refactor_interval_ = static_cast<std::int64_t>(
        std::clamp(std::floor(0.1 * memory), 1.0, static_cast<double>(p_.cg_refactor_interval)));
    decay_steps_ = p_.lambda < 1.0 ? static_cast<std::int64_t>(std::ceil(37.0 * memory))
                                   : std::numeric_limits<std::int64_t>::max();
    reset();
  }

  void reset() noexcept {
    r_.setZero();
    k_.setZero();
    steps_ = 0;
    steady_ = false;
    irregular_ = 0;
    cg_iterations_ = 0;
  }

  /// Advances to kernel time t: computes x = X(t) and K. No allocation.
  void step(double t) noexcept {
    const bool first = steps_ == 0;
    const double h = first ? 0.0 : t - t_prev_;
    if (!first && uses_uniform_time() && std::abs(h - p_.update_dt) > 1e-9 + 1e-6 * p_.update_dt) ++irregular_;
    basis_.evaluate(t, x_);
    switch (p_.update) {
      case GainUpdate::kReference: literal(); break;
      case GainUpdate::kRecursive: recursive(h, first); break;
      case GainUpdate::kRotating:
      case GainUpdate::kPeriodicTable: fast(t, h, first); break;
    }
    t_prev_ = t;
    ++steps_;
  }

  [[nodiscard]] const Kernel& kernel() const noexcept { return x_; }
  [[nodiscard]] const Kernel& gain() const noexcept { return k_; }
  [[nodiscard]] const Basis& basis() const noexcept { return basis_; }
  [[nodiscard]] const GainParams& params() const noexcept { return p_; }
  [[nodiscard]] std::int64_t steps() const noexcept { return steps_; }
  /// True once a fast mode has left the literal start-up transient.
  [[nodiscard]] bool steady() const noexcept { return steady_; }
  /// Updates whose spacing differed from update_dt in a mode that assumes uniform time.
  [[nodiscard]] std::int64_t irregular_steps() const noexcept { return irregular_; }
  [[nodiscard]] std::int64_t cg_iterations() const noexcept { return cg_iterations_; }
  [[nodiscard]] std::shared_ptr<const PeriodicGainTable<Scalar, L>> table() const { return table_; }

 private:
  // The literal update in single precision is only accurate to ~1e-5: never ask for more.
  [[nodiscard]] double steady_tolerance() const noexcept {
    return std::max(p_.steady_tolerance, 1000.0 * static_cast<double>(Eigen::NumTraits<Scalar>::epsilon()));
  }
  [[nodiscard]] bool uses_uniform_time() const noexcept {
    return p_.update == GainUpdate::kRotating || p_.update == GainUpdate::kPeriodicTable;
  }

  void update_correlation() noexcept {
    r_ *= Scalar(p_.lambda);
    r_.noalias() += x_ * x_.transpose();  // eq. 7
  }

  void literal() noexcept {
    update_correlation();
    a_ = r_;
    a_.diagonal().array() += Scalar(p_.delta);
    llt_.compute(a_);
    k_ = x_;
    llt_.solveInPlace(k_);  // eq. 13 gain: (R + δI)⁻¹ x
  }

  // v ← Q(h) v: rotate every (sin, cos) pair of v by 2π f_k h.
  template <typename Derived>
  void rotate(double h, Eigen::MatrixBase<Derived>& v) noexcept {
    basis_.rotation(h, rot_sin_, rot_cos_);
    const int l = basis_.harmonics();
    for (int k = 0; k < l; ++k) {
      const Scalar s = v[1 + k], c = v[1 + l + k];
      v[1 + k] = s * rot_cos_[k] + c * rot_sin_[k];
      v[1 + l + k] = c * rot_cos_[k] - s * rot_sin_[k];
    }
  }

  // Preconditioned CG on (R + δI) K = x. The preconditioner is an exact Cholesky factor of
  // R + δI refreshed every cg_refactor_interval updates (one O(N³) factorisation amortised over
  // the interval: O(N²) per update on average); R drifts little within an interval, so a couple of
  // iterations reach the tolerance, whatever the timing.
  void recursive(double h, bool first, bool transient = false) noexcept {
    update_correlation();
    const Scalar delta = Scalar(p_.delta);
    if (steps_ % refactor_interval_ == 0) {
      a_ = r_;
      a_.diagonal().array() += delta;
      llt_.compute(a_);
      k_ = x_;
      llt_.solveInPlace(k_);  // exact at refactorisation
      return;
    }
    if (!first) rotate(h, k_);  // warm start: exact in the steady state with uniform timing
    res_.noalias() = x_ - r_ * k_;
    res_ -= delta * k_;
    // In the fast modes' transient, solve to rounding level so the steady test below compares
    // the rotated gain with the exact one, as the literal update would.
    // (Never below what Scalar can resolve: float stops at ~1e-5 instead of iterating to the cap.)
    const double eps = static_cast<double>(Eigen::NumTraits<Scalar>::epsilon());
    const Scalar stop = Scalar(std::max(transient ? 1e-3 * steady_tolerance() : p_.cg_tolerance, 100.0 * eps)) * x_.norm();
    if (!transient && res_.norm() <= stop) return;
    z_ = res_;
    llt_.solveInPlace(z_);  // ≈ (R + δI)⁻¹ r = K_exact − Q K_prev
    if (transient && static_cast<double>(z_.norm()) <= steady_tolerance() * static_cast<double>(k_.norm())) {
      steady_ = true;  // the rotated gain is the gain: the start-up transient has decayed
      return;
    }
    dir_ = z_;
    Scalar rz = res_.dot(z_);
    for (int it = 0; it < p_.cg_max_iterations; ++it) {
      adir_.noalias() = r_ * dir_;
      adir_ += delta * dir_;
      const Scalar step = rz / dir_.dot(adir_);
      k_ += step * dir_;
      res_ -= step * adir_;
      ++cg_iterations_;
      if (res_.norm() <= stop) break;
      z_ = res_;
      llt_.solveInPlace(z_);
      const Scalar rz_next = res_.dot(z_);
      dir_ = z_ + (rz_next / rz) * dir_;
      rz = rz_next;
    }
    // With a badly conditioned R + δI the rounding noise of any solve can exceed the steady
    // tolerance; the transient is O(λⁿ), so after 37 correlation memories (λⁿ < 1e-16) it has
    // decayed whatever the test says.
    if (transient && steps_ >= decay_steps_) steady_ = true;
  }

  void fast(double t, double h, bool first) noexcept {
    if (!steady_) {
      recursive(h, first, /*transient=*/true);
      if (steady_) {
        k_anchor_ = k_;
        t_anchor_ = t;
      }
      return;
    }
    if (p_.update == GainUpdate::kPeriodicTable) {
      const auto n = static_cast<std::int64_t>(std::llround(t / p_.update_dt));
      k_ = Eigen::Map<const Kernel>(table_->row(n), basis_.size());
    } else {
      k_ = k_anchor_;
      rotate(t - t_anchor_, k_);
    }
  }

  GainParams p_;
  Basis basis_;
  Kernel x_, k_, k_anchor_, res_, z_, dir_, adir_;
  Matrix r_, a_;
  Eigen::LLT<Matrix> llt_;
  HalfVector rot_sin_, rot_cos_;
  std::shared_ptr<const PeriodicGainTable<Scalar, L>> table_;
  double t_prev_ = 0.0, t_anchor_ = 0.0;
  std::int64_t steps_ = 0, irregular_ = 0, cg_iterations_ = 0, refactor_interval_ = 1, decay_steps_ = 0;
  bool steady_ = false;
};

template <typename Scalar, int L>
std::shared_ptr<const PeriodicGainTable<Scalar, L>> PeriodicGainTable<Scalar, L>::shared(const GainParams& p) {
  using Key = std::tuple<double, double, double, double, double, double, double>;
  static std::mutex mutex;
  static std::map<Key, std::weak_ptr<const PeriodicGainTable>> cache;
  const Key key{p.grid.f_min, p.grid.f_max, p.grid.df, p.lambda, p.delta, p.update_dt, p.steady_tolerance};
  std::lock_guard<std::mutex> lock(mutex);
  if (auto hit = cache[key].lock()) return hit;

  const int n = p.grid.kernel_size();
  const std::int64_t max_period =
      static_cast<std::int64_t>(p.table_max_bytes / (sizeof(Scalar) * static_cast<std::size_t>(n)));
  const std::int64_t period = kernel_period(p.grid, p.update_dt, max_period);
  if (period == 0)
    throw std::invalid_argument(
        "periodic gain table: the grid (f_min, df) and update_dt have no common period within the "
        "memory cap; use the 'rotating' or 'recursive' update, or a grid on multiples of a base frequency");
  const auto t0 = std::chrono::steady_clock::now();
  auto table = std::make_shared<PeriodicGainTable>();
  table->period = period;
  table->size = n;
  table->gains.resize(static_cast<std::size_t>(period * n));
  // Build with the literal update in double from a cold start at t = 0.
  GainParams lit = p;
  lit.update = GainUpdate::kRotating;  // literal through the transient, detects the steady state
  GainSequence<double, L> seq(lit);
  std::int64_t k = 0;
  while (!seq.steady()) {
    seq.step(static_cast<double>(k) * p.update_dt);
    ++k;
    if (k > 20 * period + 100000000 || (p.lambda >= 1.0 && k > 20 * period))
      throw std::invalid_argument(
          "periodic gain table: the gain never reached a steady state (lambda = 1 never forgets the start); "
          "use the 'reference' or 'recursive' update");
  }
  table->transient_updates = k;
  // One full period of literal gains (not rotated ones: the table holds the literal values).
  GainParams ref = p;
  ref.update = GainUpdate::kReference;
  GainSequence<double, L> lit_seq(ref);
  for (std::int64_t j = 0; j < k + period + 1; ++j) {
    lit_seq.step(static_cast<double>(j) * p.update_dt);
    if (j >= k && j < k + period) {
      const std::int64_t m = j % period;
      for (int i = 0; i < n; ++i) table->gains[static_cast<std::size_t>(m * n + i)] = static_cast<Scalar>(lit_seq.gain()[i]);
    }
  }
  {
    const std::int64_t m = (k + period) % period;
    double num = 0, den = 0;
    for (int i = 0; i < n; ++i) {
      const double d = lit_seq.gain()[i] - static_cast<double>(table->gains[static_cast<std::size_t>(m * n + i)]);
      num += d * d;
      den += lit_seq.gain()[i] * lit_seq.gain()[i];
    }
    table->closure_error = std::sqrt(num / std::max(den, 1e-300));
  }
  table->build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  cache[key] = table;
  return table;
}

}  // namespace phaselead
