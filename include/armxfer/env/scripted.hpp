#pragma once
/// @file
/// @brief Scripted controllers: `ScriptedReach<Arm>` and `ScriptedPush<Arm>` (joint-space planners).
///
/// Both are true policies of the observation (they model `PolicyFor<P, Env<Arm, Task<...>>>`):
/// they recover the joints, the end effector, the target and the ball from the observation alone
/// and keep only a small fixed-size plan between steps (re-planned when the observation shows
/// a new episode or a moved ball). They never allocate and make no virtual calls.
///
/// Why joint space: a greedy task-space controller (Jacobian pseudo-inverse on the end-effector
/// error) gets trapped by the `[-pi, pi]` joint limits. Here a goal configuration is chosen by
/// inverse kinematics *inside* the limits, and the arm moves along the straight joint-space segment
/// to it, which the box-shaped limits always contain.
#include <armxfer/core/math.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/env/env.hpp>
#include <armxfer/kinematics/planar_arm.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace armxfer {

namespace detail {

/// Largest absolute joint difference: the number of `dq_max` steps a joint-space move needs.
template <class S, int N>
S max_joint_distance(const Vector<S, N>& a, const Vector<S, N>& b) noexcept {
  return (a - b).cwiseAbs().maxCoeff();
}

/// Distance from point `p` to the segment `[a, b]`.
template <class S>
S segment_point_distance(const Vector<S, 2>& a, const Vector<S, 2>& b, const Vector<S, 2>& p) noexcept {
  const Vector<S, 2> d = b - a;
  const S dd = d.squaredNorm();
  const S t = dd > S(0) ? clamp((p - a).dot(d) / dd, S(0), S(1)) : S(0);
  return (a + t * d - p).norm();
}

/// A fixed-capacity list of distinct joint configurations (no allocation).
template <class S, int N, int Capacity>
struct ConfigList {
  std::array<Vector<S, N>, Capacity> q;  ///< Entries [0, size).
  int size = 0;                          ///< Number of entries.

  /// Adds `c` unless full or within `tol` (max-norm) of an entry.
  void add(const Vector<S, N>& c, S tol = S(1e-3)) noexcept {
    if (size >= Capacity) return;
    for (int i = 0; i < size; ++i)
      if (max_joint_distance<S, N>(q[static_cast<std::size_t>(i)], c) < tol) return;
    q[static_cast<std::size_t>(size++)] = c;
  }
};

/// Inverse-kinematics solutions of point `p` inside the joint limits, from deterministic starts.
///
/// N = 2: both closed-form elbow branches. N >= 3: the uniform curl of both branches, damped least
/// squares from `q_now`, from `q_now` turned so its end effector points at `p`, and from the
/// mirrored `q_now`. Only successful solutions are kept.
template <class Arm, int Capacity>
void ik_candidates(const Arm& arm, const typename Arm::Point& p, const typename Arm::Configuration& q_now,
                   ConfigList<typename Arm::scalar_type, Arm::dof, Capacity>& out) {
  using S = typename Arm::scalar_type;
  constexpr int N = Arm::dof;
  auto add = [&](const IkResult<S, N>& r) {
    if (r.success) out.add(r.q);
  };
  add(arm.inverse_kinematics(p, Elbow::positive));
  add(arm.inverse_kinematics(p, Elbow::negative));
  if constexpr (N >= 3) {
    add(arm.inverse_kinematics_from(p, q_now));
    const typename Arm::Point e = arm.end_effector(q_now);
    const S turn = std::atan2(p.y(), p.x()) - std::atan2(e.y(), e.x());
    typename Arm::Configuration r = q_now;
    r[0] = wrap_angle(r[0] + turn);
    add(arm.inverse_kinematics_from(p, r));
    typename Arm::Configuration m = -q_now;
    add(arm.inverse_kinematics_from(p, m));
    const typename Arm::Point em = arm.end_effector(m);
    m[0] = wrap_angle(m[0] + std::atan2(p.y(), p.x()) - std::atan2(em.y(), em.x()));
    add(arm.inverse_kinematics_from(p, m));
  }
}

}  // namespace detail

