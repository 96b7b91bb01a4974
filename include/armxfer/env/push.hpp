#pragma once
/// @file
/// @brief `Task<Push>`: push a ball onto a target with the end effector (report IV.3).
#include <armxfer/core/error.hpp>
#include <armxfer/core/math.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/env/task.hpp>
#include <armxfer/kinematics/planar_arm.hpp>

#include <boost/hana/adapt_struct.hpp>
#include <boost/hana/define_struct.hpp>
#include <cmath>
#include <cstdint>
#include <string_view>

namespace armxfer {

/// Parameters of `Task<Push>`. Lengths are in units of the arm's reach R.
struct PushParams {
  double dq_max = 0.1;          ///< Joint increment (rad) of a unit action.
  double eps = 0.05;            ///< Success: ball centre within eps of the target.
  double success_bonus = 10.0;  ///< r_s, added on the step that succeeds.
  double action_penalty = 0.01; ///< lambda, times |a|^2 of the clipped action.
  double alpha = 1.0;           ///< Weight of the end-effector-to-ball distance.
  double beta = 1.0;            ///< Weight of the ball-to-target distance.
  int max_steps = 200;          ///< The episode is truncated after this many steps.
  double ball_radius = 0.05;    ///< Ball radius.
  double ee_radius = 0.02;      ///< End-effector contact radius.
  double ball_r_min = 0.3;      ///< Inner radius of the start-ball annulus.
  double ball_r_max = 0.7;      ///< Outer radius of the start-ball annulus.
  double push_min = 0.15;       ///< Minimum start distance from ball to target.
  double push_max = 0.35;       ///< Maximum start distance from ball to target.
  double target_r_min = 0.2;    ///< Targets lie in this annulus too (inner radius).
  double target_r_max = 0.85;   ///< Outer radius of the target annulus.
  double start_r_min = 0.2;     ///< Inner radius of the start end-effector annulus.
  double start_r_max = 0.95;    ///< Outer radius of the start end-effector annulus.
  double start_clearance = 0.05;///< Minimum start gap between the end effector and the ball surface.

  /// Largest radius of the ball centre: R - (ball_radius + ee_radius), so that the end effector
  /// can always get behind the ball.
  [[nodiscard]] double ball_limit() const noexcept { return 1.0 - ball_radius - ee_radius; }

  /// Throws `std::invalid_argument` naming the first bad field and its value.
  void validate() const {
    require(std::isfinite(dq_max) && dq_max > 0 && dq_max <= 3.14159265358979, "task.dq_max", dq_max,
            "must be in (0, pi]");
    require(std::isfinite(eps) && eps > 0 && eps < 1, "task.eps", eps, "must be in (0, 1)");
    require_non_negative("task.success_bonus", success_bonus);
    require_non_negative("task.action_penalty", action_penalty);
    require_non_negative("task.alpha", alpha);
    require_non_negative("task.beta", beta);
    require(max_steps > 0, "task.max_steps", max_steps, "must be > 0");
    require_positive("task.ball_radius", ball_radius);
    require_positive("task.ee_radius", ee_radius);
    require(ball_radius + ee_radius <= 0.25, "task.ball_radius", ball_radius,
            "too large: ball_radius + ee_radius must be <= 0.25 of the reach");
    require(ball_r_min >= 0 && ball_r_min < ball_r_max, "task.ball_r_min", ball_r_min,
            "must be >= 0 and < task.ball_r_max");
    require(ball_r_max <= ball_limit(), "task.ball_r_max", ball_r_max,
            "must be <= 1 - ball_radius - ee_radius");
    require(push_min > 0 && push_min <= push_max, "task.push_min", push_min, "must be > 0 and <= task.push_max");
    require(push_max < 2, "task.push_max", push_max, "must be < 2 (the workspace diameter)");
    require(target_r_min >= 0 && target_r_min < target_r_max, "task.target_r_min", target_r_min,
            "must be >= 0 and < task.target_r_max");
    require(target_r_max <= ball_limit(), "task.target_r_max", target_r_max,
            "must be <= 1 - ball_radius - ee_radius");
    require(start_r_min >= 0 && start_r_min < start_r_max, "task.start_r_min", start_r_min,
            "must be >= 0 and < task.start_r_max");
    require(start_r_max <= 1, "task.start_r_max", start_r_max, "must be <= 1 (the reach)");
    require_non_negative("task.start_clearance", start_clearance);
  }
};

/// The state of Push: the arm's, and the ball centres (world frame, the arm's length unit).
template <class Scalar, int N>
struct PushState : ArmState<Scalar, N> {
  Batch<Scalar, 2> ball;  ///< Ball centres.

