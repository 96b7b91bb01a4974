#pragma once
/// @file
/// @brief `Task<Reach>`: move the end effector onto a target point (report IV.1, IV.2).
#include <armxfer/core/error.hpp>
#include <armxfer/core/math.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/env/task.hpp>
#include <armxfer/kinematics/planar_arm.hpp>

#include <boost/hana/adapt_struct.hpp>
#include <boost/hana/define_struct.hpp>
#include <cstdint>
#include <string_view>

namespace armxfer {

/// Parameters of `Task<Reach>`. Lengths are in units of the arm's reach R.
struct ReachParams {
  double dq_max = 0.1;          ///< Joint increment (rad) of a unit action.
  double eps = 0.05;            ///< Success radius.
  double success_bonus = 10.0;  ///< r_s, added on the step that succeeds.
  double action_penalty = 0.01; ///< lambda, times |a|^2 of the normalised (clipped) action.
  int max_steps = 200;          ///< T_max: the episode is truncated after this many steps.
  double target_r_min = 0.2;    ///< Inner radius of the target annulus.
  double target_r_max = 0.95;   ///< Outer radius of the target annulus.
  double start_r_min = 0.2;     ///< Inner radius of the start end-effector annulus.
  double start_r_max = 0.95;    ///< Outer radius of the start end-effector annulus.

  /// Throws `std::invalid_argument` naming the first bad field and its value.
  void validate() const {
    require(std::isfinite(dq_max) && dq_max > 0 && dq_max <= 3.14159265358979, "task.dq_max", dq_max,
            "must be in (0, pi]");
    require(std::isfinite(eps) && eps > 0 && eps < 1, "task.eps", eps, "must be in (0, 1)");
    require_non_negative("task.success_bonus", success_bonus);
    require_non_negative("task.action_penalty", action_penalty);
    require(max_steps > 0, "task.max_steps", max_steps, "must be > 0");
    require(target_r_min >= 0 && target_r_min < target_r_max, "task.target_r_min", target_r_min,
            "must be >= 0 and < task.target_r_max");
    require(target_r_max <= 1, "task.target_r_max", target_r_max, "must be <= 1 (the reach)");
    require(start_r_min >= 0 && start_r_min < start_r_max, "task.start_r_min", start_r_min,
            "must be >= 0 and < task.start_r_max");
    require(start_r_max <= 1, "task.start_r_max", start_r_max, "must be <= 1 (the reach)");
  }
};

namespace detail {
/// Constants of one Reach step, hoisted out of the lane loop.
template <class S, int N>
struct ReachConstants {
  S dq_max, lambda, r_s, eps, inv_r;
  std::int32_t max_steps;
  S l[N];
};

/// The Reach step over lanes [lo, hi) of row-major N x B state (restrict parameters let the
/// compiler vectorize across lanes without alias checks).
template <class S, int N>
[[gnu::always_inline]] inline void reach_kernel(
    const ReachConstants<S, N> k, const Index B, const Index lo, const Index hi, const S* __restrict a,
    S* __restrict q, S* __restrict ee, const S* __restrict tg, std::int32_t* __restrict t, S* __restrict obs,
    S* __restrict rew, S* __restrict dist, std::uint8_t* __restrict succ, std::uint8_t* __restrict term,
    std::uint8_t* __restrict trunc) noexcept {
  const S inv_pi = S(1) / pi_v<S>;
#if defined(__clang__)  // clang cannot prove the strided rows independent; a sanitizer may still block it
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wpass-failed"
#pragma clang loop vectorize(assume_safety)
#endif
  for (Index b = lo; b < hi; ++b) {
    S asq = 0, theta = 0, x = 0, y = 0;
#pragma GCC unroll 16
    for (int j = 0; j < N; ++j) {
      const S aj = clamp(a[j * B + b], S(-1), S(1));
      asq += aj * aj;
      const S qj = clamp(q[j * B + b] + k.dq_max * aj, -pi_v<S>, pi_v<S>);
      q[j * B + b] = qj;
      obs[j * B + b] = qj * inv_pi;
      S sn, cs;
      kinematics::fk_link(qj, k.l[j], theta, x, y, sn, cs);
    }
    ee[b] = x;
    ee[B + b] = y;
    const S dx = tg[b] - x, dy = tg[B + b] - y;
    const S d = std::sqrt(dx * dx + dy * dy) * k.inv_r;
    const bool ok = d < k.eps;
    const std::int32_t tn = t[b] + 1;
    t[b] = tn;
    obs[N * B + b] = dx * k.inv_r;
    obs[(N + 1) * B + b] = dy * k.inv_r;
    dist[b] = d;
    rew[b] = -d - k.lambda * asq + (ok ? k.r_s : S(0));
    succ[b] = ok;
    term[b] = ok;
    trunc[b] = (!ok) & (tn >= k.max_steps);
  }
#if defined(__clang__)
#pragma clang diagnostic pop
#endif
}
}  // namespace detail

/// Reaching a target point with the end effector.
///
/// **Description.** A planar N-joint arm (base at the origin, total reach R) moves its end effector
/// to a target drawn uniformly in area over the annulus `[target_r_min, target_r_max] R`.
///
/// **Action space.** `[-1, 1]^N`: entries outside are clipped. Joint update
/// `q <- clip(q + dq_max * a, -pi, pi)`. A NaN or infinite entry throws `std::invalid_argument`.
///
/// **Observation space.** N + 2 entries, in order: `q / pi` (N, each in [-1, 1]), then
/// `(target - ee) / R` (2).
///
/// **Reward.** `-d - lambda |a|^2 + r_s [d < eps]`, with `d = |target - ee| / R` after the step and
/// `a` the clipped action.
///
/// **Start state.** From the episode seed alone: the target, then a start end-effector point drawn
/// the same way over `[start_r_min, start_r_max] R`; the start joints are
/// `PlanarArm::inverse_kinematics(start, Elbow::positive)` (closed form for N = 2, the uniform curl
/// for N >= 3). Every arm of the same reach gets the same target and start end-effector point.
///
/// **Termination.** Terminated when `d < eps` (success). **Truncation.** At `max_steps` steps.
///
/// **Parameters.** `ReachParams`.
template <>
struct Task<Reach> : TaskParams<ReachParams> {
  using TaskParams::TaskParams;
  using tag = Reach;            ///< The task tag.
  static constexpr int task_dim = 2;  ///< Observation entries after the joint block.
  static constexpr std::string_view name = "reach";  ///< Name used by the CLI and in files.