/// Scripted reaching: inverse kinematics to a goal configuration, then bounded joint steps.
///
/// On a new target (recovered from the observation as `ee(q) + R * error`), the goal is the
/// inverse-kinematics solution (see `detail::ik_candidates`) with the smallest max-joint distance
/// from the current joints; each step's action is `clip((q_goal - q) / dq_max, -1, 1)`. The
/// joint-space path stays inside the box limits, so every reachable target is reached within
/// `ceil(max_j |q_goal_j - q_j| / dq_max)` <= 63 steps at the defaults.
template <class Arm>
class ScriptedReach {
 public:
  using arm_type = Arm;                          ///< The arm.
  using Scalar = typename Arm::scalar_type;      ///< Scalar type.
  static constexpr int dof = Arm::dof;           ///< Joints.
  static constexpr int obs_dim = dof + 2;        ///< Observation size of `Env<Arm, Task<Reach>>`.
  static constexpr int act_dim = dof;            ///< Action size.
  using Observation = Vector<Scalar, obs_dim>;   ///< Observation vector.
  using Action = Vector<Scalar, act_dim>;        ///< Action vector in [-1, 1]^N.
  using Configuration = typename Arm::Configuration;  ///< Joint angles.
  using Point = typename Arm::Point;             ///< A world point.

  /// A controller of `arm` whose unit action moves a joint by `dq_max` rad.
  explicit ScriptedReach(Arm arm = Arm::uniform(), double dq_max = ReachParams{}.dq_max)
      : arm_(arm), dq_max_(static_cast<Scalar>(dq_max)) {
    require(std::isfinite(dq_max) && dq_max > 0, "ScriptedReach: dq_max", dq_max, "must be finite and > 0");
  }
  /// A controller for `env`'s arm and task parameters.
  explicit ScriptedReach(const Env<Arm, Task<Reach>>& env) : ScriptedReach(env.arm(), env.task().params.dq_max) {}

  /// Forgets the plan (the next `act` plans afresh).
  void reset() noexcept { planned_ = false; }

  /// The action for observation `obs` (`q / pi`, then `(target - ee) / R`).
  Action act(const Observation& obs) {
    const Configuration q = obs.template head<dof>() * pi_v<Scalar>;
    const Point target = arm_.end_effector(q) + arm_.reach() * obs.template tail<2>();
    if (!planned_ || (target - target_).norm() > replan_tolerance * arm_.reach()) {
      goal_ = plan(arm_, q, target);
      target_ = target;
      planned_ = true;
    }
    return ((goal_ - q) / dq_max_).cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
  }

  /// The goal configuration for reaching `target` from `q`: the inverse-kinematics solution with
  /// the smallest max-joint distance from `q` (the closest pose to the target when none is exact).
  [[nodiscard]] static Configuration plan(const Arm& arm, const Configuration& q, const Point& target) {
    detail::ConfigList<Scalar, dof, 8> c;
    detail::ik_candidates(arm, target, q, c);
    if (c.size == 0) return arm.inverse_kinematics(target, Elbow::positive).q;
    int best = 0;
    for (int i = 1; i < c.size; ++i)
      if (detail::max_joint_distance<Scalar, dof>(c.q[static_cast<std::size_t>(i)], q) <
          detail::max_joint_distance<Scalar, dof>(c.q[static_cast<std::size_t>(best)], q))
        best = i;
    return c.q[static_cast<std::size_t>(best)];
  }

  /// The current goal configuration (valid after the first `act`).
  [[nodiscard]] const Configuration& goal() const noexcept { return goal_; }
  /// The arm.
  [[nodiscard]] const Arm& arm() const noexcept { return arm_; }

  /// A target that moved by more than this (in reaches) since the last plan triggers a re-plan.
  static constexpr Scalar replan_tolerance = Scalar(1e-3);

 private:
  Arm arm_;
  Scalar dq_max_;
  bool planned_ = false;
  Configuration goal_ = Configuration::Zero();
  Point target_ = Point::Zero();
};