  /// Allocates B columns.
  void resize(Index batch) {
    ArmState<Scalar, N>::resize(batch);
    ball.setZero(2, batch);
  }
  /// The fields `save` writes, in order.
  static constexpr std::string_view fields = "q,ee,target,ball";
  /// Writes the arm's fields, then the balls.
  template <class Writer>
  void save(Writer& w) const {
    ArmState<Scalar, N>::save(w);
    w.write_matrix(ball);
  }
  /// Reads the fields written by `save`.
  template <class Reader>
  void load(Reader& r) {
    ArmState<Scalar, N>::load(r);
    r.read_matrix(ball, "env balls");
  }
};

/// The state with a ball that every task carried before tasks owned their state.
template <class Scalar, int N>
using TaskState [[deprecated("use Task<Tag>::State<Scalar, N> (ArmState or PushState)")]] = PushState<Scalar, N>;

/// Kinematic push of a ball by an end effector moving from `e0` to `e1` in one step.
///
/// The contact disc has radius `rc = ball_radius + ee_radius` around the ball centre. The first
/// contact along the straight swept segment is found exactly (no tunnelling, whatever the step
/// length); from there the ball moves along the contact normal by the projection of the remaining
/// motion. Afterwards the ball never overlaps the end effector (it is moved to distance `rc` if
/// needed) and its centre stays within `limit` of the origin (it slides along that circle).
template <class Scalar>
inline Vector<Scalar, 2> push_ball(const Vector<Scalar, 2>& e0, const Vector<Scalar, 2>& e1,
                                   Vector<Scalar, 2> ball, Scalar rc, Scalar limit) noexcept {
  const Vector<Scalar, 2> d = e1 - e0, f = e0 - ball;
  const Scalar a = d.squaredNorm(), bq = 2 * f.dot(d), c = f.squaredNorm() - rc * rc;
  if (a > Scalar(0)) {
    Scalar tc = -1;
    if (c <= 0) {
      tc = 0;
    } else {
      const Scalar disc = bq * bq - 4 * a * c;
      if (disc >= 0) tc = (-bq - std::sqrt(disc)) / (2 * a);
    }
    if (tc >= 0 && tc <= 1) {
      const Vector<Scalar, 2> pc = e0 + tc * d;
      Vector<Scalar, 2> n = ball - pc;
      const Scalar nn = n.norm();
      if (nn > Scalar(0)) {
        n /= nn;
        const Scalar push = (1 - tc) * d.dot(n);
        if (push > 0) ball += push * n;
      }
    }
  }
  // Never overlap the end effector after the step.
  Vector<Scalar, 2> v = ball - e1;
  Scalar vn = v.norm();
  if (vn < rc) {
    ball = vn > Scalar(0) ? Vector<Scalar, 2>(e1 + v * (rc / vn)) : Vector<Scalar, 2>(e1 + Vector<Scalar, 2>(rc, 0));
  }
  // Stay in the workspace; if clamping makes it overlap, slide along the limit circle.
  const Scalar bn = ball.norm();
  if (bn > limit) {
    ball *= limit / bn;
    v = ball - e1;
    vn = v.norm();
    if (vn < rc) {
      // Intersections of |x| = limit and |x - e1| = rc; take the one nearest the clamped ball.
      const Scalar e = e1.norm();
      const Scalar along = (limit * limit - rc * rc + e * e) / (2 * e);
      const Scalar h2 = limit * limit - along * along;
      const Scalar h = h2 > 0 ? std::sqrt(h2) : Scalar(0);
      const Vector<Scalar, 2> u = e1 / e, perp(-u.y(), u.x());
      const Vector<Scalar, 2> p1 = along * u + h * perp, p2 = along * u - h * perp;
      ball = (p1 - ball).squaredNorm() <= (p2 - ball).squaredNorm() ? p1 : p2;
    }
  }
  return ball;
}

/// Pushing a ball onto a target.
///
/// **Description.** A planar N-joint arm pushes a ball (radius `ball_radius R`) by touching it with
/// its end effector (contact radius `ee_radius R`); see `push_ball` for the contact model. The ball
/// starts in the annulus `[ball_r_min, ball_r_max] R`, the target at a distance in
/// `[push_min, push_max] R` from it, inside `[target_r_min, target_r_max] R`.
///
/// **Action space.** `[-1, 1]^N`, clipped; `q <- clip(q + dq_max * a, -pi, pi)`; NaN or infinite
/// entries throw `std::invalid_argument`.
///
/// **Observation space.** N + 8 entries, in order: `q / pi` (N), `ee / R` (2), `ball / R` (2),
/// `target / R` (2), `d_eb / R` (1, end effector to ball centre), `d_bt / R` (1, ball centre to target).
///
/// **Reward.** `-alpha d_eb - beta d_bt - lambda |a|^2 + r_s [d_bt < eps]` (distances in reaches).
///
/// **Start state.** From the episode seed alone (identical for every arm of the same reach): ball,
/// then target (rejection sampling, at most 64 tries, then the point at `push_min` towards the
/// origin), then a start end-effector point at least `start_clearance` from the ball's contact
/// disc; joints by `PlanarArm::inverse_kinematics(start, Elbow::positive)`.
///
/// **Termination.** When `d_bt < eps`. **Truncation.** At `max_steps` steps.
///
/// **Parameters.** `PushParams`.
template <>
struct Task<Push> : TaskParams<PushParams> {
  using TaskParams::TaskParams;
  using tag = Push;             ///< The task tag.    ///< Parameter struct.
  static constexpr int task_dim = 8;  ///< Observation entries after the joint block.
  static constexpr std::string_view name = "push";  ///< Name used by the CLI and in files.

