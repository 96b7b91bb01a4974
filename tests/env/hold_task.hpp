#pragma once
// A task defined outside the library, to show what a third task needs: `Task<Hold>`, keep the end
// effector within `eps` of a target for `hold_steps` consecutive steps. Its state extends
// `ArmState` with a per-lane counter; nothing in Reach, Push, Env or VecEnv names it.
#include <armxfer/core/error.hpp>
#include <armxfer/core/math.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/env/task.hpp>
#include <armxfer/kinematics/planar_arm.hpp>

#include <boost/hana/adapt_struct.hpp>
#include <cstdint>
#include <string_view>

namespace hold_task {

/// Tag of the hold task.
struct Hold {};

/// Parameters; lengths in reaches.
struct HoldParams {
  double dq_max = 0.1;          ///< Joint increment (rad) of a unit action.
  double eps = 0.08;            ///< Radius around the target that counts as holding.
  int hold_steps = 5;           ///< Consecutive steps inside `eps` that end the episode in success.
  double success_bonus = 10.0;  ///< Added on the step that succeeds.
  double action_penalty = 0.01; ///< Times |a|^2 of the clipped action.
  int max_steps = 100;          ///< Truncation.

  void validate() const {
    armxfer::require(eps > 0 && eps < 1, "task.eps", eps, "must be in (0, 1)");
    armxfer::require(hold_steps > 0, "task.hold_steps", hold_steps, "must be > 0");
    armxfer::require(max_steps > 0, "task.max_steps", max_steps, "must be > 0");
  }
};

/// The arm's state and the steps held so far in each lane.
template <class S, int N>
struct HoldState : armxfer::ArmState<S, N> {
  Eigen::Array<std::int32_t, 1, Eigen::Dynamic> held;  ///< Consecutive steps inside `eps`.

  void resize(armxfer::Index batch) {
    armxfer::ArmState<S, N>::resize(batch);
    held.setZero(batch);
  }
  static constexpr std::string_view fields = "q,ee,target,held";
  template <class Writer>
  void save(Writer& w) const {
    armxfer::ArmState<S, N>::save(w);
    w.write_matrix(held);
  }
  template <class Reader>
  void load(Reader& r) {
    armxfer::ArmState<S, N>::load(r);
    r.read_matrix(held, "env hold counters");
  }
};

}  // namespace hold_task

template <>
struct armxfer::Task<hold_task::Hold> : armxfer::TaskParams<hold_task::HoldParams> {
  using TaskParams::TaskParams;
  using tag = hold_task::Hold;
  static constexpr int task_dim = 3;  // target - ee (2, in reaches), held / hold_steps (1)
  static constexpr std::string_view name = "hold";
  template <int N>
  struct Layout {
    ObsBlock joints, error, held;
  };
  template <int N>
  static constexpr Layout<N> layout() {
    return {ObsBlock{0, N}, ObsBlock{N, 2}, ObsBlock{N + 2, 1}};
  }
  template <class S, int N>
  using State = hold_task::HoldState<S, N>;

  template <class Arm, int ObsDim>
  void reset(const Arm& arm, State<typename Arm::scalar_type, Arm::dof>& s,
             StepBuffers<typename Arm::scalar_type, ObsDim>& out, Index b, std::uint64_t seed) const {
    using S = typename Arm::scalar_type;
    Rng rng(seed);
    const double R = arm.reach();
    s.target.col(b) = sample_annulus<S>(rng, 0.3 * R, 0.9 * R);
    s.q.col(b) = arm.inverse_kinematics(sample_annulus<S>(rng, 0.3 * R, 0.9 * R), Elbow::positive).q;
    s.ee.col(b) = arm.end_effector(s.q.col(b));
    s.t[b] = 0;
    s.held[b] = 0;
    observe(arm, s, out, b);
  }

  template <class Arm, int ObsDim>
  void step(const Arm& arm, State<typename Arm::scalar_type, Arm::dof>& s,
            const Batch<typename Arm::scalar_type, Arm::dof>& actions,
            StepBuffers<typename Arm::scalar_type, ObsDim>& out, Index lo, Index hi) const {
    using S = typename Arm::scalar_type;
    const S inv_r = S(1) / arm.reach();
    for (Index b = lo; b < hi; ++b) {
      S asq = 0;
      for (int j = 0; j < Arm::dof; ++j) {
        const S aj = clamp(actions(j, b), S(-1), S(1));
        asq += aj * aj;
        s.q(j, b) = clamp(s.q(j, b) + S(params.dq_max) * aj, -pi_v<S>, pi_v<S>);
      }
      s.ee.col(b) = arm.end_effector(s.q.col(b));
      s.t[b] += 1;
      const S d = (s.target.col(b) - s.ee.col(b)).norm() * inv_r;
      s.held[b] = d < S(params.eps) ? s.held[b] + 1 : 0;
      const bool ok = s.held[b] >= params.hold_steps;
      out.reward[b] = -d - S(params.action_penalty) * asq + (ok ? S(params.success_bonus) : S(0));
      out.distance[b] = d;
      out.success[b] = ok;
      out.terminated[b] = ok;
      out.truncated[b] = !ok && s.t[b] >= params.max_steps;
      observe(arm, s, out, b);
    }
  }

  template <class Arm, int ObsDim>
  void observe(const Arm& arm, const State<typename Arm::scalar_type, Arm::dof>& s,
               StepBuffers<typename Arm::scalar_type, ObsDim>& out, Index b) const {
    using S = typename Arm::scalar_type;
    constexpr int N = Arm::dof;
    const S inv_r = S(1) / arm.reach();
    for (int j = 0; j < N; ++j) out.observation(j, b) = s.q(j, b) / pi_v<S>;
    out.observation(N, b) = (s.target(0, b) - s.ee(0, b)) * inv_r;
    out.observation(N + 1, b) = (s.target(1, b) - s.ee(1, b)) * inv_r;
    out.observation(N + 2, b) = S(s.held[b]) / S(params.hold_steps);
  }
};

BOOST_HANA_ADAPT_STRUCT(hold_task::HoldParams, dq_max, eps, hold_steps, success_bonus, action_penalty, max_steps);
