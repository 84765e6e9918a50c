#pragma once
// The adaptive bank's mixture in *horizon form*: what the adaptive two-port sends (SPEC §3,
// adaptive_two_port.hpp). Every member of a PredictorBank predicts, for the horizon τ = t − t_s
// past its newest sample, a fixed function of τ with a few coefficients:
//     R-BMFLC          W_mᵀ X_m(t_s + ξ_m τ)   (+ its trend's p + v τ + a τ²/2)
//     linear           y + ξ_l v τ
//     Kalman           p + ξ_k v τ + ξ_k² a τ²/2
//     damped trend     y + v τ_d (1 − e^(−τ/τ_d))
//     hold             y
// so the mixture Σ_m w_m ŷ_m(τ), per DOF, is
//     Σ_g c_gᵀ X_g(t_s + ξ_g τ) + c_0 + c_1 (τ/u) + c_2 (τ/u)² + Σ_d b_d (1 − e^(−τ/τ_d)),
// with the horizon unit u = 0.1 s (kHorizonUnit_s): c_1, c_2 are changes over 0.1 s, so every
// coefficient is in the signal's unit and the wire's weight bound means the same for all of them;
// one harmonic block c_g per distinct (grid, ξ) of the R-BMFLC members (members sharing both add
// their weighted W into one block), three polynomial coefficients and one per damped member. The
// layout depends only on the bank's parameters, so source and receiver build it alike; the
// coefficients are one vector per DOF of size() numbers (the shipped bank: 31 + 61 + 43 + 3 + 2 =
// 140, against the 256 a FollowerWeights message carries per DOF).
#include <cstddef>
#include <stdexcept>
#include <vector>

#include "phaselead/compensation/predictor_bank.hpp"

namespace phaselead {

struct MixtureLayout {
  static constexpr double kHorizonUnit_s = 0.1;  ///< u [s]: c_1, c_2 multiply τ/u, (τ/u)²
  struct HarmonicBlock {
    HarmonicGrid grid;
    double xi = 1.0;  ///< the members' ξ: kernel time t_s + ξ τ
    int offset = 0;   ///< first coefficient of the block
    int size = 0;     ///< kernel size N
  };
  std::vector<HarmonicBlock> blocks;
  std::vector<int> member_block;  ///< R-BMFLC member i (bank order) -> its block
  std::vector<double> damping_s;  ///< τ_d of each damped member (bank order)
  int poly_offset = 0;            ///< c_0, c_1, c_2
  int damped_offset = 0;          ///< b_0 ...
  int size = 0;                   ///< coefficients per DOF

  MixtureLayout() = default;
  explicit MixtureLayout(const PredictorBankParams& p) {
    p.validate();
    int offset = 0;
    for (const auto& m : p.rbmflc) {
      int found = -1;
      for (std::size_t b = 0; b < blocks.size(); ++b) {
        const auto& g = blocks[b].grid;
        if (g.f_min == m.grid.f_min && g.f_max == m.grid.f_max && g.df == m.grid.df && blocks[b].xi == m.xi)
          found = static_cast<int>(b);
      }
      if (found < 0) {
        found = static_cast<int>(blocks.size());
        blocks.push_back({m.grid, m.xi, offset, m.grid.kernel_size()});
        offset += m.grid.kernel_size();
      }
      member_block.push_back(found);
    }
    poly_offset = offset;
    damped_offset = poly_offset + 3;
    for (const auto& d : p.damped) damping_s.push_back(d.damping_s);
    size = damped_offset + static_cast<int>(damping_s.size());
  }
};

}  // namespace phaselead
