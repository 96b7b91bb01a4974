#pragma once
/// @file
/// @brief `PlanarArm<N, Scalar>`: kinematics of a planar serial arm with N revolute joints.
#include <armxfer/core/error.hpp>
#include <armxfer/core/math.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/kinematics/angles.hpp>
#include <armxfer/kinematics/forward.hpp>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>
#include <string>

namespace armxfer {

/// Elbow branch of the closed-form 2-link inverse kinematics: the sign of the elbow angle q2.
enum class Elbow { positive, negative };

/// Options of `PlanarArm::inverse_kinematics` (damped least squares, N >= 3).
struct IkOptions {
  double tolerance = 1e-6;  ///< Stop when the end-effector error is below this (same unit as lengths).
  int max_iterations = 200; ///< Iteration cap of damped least squares.
  double damping = 1e-2;    ///< Damping lambda of  dq = J^T (J J^T + lambda^2 I)^-1 e.
};

/// Result of an inverse-kinematics query.
template <class Scalar, int N>
struct IkResult {
  Vector<Scalar, N> q;   ///< Joint angles in [-pi, pi] (rad); the closest reachable pose on failure.
  bool success = false;  ///< True when FK(q) is within the tolerance of the requested point.
  Scalar error = 0;      ///< |FK(q) - p| in the arm's length unit.
  int iterations = 0;    ///< Iterations used (0 for closed form).
};

/// A planar serial arm with `N` revolute joints and `N` links, base at the origin.
///
/// Frames and units: joint angle `q_i` (rad) is relative to the previous link, the first relative
/// to the world x axis; lengths are in the world's length unit; points are in the world frame.
/// Joint limits are `[-pi, pi]` for every joint. The arm is a small value type (N link lengths).
///
/// Forward kinematics:  `x = sum_i l_i [cos theta_i, sin theta_i]`, `theta_i = q_1 + ... + q_i`.
template <int N, class Scalar = float>
class PlanarArm {
  static_assert(N >= 2, "PlanarArm<N>: an arm needs at least N = 2 joints");
  static_assert(std::is_floating_point_v<Scalar>, "PlanarArm<N, Scalar>: Scalar must be float or double");

 public:
  static constexpr int dof = N;                   ///< Number of joints.
  using scalar_type = Scalar;                     ///< Scalar type of angles and lengths.
  using Configuration = Vector<Scalar, N>;        ///< Joint angles (rad).
  using Point = Vector<Scalar, 2>;                ///< A point in the world frame.
  using Jacobian = Eigen::Matrix<Scalar, 2, N>;   ///< d(end effector) / d(q).
  using JointPoints = Eigen::Matrix<Scalar, 2, N + 1>;  ///< Base, the joints, the end effector.

  /// Lower joint limit (rad).
  static constexpr Scalar q_min = -pi_v<Scalar>;
  /// Upper joint limit (rad).
  static constexpr Scalar q_max = pi_v<Scalar>;

  /// An arm with the given link lengths; throws `std::invalid_argument` naming a non-positive or
  /// non-finite link.
  explicit PlanarArm(const std::array<Scalar, N>& lengths) : lengths_(lengths), reach_(0) {
    for (int i = 0; i < N; ++i) {
      require(std::isfinite(lengths_[i]) && lengths_[i] > 0, concat("PlanarArm: link ", i, " length"),
              lengths_[i], "must be finite and > 0");
      reach_ += lengths_[i];
    }
  }

  /// N equal links of total reach `reach` (default 1).
  static PlanarArm uniform(Scalar reach = Scalar(1)) {
    require(std::isfinite(reach) && reach > 0, "PlanarArm::uniform: reach", reach, "must be finite and > 0");
    std::array<Scalar, N> l;
    l.fill(reach / Scalar(N));
    return PlanarArm(l);
  }