/// Settings of `ScriptedPush`. Lengths are in units of the arm's reach R.
struct ScriptedPushConfig {
  double margin = 0.02;      ///< Gap between the contact disc and the point behind the ball.
  double orbit = 0.06;       ///< Gap between the contact disc and the via points around the ball.
  double clearance = 0.004;  ///< Smallest gap to the contact disc allowed while approaching.
  double push_step = 0.03;   ///< End-effector advance per push step.
  double align_angle = 0.6;  ///< Push while the end effector is within this angle (rad) behind the ball.
  double align_gap = 0.05;   ///< ... and within this gap of the contact disc.
  double max_push_joint_step = 0.6;  ///< A push step needing a larger joint move (rad) means re-plan.
  int via_points = 16;       ///< Via points on the circle around the ball.

  /// Throws `std::invalid_argument` naming the first bad field.
  void validate() const {
    require_positive("scripted_push.margin", margin);
    require_positive("scripted_push.orbit", orbit);
    require_non_negative("scripted_push.clearance", clearance);
    require(clearance < margin, "scripted_push.clearance", clearance, "must be < scripted_push.margin");
    require_positive("scripted_push.push_step", push_step);
    require_positive("scripted_push.align_angle", align_angle);
    require(align_gap > margin, "scripted_push.align_gap", align_gap, "must be > scripted_push.margin");
    require_positive("scripted_push.max_push_joint_step", max_push_joint_step);
    require(via_points >= 0 && via_points <= 32, "scripted_push.via_points", via_points, "must be in [0, 32]");
  }
};

/// Scripted pushing: approach behind the ball without touching it, then push it to the target.
///
/// Everything comes from the Push observation (`q / pi`, `ee / R`, `ball / R`, `target / R`,
/// `d_eb`, `d_bt`). With `u` the unit vector from the ball to the target and `rc` the contact
/// radius (ball radius + end-effector radius):
/// - **Approach.** The goal is the point `P = ball - (rc + margin) u` behind the ball. Its goal
///   configurations are the inverse-kinematics solutions from which the straight push line to the
///   target can be followed without a joint-limit jump. A plan is a chain of at most three
///   straight joint-space segments (direct; through a via point on a circle around the ball or a
///   folded pose; or fold, turn the base, unfold) whose end-effector path, simulated step by step
///   with the environment's own swept-segment contact model, keeps `clearance` from the contact
///   disc. The cheapest plan (fewest steps) is followed with uniformly scaled joint steps, and
///   re-planned if the ball moves.
/// - **Push.** While the end effector is behind the ball (within `align_angle` of `-u` and
///   `align_gap` of the contact disc), it moves towards `ball - rc u + s u`, with
///   `s = min(push_step, d_bt)`, by damped least squares from the current joints; aiming at the
///   contact point behind the current ball corrects sideways drift every step. A push step that
///   would need a joint jump, or a lost alignment, sends it back to the approach.
template <class Arm>
class ScriptedPush {
 public:
  using arm_type = Arm;                          ///< The arm.
  using Scalar = typename Arm::scalar_type;      ///< Scalar type.
  static constexpr int dof = Arm::dof;           ///< Joints.
  static constexpr int obs_dim = dof + 8;        ///< Observation size of `Env<Arm, Task<Push>>`.
  static constexpr int act_dim = dof;            ///< Action size.
  using Observation = Vector<Scalar, obs_dim>;   ///< Observation vector.
  using Action = Vector<Scalar, act_dim>;        ///< Action vector in [-1, 1]^N.
  using Configuration = typename Arm::Configuration;  ///< Joint angles.
  using Point = typename Arm::Point;             ///< A world point.
  using Config = ScriptedPushConfig;             ///< Settings.

  /// What the controller is doing.
  enum class Phase {
    approach,  ///< Moving to the point behind the ball without touching it.
    push,      ///< Pushing the ball towards the target.
  };

  /// A controller of `arm` for a Push task with parameters `task`.
  explicit ScriptedPush(Arm arm = Arm::uniform(), const PushParams& task = {}, const Config& cfg = {})
      : arm_(arm), task_(task), cfg_(cfg) {
    task_.validate();
    cfg_.validate();
    const Scalar R = arm_.reach();
    dq_max_ = Scalar(task_.dq_max);
    rc_ = Scalar(task_.ball_radius + task_.ee_radius) * R;
    margin_ = Scalar(cfg_.margin) * R;
    orbit_ = Scalar(cfg_.orbit) * R;
    clearance_ = Scalar(cfg_.clearance) * R;
    push_step_ = Scalar(cfg_.push_step) * R;
  }
  /// A controller for `env`'s arm and task parameters.
  explicit ScriptedPush(const Env<Arm, Task<Push>>& env, const Config& cfg = {})
      : ScriptedPush(env.arm(), env.task().params, cfg) {}

