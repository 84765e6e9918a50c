#pragma once
// The tuner's hot loop, several signals abreast (sim/tuning.hpp, SteadyOnePortBatch::run).
//
// The rotated-frame one-port update (tuning.hpp's file comment) of one signal is a chain of
// dependent additions per sample: the prediction X(t_0)ᵀV sums the L rotated cosine weights one
// after the other, so one signal at a time the loop waits on the adder's latency. Here K signals
// share the gain and run side by side (element q of lane k at q·K + k): each lane does exactly
// the arithmetic of the one-signal loop, in the same order, and the K independent chains fill the
// vector units instead of waiting on each other.
//
// The readout W̃ᵀc (c = X(t_0 + τ)) is summed in one fixed order, `steady_readout_order`: four
// partial sums over q mod 4, then (s0 + s2) + (s1 + s3), the two elements of the last whole pair,
// the odd element last. That is the order of Eigen's dot product with two-double (SSE2) packets,
// so on the tools' default target the result is bit for bit SteadyOnePortBatch::run_reference
// (tests/test_tuning.cpp); with wider packets or FMA contraction they differ by rounding only.
//
// Lanes come in pairs (one SSE2 register, the tools' default target); a block has 2, 4, 6 or 8.
// Allocation-free: the caller owns the scratch (2 N K doubles) and the lane-major signals.
#include <algorithm>
#include <cstdint>

