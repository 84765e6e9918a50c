#pragma once
// Model-mediated bank member: the follower's loop and its identified contact run forward from
// the newest follower sample under the leader's own commands sent since
// (ModelMediatedPredictor, model_mediated_predictor.hpp: a Smith predictor of the remote side).
// It reads the contexts the bank passes (member_context.hpp): with each sample the follower's
// reported state (MemberSample::remote: position, velocity, the leader command it tracked), and
// with each query the leader's sent commands (MemberQuery::commands, e.g. a CommandWindow,
// command_window.hpp). Without them -- a sample without a remote state, a query without
// commands, offline tools, the two-port source -- it predicts the newest sample itself (hold),
// as the predictor does with no contact model yet. It is scored by its realised error like every
// member, so free space, a wall it has not identified and a wrong model are the mixer's to handle.
// It predicts for the receiver's actual time (MemberQuery::actual_time()): a phase lead ξ of the
// bank's output does not apply to it, as it does not to predictor = "model".
// Its parameters are the session's follower (its station's gains, its device: the scenario
// reader builds them), so AdaptiveParams::defaults does not ship one; a bilateral one-port
// session adds it (src/simulate/system.cpp). The identifier needs a fixed DOF count: with
// Dof = Eigen::Dynamic the member is the hold. No horizon form and no own block: the adaptive
// two-port counts it as hold. Allocation-free and noexcept after construction.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

#include "phaselead/compensation/members/member_context.hpp"
#include "phaselead/compensation/model_mediated_predictor.hpp"

namespace phaselead {

struct ModelMemberParams {
  std::string name = "model";
  ModelMediatedParams model{};
  void validate() const { model.validate(); }
};

/// A CommandHistory (member_context.hpp) with LeaderCommandHistory's look-ups, which
/// ModelMediatedPredictor::predict replays. Non-owning; allocation-free for a fixed Dof.
template <class Scalar, int Dof>
class CommandHistoryView {
 public:
  using V = Eigen::Matrix<Scalar, Dof, 1>;
  explicit CommandHistoryView(const CommandHistory& h) noexcept : h_(h) {}

  /// Index of the newest command sent at or before `utime`, -1 if none (binary search).
  [[nodiscard]] int index_at(std::int64_t utime) const noexcept {
    const auto it = std::upper_bound(h_.utimes.begin(), h_.utimes.end(), utime);
    return static_cast<int>(it - h_.utimes.begin()) - 1;
  }
  [[nodiscard]] int size() const noexcept { return static_cast<int>(h_.utimes.size()); }
  [[nodiscard]] std::int64_t time(int i) const noexcept { return h_.utimes[static_cast<std::size_t>(i)]; }
  [[nodiscard]] V position(int i) const noexcept { return row(h_.positions, i); }
  [[nodiscard]] V velocity(int i) const noexcept { return h_.velocities.empty() ? V(V::Zero()) : row(h_.velocities, i); }

 private:
  V row(std::span<const double> a, int i) const noexcept {
    V v;
    for (int d = 0; d < Dof; ++d) v[d] = Scalar(a[static_cast<std::size_t>(i * Dof + d)]);
    return v;
  }
  const CommandHistory& h_;
};

template <typename S, int Dof = 1>
class ModelMember {
  static constexpr bool kModelled = Dof != Eigen::Dynamic;
  struct NoModel {
    explicit NoModel(const ModelMediatedParams&) {}
    void reset() noexcept {}
  };

 public:
  using Scalar = S;
  static constexpr int kDof = Dof;
  static constexpr std::string_view kKind = "model";
  static constexpr bool has_horizon_form = false;
  using Params = ModelMemberParams;
  using Sample = Eigen::Matrix<Scalar, Dof, 1>;
  using Model = std::conditional_t<kModelled, ModelMediatedPredictor<S, Dof>, NoModel>;

  ModelMember(const Params& p, const BankSettings& s, int dof) : model_(p.model) {
    if (std::abs(s.update_dt - p.model.follower.dt) > 1e-12 * s.update_dt)
      throw std::invalid_argument("bank member " + p.name + ": the model's follower loop period must equal the bank's sample period");
    y_ = Sample::Zero(dof);
    tmp_ = Sample::Zero(dof);
  }

  void reset() noexcept {
    model_.reset();
    y_.setZero();
    modelled_ = false;
  }

  template <class Y>
  void receive(const MemberSample<Y>& s) noexcept {
    y_ = s.y;
    modelled_ = false;
    if constexpr (kModelled) {
      const RemoteState* r = s.remote;
      if (r == nullptr || r->position.size() < std::size_t(Dof) || r->velocity.size() < std::size_t(Dof)) return;
      typename Model::RemoteState state;
      for (int d = 0; d < Dof; ++d) {
        state.position[d] = Scalar(r->position[static_cast<std::size_t>(d)]);
        state.velocity[d] = Scalar(r->velocity[static_cast<std::size_t>(d)]);
      }
      state.tracked_utime = r->command_utime == RemoteState::kUnknownCommand ? kNoTrackedState : r->command_utime;
      model_.receive(y_, s.ts, state);
      modelled_ = true;
    }
  }

  void predict(const MemberQuery& q, MemberRow<Scalar, Dof> out) const noexcept {
    if constexpr (kModelled) {
      if (modelled_ && q.commands != nullptr && q.commands->dof == Dof) {
        model_.predict(q.actual_time(), CommandHistoryView<Scalar, Dof>(*q.commands), tmp_);
        out = tmp_.transpose();
        return;
      }
    }
    out = y_.transpose();
  }

  /// The model (its identified contact: model().environment()); fixed Dof only.
  [[nodiscard]] const Model& model() const noexcept { return model_; }
  /// Whether the newest sample came with the follower's state (else the member holds).
  [[nodiscard]] bool modelled() const noexcept { return modelled_; }

 private:
  Model model_;
  Sample y_;
  mutable Sample tmp_;
  bool modelled_ = false;
};

}  // namespace phaselead