  /// Link lengths, base to tip.
  [[nodiscard]] const std::array<Scalar, N>& lengths() const noexcept { return lengths_; }
  /// Length of link `i`.
  [[nodiscard]] Scalar length(int i) const noexcept { return lengths_[i]; }
  /// Total reach: the sum of the link lengths.
  [[nodiscard]] Scalar reach() const noexcept { return reach_; }

  /// End-effector position of configuration `q` (`kinematics::end_effector`).
  [[nodiscard, gnu::always_inline]] Point end_effector(const Configuration& q) const noexcept {
    return kinematics::end_effector<Scalar, N>(lengths_, q);
  }

  /// The N + 1 joint points from the base (column 0, the origin) to the end effector (column N).
  [[nodiscard]] JointPoints joint_positions(const Configuration& q) const noexcept {
    return kinematics::joint_positions<Scalar, N>(lengths_, q);
  }

  /// Analytic Jacobian: column j is d(end effector)/d(q_j) = sum_{i >= j} l_i [-sin, cos](theta_i)
  /// (`kinematics::jacobian`).
  [[nodiscard]] Jacobian jacobian(const Configuration& q) const noexcept { return kinematics::jacobian<Scalar, N>(lengths_, q); }

  /// `d(J(q) a) / dq` for the joint-space vector `a` (`kinematics::jacobian_action_derivative`).
  [[nodiscard]] Jacobian jacobian_action_derivative(const Configuration& q, const Configuration& a) const noexcept {
    return kinematics::jacobian_action_derivative<Scalar, N>(lengths_, q, a);
  }

  /// True when `p` lies in the reachable annulus of the arm (inner radius from the longest link).
  [[nodiscard]] bool reachable(const Point& p) const noexcept {
    const Scalar r = p.norm();
    return r <= reach_ && r >= min_radius();
  }

  /// Inner radius of the workspace: max(0, 2 max_i l_i - reach).
  [[nodiscard]] Scalar min_radius() const noexcept {
    Scalar m = 0;
    for (Scalar l : lengths_) m = std::max(m, l);
    return std::max(Scalar(0), 2 * m - reach_);
  }

  /// d(joints) / d(point) of `inverse_kinematics` (N x 2, rad per length unit).
  using IkJacobian = Eigen::Matrix<Scalar, N, 2>;

  /// Inverse kinematics to point `p`.
  ///
  /// N = 2: closed form on the given elbow branch (`Elbow::positive` gives q2 in [0, pi]).
  /// An unreachable point returns the closest pose (straight or folded) with `success = false`.
  ///
  /// N >= 3: damped least squares started from the *uniform curl*: joints 2..N all equal to
  /// phi (phi >= 0 for `Elbow::positive`, <= 0 otherwise) with the base joint pointing the
  /// end effector at `p`, where phi is found by bisection so that |FK| = |p|. For equal links this
  /// start is already exact; DLS then refines it. Deterministic: no random restarts.
  ///
  /// `d_q_d_p` (optional): the derivative of the returned joints with respect to `p`, on the
  /// same branch. Exact for the closed form and for a uniform-curl start that needed no DLS
  /// iteration (every equal-link arm): `B (J B)^-1`, `B` the curl's two directions in joint space
  /// (the base joint; phi on joints 2..N). After DLS iterations, the converged solution's
  /// first-order motion: `J^+ + (I - J^+ J) dq0/dp` (the iterations move the start's change
  /// within the null space of `J` not at all). Where the point is out of range (the pose is the
  /// closest straight or folded one) only the base joint follows the direction of `p`.
  [[nodiscard]] IkResult<Scalar, N> inverse_kinematics(const Point& p, Elbow elbow = Elbow::positive,
                                                       const IkOptions& opt = {}, IkJacobian* d_q_d_p = nullptr) const {
    require(p.allFinite(), "inverse_kinematics: target", p.transpose(), "must be finite");
    if constexpr (N == 2) {
      IkResult<Scalar, N> res = ik_closed_form(p, elbow, opt);
      if (d_q_d_p) *d_q_d_p = closed_form_derivative(p, res.q);
      return res;
    } else {
      bool phi_free = false;
      const Configuration q0 = uniform_curl_of(p, elbow, &phi_free);
      IkResult<Scalar, N> res = inverse_kinematics_from(p, q0, opt);
      if (d_q_d_p) {
        const IkJacobian start = curl_derivative(p, q0, elbow, phi_free);
        if (res.iterations == 0) {
          *d_q_d_p = start;
        } else {
          const Jacobian J = jacobian(res.q);
          const Eigen::Matrix<Scalar, 2, 2> A = J * J.transpose();
          const IkJacobian Jp = J.transpose() * A.inverse();
          *d_q_d_p = Jp + (Eigen::Matrix<Scalar, N, N>::Identity() - Jp * J) * start;
        }
      }
      return res;
    }
  }