  /// Named observation blocks of an N-joint arm.
  template <int N>
  struct Layout {
    BOOST_HANA_DEFINE_STRUCT(Layout, (ObsBlock, joints), (ObsBlock, end_effector), (ObsBlock, ball),
                             (ObsBlock, target), (ObsBlock, d_eb), (ObsBlock, d_bt));
  };
  /// The observation layout for N joints.
  template <int N>
  static constexpr Layout<N> layout() {
    return {ObsBlock{0, N}, ObsBlock{N, 2}, ObsBlock{N + 2, 2}, ObsBlock{N + 4, 2}, ObsBlock{N + 6, 1},
            ObsBlock{N + 7, 1}};
  }

  /// The batched state: the arm's, and the ball.
  template <class S, int N>
  using State = PushState<S, N>;

  /// Draws ball, target and start for lane `b` from `seed` and writes its observation.
  template <class Arm, int ObsDim>
  void reset(const Arm& arm, PushState<typename Arm::scalar_type, Arm::dof>& s,
             StepBuffers<typename Arm::scalar_type, ObsDim>& out, Index b, std::uint64_t seed) const {
    using S = typename Arm::scalar_type;
    Rng rng(seed);
    const double R = arm.reach();
    const Vector<S, 2> ball = sample_annulus<S>(rng, params.ball_r_min * R, params.ball_r_max * R);
    Vector<S, 2> target = Vector<S, 2>::Zero();
    bool found = false;
    for (int attempt = 0; attempt < 64 && !found; ++attempt) {
      const double r = (params.push_min + (params.push_max - params.push_min) * rng.uniform()) * R;
      const double phi = 6.283185307179586476925 * rng.uniform();
      target = ball + Vector<S, 2>(S(r * std::cos(phi)), S(r * std::sin(phi)));
      const double tr = target.template cast<double>().norm();
      found = tr >= params.target_r_min * R && tr <= params.target_r_max * R;
    }
    if (!found) target = ball - ball.normalized() * S(params.push_min * R);
    const double clear = (params.ball_radius + params.ee_radius + params.start_clearance) * R;
    Vector<S, 2> start = sample_annulus<S>(rng, params.start_r_min * R, params.start_r_max * R);
    for (int attempt = 0; attempt < 64 && (start - ball).template cast<double>().norm() < clear; ++attempt)
      start = sample_annulus<S>(rng, params.start_r_min * R, params.start_r_max * R);
    if ((start - ball).template cast<double>().norm() < clear)  // fall back: opposite side of the origin
      start = -ball.normalized() * S(std::max(params.start_r_min, 0.3) * R);
    s.ball.col(b) = ball;
    s.target.col(b) = target;
    s.q.col(b) = arm.inverse_kinematics(start, Elbow::positive).q;
    s.ee.col(b) = arm.end_effector(s.q.col(b));
    s.t[b] = 0;
    observe(arm, s, out, b);
  }