  /// Named observation blocks of an N-joint arm.
  template <int N>
  struct Layout {
    BOOST_HANA_DEFINE_STRUCT(Layout, (ObsBlock, joints), (ObsBlock, error));
  };
  /// The observation layout for N joints.
  template <int N>
  static constexpr Layout<N> layout() { return {ObsBlock{0, N}, ObsBlock{N, 2}}; }

  /// The batched state: the arm's only.
  template <class S, int N>
  using State = ArmState<S, N>;

  /// Draws target and start for lane `b` from `seed` and writes its observation.
  template <class Arm, int ObsDim>
  void reset(const Arm& arm, ArmState<typename Arm::scalar_type, Arm::dof>& s,
             StepBuffers<typename Arm::scalar_type, ObsDim>& out, Index b, std::uint64_t seed) const {
    using S = typename Arm::scalar_type;
    Rng rng(seed);
    const double R = arm.reach();
    s.target.col(b) = sample_annulus<S>(rng, params.target_r_min * R, params.target_r_max * R);
    const Vector<S, 2> start = sample_annulus<S>(rng, params.start_r_min * R, params.start_r_max * R);
    s.q.col(b) = arm.inverse_kinematics(start, Elbow::positive).q;
    s.ee.col(b) = arm.end_effector(s.q.col(b));
    s.t[b] = 0;
    const S inv_pi = S(1) / pi_v<S>, inv_r = S(1) / arm.reach();
    for (int j = 0; j < Arm::dof; ++j) out.observation(j, b) = s.q(j, b) * inv_pi;
    out.observation(Arm::dof, b) = (s.target(0, b) - s.ee(0, b)) * inv_r;
    out.observation(Arm::dof + 1, b) = (s.target(1, b) - s.ee(1, b)) * inv_r;
  }

  /// Steps lanes `[lo, hi)` with actions (N x B); one vectorizable pass.
  template <class Arm, int ObsDim>
  void step(const Arm& arm, ArmState<typename Arm::scalar_type, Arm::dof>& s,
            const Batch<typename Arm::scalar_type, Arm::dof>& actions,
            StepBuffers<typename Arm::scalar_type, ObsDim>& out, Index lo, Index hi) const {
    using S = typename Arm::scalar_type;
    detail::ReachConstants<S, Arm::dof> k;
    k.dq_max = S(params.dq_max);
    k.lambda = S(params.action_penalty);
    k.r_s = S(params.success_bonus);
    k.eps = S(params.eps);
    k.inv_r = S(1) / arm.reach();
    k.max_steps = params.max_steps;
    for (int j = 0; j < Arm::dof; ++j) k.l[j] = arm.length(j);
    detail::reach_kernel<S, Arm::dof>(k, s.size(), lo, hi, actions.data(), s.q.data(), s.ee.data(),
                                      s.target.data(), s.t.data(), out.observation.data(), out.reward.data(),
                                      out.distance.data(), out.success.data(), out.terminated.data(),
                                      out.truncated.data());
  }
};

}  // namespace armxfer

BOOST_HANA_ADAPT_STRUCT(armxfer::ReachParams, dq_max, eps, success_bonus, action_penalty, max_steps,
                        target_r_min, target_r_max, start_r_min, start_r_max);