  /// Damped least squares from the start `q0` (any N): used to follow a moving target
  /// continuously (warm start from the previous solution keeps the branch).
  [[nodiscard]] IkResult<Scalar, N> inverse_kinematics_from(const Point& p, const Configuration& q0,
                                                            const IkOptions& opt = {}) const {
    IkResult<Scalar, N> res;
    res.q = clamp_to_limits(q0);
    const Scalar lambda2 = Scalar(opt.damping * opt.damping) * reach_ * reach_;
    res.error = (p - end_effector(res.q)).norm();
    for (res.iterations = 0; res.iterations < opt.max_iterations; ++res.iterations) {
      if (res.error <= Scalar(opt.tolerance)) break;
      const Point e = p - end_effector(res.q);
      const Jacobian J = jacobian(res.q);
      const Eigen::Matrix<Scalar, 2, 2> A = J * J.transpose() + lambda2 * Eigen::Matrix<Scalar, 2, 2>::Identity();
      Configuration dq = J.transpose() * A.ldlt().solve(e);
      // Backtracking: accept only steps that reduce the error (monotone, so it cannot diverge).
      bool improved = false;
      for (int halving = 0; halving < 12 && !improved; ++halving, dq *= Scalar(0.5)) {
        const Configuration trial = clamp_to_limits(res.q + dq);
        const Scalar err = (p - end_effector(trial)).norm();
        if (err < res.error) {
          res.q = trial;
          res.error = err;
          improved = true;
        }
      }
      if (!improved) break;  // a local minimum of the error (e.g. an unreachable point)
    }
    res.success = res.error <= Scalar(opt.tolerance) * 10;
    return res;
  }

  /// The uniform-curl configuration whose end effector is at distance |p| in the direction of p
  /// (see `inverse_kinematics`); the closest such pose when |p| is outside its range.
  [[nodiscard]] Configuration uniform_curl(const Point& p, Elbow elbow = Elbow::positive) const {
    return uniform_curl_of(p, elbow, nullptr);
  }

  /// Clamps every joint to the limits `[-pi, pi]`.
  [[nodiscard]] static Configuration clamp_to_limits(const Configuration& q) noexcept {
    return q.cwiseMax(q_min).cwiseMin(q_max);
  }

 private:
  // `uniform_curl`; `phi_free` (optional) is set to whether phi lies strictly inside its range
  // (|p| within the curl's radii), where it moves with |p|.
  Configuration uniform_curl_of(const Point& p, Elbow elbow, bool* phi_free) const {
    const Scalar r = p.norm();
    const Scalar sign = elbow == Elbow::positive ? Scalar(1) : Scalar(-1);
    // |FK| as a function of phi, with q1 = 0. Decreasing from the reach at phi = 0 (for equal
    // links strictly, down to 0 at phi = 2 pi / N); bisection over [0, phi_hi].
    auto radius = [&](Scalar phi) {
      Configuration q = Configuration::Constant(phi);
      q[0] = 0;
      return end_effector(q).norm();
    };
    Scalar lo = 0, hi = std::min(pi_v<Scalar>, Scalar(2) * pi_v<Scalar> / Scalar(N));
    if (r >= radius(lo)) hi = lo;
    else if (r <= radius(hi)) lo = hi;
    if (phi_free) *phi_free = lo < hi;
    for (int it = 0; it < 60 && hi - lo > Scalar(0); ++it) {
      const Scalar mid = Scalar(0.5) * (lo + hi);
      if (mid == lo || mid == hi) break;
      (radius(mid) > r ? lo : hi) = mid;
    }
    const Scalar phi = Scalar(0.5) * (lo + hi);
    Configuration q = Configuration::Constant(sign * phi);
    q[0] = 0;
    const Point e = end_effector(q);
    q[0] = wrap_angle(std::atan2(p.y(), p.x()) - std::atan2(e.y(), e.x()));
    return q;
  }