  /// Forgets the plan and the episode (the next `act` starts afresh).
  void reset() noexcept {
    started_ = false;
    phase_ = Phase::approach;
    n_way_ = way_ = 0;
    planned_ = false;
    stuck_ = 0;
  }

  /// The action for Push observation `obs`.
  Action act(const Observation& obs) {
    const Scalar R = arm_.reach();
    const Configuration q = obs.template head<dof>() * pi_v<Scalar>;
    const Point ee = arm_.end_effector(q);
    const Point ball = obs.template segment<2>(dof + 2) * R;
    const Point target = obs.template segment<2>(dof + 4) * R;
    if (!started_ || (target - target_).norm() > Scalar(1e-3) * R || (ball - ball_).norm() > Scalar(0.2) * R) {
      reset();
      started_ = true;
      target_ = target;
    }
    const Scalar d_bt = (target - ball).norm();
    Point u = d_bt > Scalar(1e-6) * R ? Point((target - ball) / d_bt) : Point(ball - ee).normalized();
    if (!u.allFinite()) u = Point(1, 0);

    if (phase_ == Phase::push) {
      if (aligned(ee, ball, u)) {
        Action a;
        if (push_action(q, ball, u, d_bt, a)) {
          ball_ = ball;
          stuck_ = 0;
          return a;
        }
        ++stuck_;  // a joint-limit jump ahead: approach again from another configuration
      }
      phase_ = Phase::approach;
      planned_ = false;
    }
    if (planned_ && (ball - plan_ball_).norm() > Scalar(1e-4) * R) planned_ = false;
    ball_ = ball;
    for (int attempt = 0; attempt < 2; ++attempt) {
      if (!planned_) make_plan(q, ee, ball, target, u);
      while (way_ < n_way_ &&
             detail::max_joint_distance<Scalar, dof>(ways_[static_cast<std::size_t>(way_)], q) < Scalar(1e-4))
        ++way_;
      if (way_ < n_way_) return scaled_step(q, ways_[static_cast<std::size_t>(way_)]);
      // The plan is done: push if behind the ball, else plan again.
      if (aligned(ee, ball, u)) {
        phase_ = Phase::push;
        Action a;
        if (push_action(q, ball, u, d_bt, a)) return a;
        ++stuck_;
        phase_ = Phase::approach;
      }
      planned_ = false;
    }
    return Action::Zero();
  }

  /// The current phase.
  [[nodiscard]] Phase phase() const noexcept { return phase_; }
  /// The arm.
  [[nodiscard]] const Arm& arm() const noexcept { return arm_; }
  /// The settings.
  [[nodiscard]] const Config& config() const noexcept { return cfg_; }

 private:
  static constexpr int max_goals = 8;
  using Goals = detail::ConfigList<Scalar, dof, max_goals>;
  using Vias = detail::ConfigList<Scalar, dof, 80>;

  // Action moving towards `w` along the straight joint-space segment, max joint step dq_max.
  Action scaled_step(const Configuration& q, const Configuration& w) const {
    Action a = (w - q) / dq_max_;
    const Scalar m = a.cwiseAbs().maxCoeff();
    if (m > Scalar(1)) a /= m;
    return a;
  }

  bool aligned(const Point& ee, const Point& ball, const Point& u) const {
    const Point rel = ee - ball;
    const Scalar d = rel.norm();
    if (d > rc_ + Scalar(cfg_.align_gap) * arm_.reach()) return false;
    if (d <= Scalar(0)) return false;
    const Scalar c = -rel.dot(u) / d;
    return c >= std::cos(Scalar(cfg_.align_angle));
  }