namespace phaselead {

/// Sums of one (readout, lane): Σ(y_L − y)², Σ(y_d − y)², count (the tuner's ErrorSums).
struct LaneSums {
  double comp = 0.0, delayed = 0.0;
  std::int64_t count = 0;
};

/// What every lane shares: the rotation by −Δt per harmonic, the steady gain K̃, α, and the
/// readouts (delay [samples], first scored output index, kernel X(t_0 + τ) of N values).
struct SteadyLaneProblem {
  int harmonics = 0;             ///< L; N = 2L + 1
  int samples = 0;               ///< T
  const double* rot_c = nullptr;  ///< cos(2π f_q Δt), L values
  const double* rot_s = nullptr;  ///< sin(2π f_q Δt), L values
  const double* gain = nullptr;   ///< K̃, N values
  double alpha = 1.0;
  int readouts = 0;
  const int* delay = nullptr;     ///< per readout
  const int* first = nullptr;     ///< per readout
  const double* kernel = nullptr;  ///< readouts × N, readout-major
};

/// Two lanes in one SSE2 register (GCC/Clang vector extension): element-wise IEEE arithmetic, so
/// each lane computes exactly what the scalar expression computes.
using LanePair = double __attribute__((vector_size(16)));
inline LanePair load_pair(const double* p) {
  LanePair v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
inline void store_pair(double* p, LanePair v) { __builtin_memcpy(p, &v, sizeof v); }

/// x · c over q < n in the fixed readout order (see the file comment); x[q] = w[q·K + k].
template <int K>
inline void steady_readout_order(const double* c, const double* w, int n, double* out) {
  constexpr int P = K / 2;
  LanePair a0[P] = {}, a1[P] = {}, a2[P] = {}, a3[P] = {};
  int q = 0;
  for (; q + 4 <= n; q += 4) {
    const double c0 = c[q], c1 = c[q + 1], c2 = c[q + 2], c3 = c[q + 3];
    const double* w0 = w + q * K;
    for (int k = 0; k < P; ++k) {
      a0[k] += c0 * load_pair(w0 + 2 * k);
      a1[k] += c1 * load_pair(w0 + K + 2 * k);
      a2[k] += c2 * load_pair(w0 + 2 * K + 2 * k);
      a3[k] += c3 * load_pair(w0 + 3 * K + 2 * k);
    }
  }
  LanePair r0[P], r1[P];
  for (int k = 0; k < P; ++k) {
    r0[k] = a0[k] + a2[k];
    r1[k] = a1[k] + a3[k];
  }
  if (q + 2 <= n) {
    for (int k = 0; k < P; ++k) {
      r0[k] += c[q] * load_pair(w + q * K + 2 * k);
      r1[k] += c[q + 1] * load_pair(w + (q + 1) * K + 2 * k);
    }
    q += 2;
  }
  LanePair res[P];
  for (int k = 0; k < P; ++k) res[k] = r0[k] + r1[k];
  for (; q < n; ++q)
    for (int k = 0; k < P; ++k) res[k] += c[q] * load_pair(w + q * K + 2 * k);
  for (int k = 0; k < P; ++k) store_pair(out + 2 * k, res[k]);
}

/// V = Q_1ᵀ W̃ (every pair rotated by −Δt) and the prediction X(t_0)ᵀV = V_0 + Σ cos rows, summed
/// in q order, for K lanes (w and v: N·K).
template <int K>
inline void steady_rotate_lanes(const double* w, double* v, const double* rc, const double* rs, int l, LanePair* pred) {
  constexpr int P = K / 2;
  for (int k = 0; k < P; ++k) {
    pred[k] = load_pair(w + 2 * k);
    store_pair(v + 2 * k, pred[k]);
  }
  for (int q = 0; q < l; ++q) {
    const double cq = rc[q], sq = rs[q];
    const double* ws = w + (1 + q) * K;
    const double* wc = w + (1 + l + q) * K;
    double* vs = v + (1 + q) * K;
    double* vc = v + (1 + l + q) * K;
    for (int k = 0; k < P; ++k) {
      const LanePair sn = load_pair(ws + 2 * k), cs = load_pair(wc + 2 * k);
      store_pair(vs + 2 * k, sn * cq - cs * sq);
      const LanePair cn = cs * cq + sn * sq;
      store_pair(vc + 2 * k, cn);
      pred[k] += cn;
    }
  }
}

/// W̃ = α V + K̃ e for K lanes (v and w: N·K).
template <int K>
inline void steady_update_lanes(const double* v, double* w, const double* kg, double alpha, const LanePair* e, int n) {
  constexpr int P = K / 2;
  for (int q = 0; q < n; ++q) {
    const double g = kg[q];
    for (int k = 0; k < P; ++k) store_pair(w + q * K + 2 * k, alpha * load_pair(v + q * K + 2 * k) + g * e[k]);
  }
}

/// Runs K lanes (K even) over all samples. y: T × K, lane-major (y[s·K + k]); sums: readouts × K
/// (only the first `scored` lanes are accumulated; the others may hold any finite data);
/// scratch: 2 N K doubles.
template <int K>
void steady_lanes(const SteadyLaneProblem& p, const double* y, int scored, LaneSums* sums, double* scratch) {
  static_assert(K % 2 == 0, "lanes come in pairs");
  constexpr int P = K / 2;
  const int l = p.harmonics, n = 2 * l + 1, T = p.samples;
  double* w = scratch;
  double* v = scratch + n * K;
  std::fill(w, w + n * K, 0.0);
  for (int s = 0; s < T; ++s) {
    const double* ys = y + static_cast<std::int64_t>(s) * K;
    LanePair pred[P], e[P];
    steady_rotate_lanes<K>(w, v, p.rot_c, p.rot_s, l, pred);
    for (int k = 0; k < P; ++k) e[k] = load_pair(ys + 2 * k) - pred[k];
    steady_update_lanes<K>(v, w, p.gain, p.alpha, e, n);
    for (int r = 0; r < p.readouts; ++r) {
      const int idx = s + p.delay[r];
      if (idx >= T || idx < p.first[r]) continue;
      double yl[K];
      steady_readout_order<K>(p.kernel + static_cast<std::int64_t>(r) * n, w, n, yl);
      const double* yi = y + static_cast<std::int64_t>(idx) * K;
      LaneSums* acc = sums + static_cast<std::int64_t>(r) * K;
      for (int k = 0; k < scored; ++k) {
        const double ec = yl[k] - yi[k], ed = ys[k] - yi[k];
        acc[k].comp += ec * ec;
        acc[k].delayed += ed * ed;
        ++acc[k].count;
      }
    }
  }
}

/// Lanes per block for `remaining` signals: blocks of 8, the rest rounded up to 2, 4, 6 or 8.
inline int steady_lane_block(int remaining) {
  if (remaining >= 7) return 8;
  if (remaining >= 5) return 6;
  if (remaining >= 3) return 4;
  return 2;
}

/// steady_lanes for a runtime block width (one of steady_lane_block's).
inline void steady_lanes_dispatch(int lanes, const SteadyLaneProblem& p, const double* y, int scored, LaneSums* sums,
                                  double* scratch) {
  switch (lanes) {
    case 2: return steady_lanes<2>(p, y, scored, sums, scratch);
    case 4: return steady_lanes<4>(p, y, scored, sums, scratch);
    case 6: return steady_lanes<6>(p, y, scored, sums, scratch);
    default: return steady_lanes<8>(p, y, scored, sums, scratch);
  }
}

}  // namespace phaselead