  /// Steps lanes `[lo, hi)`.
  template <class Arm, int ObsDim>
  void step(const Arm& arm, PushState<typename Arm::scalar_type, Arm::dof>& s,
            const Batch<typename Arm::scalar_type, Arm::dof>& actions,
            StepBuffers<typename Arm::scalar_type, ObsDim>& out, Index lo, Index hi) const {
    using S = typename Arm::scalar_type;
    constexpr int N = Arm::dof;
    const S dq_max = S(params.dq_max), lam = S(params.action_penalty), rs = S(params.success_bonus);
    const S alpha = S(params.alpha), beta = S(params.beta), eps = S(params.eps);
    const S R = arm.reach(), inv_r = S(1) / R;
    const S rc = S((params.ball_radius + params.ee_radius)) * R, limit = S(params.ball_limit()) * R;
    for (Index b = lo; b < hi; ++b) {
      S asq = 0;
      for (int j = 0; j < N; ++j) {
        const S aj = clamp(actions(j, b), S(-1), S(1));
        asq += aj * aj;
        s.q(j, b) = clamp(s.q(j, b) + dq_max * aj, -pi_v<S>, pi_v<S>);
      }
      const Vector<S, 2> e0 = s.ee.col(b);
      const Vector<S, 2> e1 = arm.end_effector(s.q.col(b));
      s.ee.col(b) = e1;
      s.ball.col(b) = push_ball<S>(e0, e1, s.ball.col(b), rc, limit);
      s.t[b] += 1;
      const S d_eb = (s.ball.col(b) - e1).norm() * inv_r;
      const S d_bt = (s.target.col(b) - s.ball.col(b)).norm() * inv_r;
      const bool ok = d_bt < eps;
      out.reward[b] = -alpha * d_eb - beta * d_bt - lam * asq + (ok ? rs : S(0));
      out.distance[b] = d_bt;
      out.success[b] = ok;
      out.terminated[b] = ok;
      out.truncated[b] = !ok && s.t[b] >= params.max_steps;
      write_obs(arm, s, out, b, d_eb, d_bt);
    }
  }

  /// Writes the observation of lane `b` from the state.
  template <class Arm, int ObsDim>
  void observe(const Arm& arm, const PushState<typename Arm::scalar_type, Arm::dof>& s,
               StepBuffers<typename Arm::scalar_type, ObsDim>& out, Index b) const {
    using S = typename Arm::scalar_type;
    const S inv_r = S(1) / arm.reach();
    write_obs(arm, s, out, b, (s.ball.col(b) - s.ee.col(b)).norm() * inv_r,
              (s.target.col(b) - s.ball.col(b)).norm() * inv_r);
  }

 private:
  template <class Arm, int ObsDim, class S>
  static void write_obs(const Arm& arm, const PushState<S, Arm::dof>& s, StepBuffers<S, ObsDim>& out, Index b,
                        S d_eb, S d_bt) {
    constexpr int N = Arm::dof;
    const S inv_pi = S(1) / pi_v<S>, inv_r = S(1) / arm.reach();
    for (int j = 0; j < N; ++j) out.observation(j, b) = s.q(j, b) * inv_pi;
    for (int k = 0; k < 2; ++k) {
      out.observation(N + k, b) = s.ee(k, b) * inv_r;
      out.observation(N + 2 + k, b) = s.ball(k, b) * inv_r;
      out.observation(N + 4 + k, b) = s.target(k, b) * inv_r;
    }
    out.observation(N + 6, b) = d_eb;
    out.observation(N + 7, b) = d_bt;
  }
};

}  // namespace armxfer

BOOST_HANA_ADAPT_STRUCT(armxfer::PushParams, dq_max, eps, success_bonus, action_penalty, alpha, beta, max_steps,
                        ball_radius, ee_radius, ball_r_min, ball_r_max, push_min, push_max, target_r_min,
                        target_r_max, start_r_min, start_r_max, start_clearance);