  // d(uniform curl) / dp at the start `q0` for `p`: B (J B)^-1 where phi moves, else the base
  // joint's d atan2(p) / dp alone.
  IkJacobian curl_derivative(const Point& p, const Configuration& q0, Elbow elbow, bool phi_free) const {
    IkJacobian G = IkJacobian::Zero();
    if (phi_free) {
      Eigen::Matrix<Scalar, N, 2> B = Eigen::Matrix<Scalar, N, 2>::Zero();
      B(0, 0) = 1;
      for (int i = 1; i < N; ++i) B(i, 1) = elbow == Elbow::positive ? Scalar(1) : Scalar(-1);
      const Eigen::Matrix<Scalar, 2, 2> JB = jacobian(q0) * B;
      if (std::abs(JB.determinant()) > std::numeric_limits<Scalar>::min()) G = B * JB.inverse();
    } else {
      G.row(0) = direction_derivative(p);
    }
    return G;
  }

  // d atan2(p_y, p_x) / dp (zero at the origin).
  static Eigen::Matrix<Scalar, 1, 2> direction_derivative(const Point& p) noexcept {
    const Scalar r2 = p.squaredNorm();
    Eigen::Matrix<Scalar, 1, 2> d = Eigen::Matrix<Scalar, 1, 2>::Zero();
    if (r2 > Scalar(0)) d << -p.y() / r2, p.x() / r2;
    return d;
  }

  // d(closed-form IK) / dp at its result `q`: J(q)^-1 inside the annulus, else the base joint's
  // d atan2(p) / dp alone (the elbow stays straight or folded).
  IkJacobian closed_form_derivative(const Point& p, const Configuration& q) const {
    const Scalar l1 = lengths_[0], l2 = lengths_[1];
    const Scalar c2 = (p.squaredNorm() - l1 * l1 - l2 * l2) / (2 * l1 * l2);
    IkJacobian G = IkJacobian::Zero();
    const Jacobian J = jacobian(q);
    if (c2 > Scalar(-1) && c2 < Scalar(1) && std::abs(J.determinant()) > std::numeric_limits<Scalar>::min()) G = J.inverse();
    else G.row(0) = direction_derivative(p);
    return G;
  }

  IkResult<Scalar, N> ik_closed_form(const Point& p, Elbow elbow, const IkOptions& opt) const {
    const Scalar l1 = lengths_[0], l2 = lengths_[1];
    const Scalar r2 = p.squaredNorm();
    Scalar c2 = (r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2);
    IkResult<Scalar, N> res;
    const bool inside = c2 >= Scalar(-1) && c2 <= Scalar(1);
    c2 = clamp(c2, Scalar(-1), Scalar(1));
    const Scalar q2 = (elbow == Elbow::positive ? Scalar(1) : Scalar(-1)) * std::acos(c2);
    const Scalar q1 = std::atan2(p.y(), p.x()) - std::atan2(l2 * std::sin(q2), l1 + l2 * std::cos(q2));
    res.q << wrap_angle(q1), q2;
    res.error = (p - end_effector(res.q)).norm();
    res.success = inside || res.error <= Scalar(opt.tolerance);
    return res;
  }

  std::array<Scalar, N> lengths_;
  Scalar reach_;
};

}  // namespace armxfer