  // One push step; false when it would need a joint jump (re-plan).
  bool push_action(const Configuration& q, const Point& ball, const Point& u, Scalar d_bt, Action& a) const {
    const Point goal = ball - rc_ * u + std::min(push_step_, d_bt) * u;
    IkOptions opt;
    opt.max_iterations = 60;
    const auto r = arm_.inverse_kinematics_from(goal, q, opt);
    if (r.error > Scalar(0.25) * push_step_) return false;
    if (detail::max_joint_distance<Scalar, dof>(r.q, q) > Scalar(cfg_.max_push_joint_step)) return false;
    a = scaled_step(q, r.q);
    return true;
  }

  // Whether the push line from `from` to `to` can be followed from configuration `g` by small
  // damped-least-squares steps (no joint-limit jump, no singular stall).
  bool push_feasible(const Configuration& g, const Point& from, const Point& to) const {
    const Scalar len = (to - from).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / push_step_)));
    IkOptions opt;
    opt.max_iterations = 60;
    Configuration q = g;
    for (int k = 1; k <= n; ++k) {
      const Point p = from + (to - from) * (Scalar(k) / Scalar(n));
      const auto r = arm_.inverse_kinematics_from(p, q, opt);
      if (r.error > Scalar(0.25) * push_step_) return false;
      if (detail::max_joint_distance<Scalar, dof>(r.q, q) > Scalar(cfg_.max_push_joint_step)) return false;
      q = r.q;
    }
    return true;
  }

  // Steps of the straight joint-space move a -> b (as the env executes `scaled_step`), or -1 when
  // the swept end-effector path comes closer than `gap` to the ball centre.
  int path_steps(const Configuration& a, const Configuration& b, const Point& ball, Scalar gap) const {
    const Scalar D = detail::max_joint_distance<Scalar, dof>(a, b);
    if (D <= Scalar(0)) return 0;
    const int n = static_cast<int>(std::ceil(D / dq_max_ - Scalar(1e-4)));
    Point e0 = arm_.end_effector(a);
    for (int k = 1; k <= n; ++k) {
      const Scalar f = std::min(Scalar(1), Scalar(k) * dq_max_ / D);
      const Point e1 = arm_.end_effector(Configuration(a + f * (b - a)));
      if (detail::segment_point_distance<Scalar>(e0, e1, ball) < gap) return -1;
      e0 = e1;
    }
    return std::max(n, 1);
  }

  // A pose with the end effector as near the base as the arm folds, base joint at `q0`.
  Configuration folded(Scalar q0) const {
    Configuration f = arm_.uniform_curl(Point(Scalar(1e-4) * arm_.reach(), 0), Elbow::positive);
    f[0] = wrap_angle(q0);
    return f;
  }

  void set_plan(const Configuration* w, int n, const Point& ball) {
    n_way_ = n;
    for (int i = 0; i < n; ++i) ways_[static_cast<std::size_t>(i)] = w[i];
    way_ = 0;
    planned_ = true;
    plan_ball_ = ball;
  }

  void make_plan(const Configuration& q, const Point& ee, const Point& ball, const Point& target, const Point& u) {
    const Scalar R = arm_.reach();
    Point P = ball - (rc_ + margin_) * u;
    if (P.norm() > Scalar(0.995) * R) P *= Scalar(0.995) * R / P.norm();
    const Point end = target - rc_ * u;
    // Goal configurations at P, preferring those from which the push line is followable.
    Goals all, goals;
    detail::ik_candidates(arm_, P, q, all);
    if (all.size == 0) all.add(arm_.inverse_kinematics(P, Elbow::positive).q);
    for (int i = 0; i < all.size; ++i) {
      const Configuration& g = all.q[static_cast<std::size_t>(i)];
      if (stuck_ > 0 && detail::max_joint_distance<Scalar, dof>(g, q) < Scalar(0.3)) continue;
      if (push_feasible(g, P, end)) goals.add(g);
    }
    if (goals.size == 0) goals = all;

    const Scalar gap = rc_ + clearance_;
    // The first move may start closer than `gap` (after a lost push): it must not get closer.
    const Scalar start_gap = std::min(gap, (ee - ball).norm() - Scalar(1e-4) * R);
    int best = -1;
    std::array<Configuration, 3> best_w;
    int best_n = 0;
    auto consider = [&](int cost, const Configuration* w, int n) {
      if (cost >= 0 && (best < 0 || cost < best)) {
        best = cost;
        best_n = n;
        for (int i = 0; i < n; ++i) best_w[static_cast<std::size_t>(i)] = w[i];
      }
    };
    // Direct.
    for (int i = 0; i < goals.size; ++i) {
      const Configuration& g = goals.q[static_cast<std::size_t>(i)];
      consider(path_steps(q, g, ball, start_gap), &g, 1);
    }
    if (best < 0) {
      // One via point: on a circle around the ball, retreating from it, or a folded pose.
      Vias vias;
      const Scalar rho = rc_ + orbit_;
      const Point away = (ee - ball).norm() > Scalar(0) ? Point((ee - ball).normalized()) : Point(-u);
      detail::ConfigList<Scalar, dof, 8> c;
      detail::ik_candidates(arm_, Point(ball + rho * away), q, c);
      for (int k = 0; k < c.size; ++k) vias.add(c.q[static_cast<std::size_t>(k)]);
      for (int j = 0; j < cfg_.via_points; ++j) {
        const Scalar phi = Scalar(2) * pi_v<Scalar> * Scalar(j) / Scalar(cfg_.via_points);
        const Point v = ball + rho * Point(std::cos(phi), std::sin(phi));
        if (v.norm() > Scalar(0.98) * R) continue;
        c.size = 0;
        detail::ik_candidates(arm_, v, q, c);
        for (int k = 0; k < c.size; ++k) vias.add(c.q[static_cast<std::size_t>(k)]);
      }
      vias.add(folded(q[0]));
      for (int i = 0; i < goals.size; ++i) vias.add(folded(goals.q[static_cast<std::size_t>(i)][0]));
      for (int k = 0; k < vias.size; ++k) {
        const Configuration& v = vias.q[static_cast<std::size_t>(k)];
        const int c1 = path_steps(q, v, ball, start_gap);
        if (c1 < 0 || (best >= 0 && c1 >= best)) continue;
        for (int i = 0; i < goals.size; ++i) {
          const Configuration& g = goals.q[static_cast<std::size_t>(i)];
          const int c2 = path_steps(v, g, ball, gap);
          if (c2 < 0) continue;
          const Configuration w[2] = {v, g};
          consider(c1 + c2, w, 2);
        }
      }
      // Fold, turn the base, unfold.
      const Configuration f0 = folded(q[0]);
      const int c1 = path_steps(q, f0, ball, start_gap);
      if (c1 >= 0) {
        for (int i = 0; i < goals.size; ++i) {
          const Configuration& g = goals.q[static_cast<std::size_t>(i)];
          const Configuration f1 = folded(g[0]);
          const int c2 = path_steps(f0, f1, ball, gap);
          const int c3 = c2 < 0 ? -1 : path_steps(f1, g, ball, gap);
          if (c3 < 0) continue;
          const Configuration w[3] = {f0, f1, g};
          consider(c1 + c2 + c3, w, 3);
        }
      }
    }
    if (best < 0) {  // nothing clear: go straight to the nearest goal and accept a touch
      int bi = 0;
      for (int i = 1; i < goals.size; ++i)
        if (detail::max_joint_distance<Scalar, dof>(goals.q[static_cast<std::size_t>(i)], q) <
            detail::max_joint_distance<Scalar, dof>(goals.q[static_cast<std::size_t>(bi)], q))
          bi = i;
      best_w[0] = goals.q[static_cast<std::size_t>(bi)];
      best_n = 1;
    }
    set_plan(best_w.data(), best_n, ball);
  }

  Arm arm_;
  PushParams task_;
  Config cfg_;
  Scalar dq_max_ = 0, rc_ = 0, margin_ = 0, orbit_ = 0, clearance_ = 0, push_step_ = 0;
  bool started_ = false;
  bool planned_ = false;
  Phase phase_ = Phase::approach;
  int stuck_ = 0;
  std::array<Configuration, 3> ways_{};
  int n_way_ = 0, way_ = 0;
  Point target_ = Point::Zero(), ball_ = Point::Zero(), plan_ball_ = Point::Zero();
};

}  // namespace armxfer
