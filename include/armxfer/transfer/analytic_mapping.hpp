#pragma once
/// @file
/// @brief `AnalyticMapping<SrcArm, DstArm>`: the oracle mapping between two planar arms, from
/// their kinematics (no data).
///
/// With N source joints, M target joints, reaches R_s and R_d, and joints in the observation's
/// normalised units (`q / pi`):
/// - `T_s(q_d) = IK_s(FK_d(q_d) R_s / R_d)`: the source configuration whose end effector is at the
///   same point in units of the reach. The inverse-kinematics branch follows the **elbow rule**:
///   the elbow sign is the sign of the target arm's total curl `sum(q_d[1..])` (zero counts as
///   positive, the branch every episode starts on). For N = 2 that is the closed form on that
///   branch; for N >= 3 it is `PlanarArm::inverse_kinematics(p, elbow)` (the uniform curl, refined
///   by damped least squares).
/// - `T_a(a_s, q_d)`: the target action moving the end effector by the same displacement (in
///   units of the reach) as `a_s` moves the source's at `T_s(q_d)`, both arms using the same
///   `dq_max`: `a_d = J_d^+ v + n` with `v = (R_d / R_s) J_s a_s`, where
///   - `J_d^+ = J_d^T (J_d J_d^T + lambda^2 I)^-1` is the damped pseudo-inverse; `lambda` is 0
///     away from singularities and grows as the smallest singular value w of `J_d / R_d` falls
///     below `singular_threshold`: `lambda^2 = (1 - (w / threshold)^2) (damping R_d)^2`;
///   - a joint at its limit (+-pi) that the solution would push further out is locked (its
///     Jacobian column removed) and the others re-solved, as the environment would clamp it;
///   - `n = g (d - J_d^+ J_d d)` (g = `nullspace_gain`) is a null-space term: `d` moves the target
///     towards `T_s^-1` of the source's predicted next pose `q_s + dq_max a_s` (elbow rule read on
///     that pose). It does not change the end-effector displacement, and lets the target follow
///     the source through a change of elbow branch at the straight pose, where the plain
///     pseudo-inverse stalls against the singularity. It is capped at `max |a_s|` (so a zero
///     action maps to zero) and scaled so that `a_d` stays in [-1, 1] without scaling the
///     end-effector part.
///   When the end-effector part alone leaves [-1, 1], it is scaled down so its largest entry is 1
///   (`clip_to_unit_box`, which keeps the direction) and `n` is dropped. Measured with
///   `ScriptedPush<2>` on `Env<PlanarArm<3>, Task<Push>>` (500 episodes, seeds 12 and 99):
///   success 0.94 / 0.93 with g = 0 and no limit locking, 0.97 / 0.95 with both.
/// - `T_s^-1` (`unmap_joints`) and `T_a^-1` (`unmap_action`): the same with the roles swapped (the
///   elbow rule reads the source arm's curl).
/// - **A 2-joint target that keeps to a branch** (`map_action_on_branch`, M = 2): the target
///   action towards the target configuration, on elbow branch b, whose end effector is where the
///   source's action takes the source's: `a_d = box((IK_d(p_next, b) - q_d) / dq_max)` with
///   `p_next = FK_s(clip(q_s + dq_max a_s, -pi, pi)) R_d / R_s` (`box`: `clip_to_unit_box`). A
///   2-joint arm with its base joint at +-pi cannot turn further, and the other branch reaches the
///   same point with the base 2 beta away (beta the angle at the base between the first link and
///   the end effector). So b changes only where the short way round to `IK_d(p_next, b)` would
///   turn the base through +-pi and the other branch's does not; the arm then swings through the
///   straight pose onto it, and stays there until the same happens again. `Transferred` uses it
///   when it tracks the source (N >= 3).
///
/// **Continuity.** Along a smooth target trajectory `T_s` is continuous wherever the elbow rule
/// keeps its sign; where the target's curl changes sign, both source branches coincide only if
/// the arm passes through the straight pose (|p| = R). For M >= 3 a target can change its curl
/// sign away from that pose (e.g. `q = (0, 0.5, -0.5)`), and no stateless branch rule can be
/// continuous everywhere; `map_joints_near` keeps the branch of a previous source configuration
/// instead (`Transferred` uses it to track a redundant source through an episode).
#include <armxfer/core/error.hpp>
#include <armxfer/core/math.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/kinematics/angles.hpp>
#include <armxfer/kinematics/damped_inverse.hpp>
#include <armxfer/kinematics/joint_limits.hpp>
#include <armxfer/kinematics/planar_arm.hpp>
#include <armxfer/transfer/arm_mapping.hpp>
#include <armxfer/transfer/differentiable_mapping.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace armxfer {

/// Settings of `AnalyticMapping`. Lengths are in units of the arm's reach.
struct AnalyticMappingOptions {
  double singular_threshold = 0.05;  ///< Smallest singular value of J / R below which `T_a` is damped.
  double damping = 0.05;             ///< Largest damping lambda / R, reached at a singular pose.
  double nullspace_gain = 0.5;       ///< Gain of `T_a`'s null-space term (0: plain damped pseudo-inverse).
  double dq_max = 0.1;               ///< Joint increment (rad) of a unit action of both arms (the tasks' `dq_max`).
  IkOptions ik{};                    ///< Inverse-kinematics settings (N >= 3 arms).

  /// Throws `std::invalid_argument` naming the first bad field.
  void validate() const {
    require_non_negative("analytic_mapping.singular_threshold", singular_threshold);
    require_non_negative("analytic_mapping.damping", damping);
    require(std::isfinite(nullspace_gain) && nullspace_gain >= 0 && nullspace_gain <= 1, "analytic_mapping.nullspace_gain",
            nullspace_gain, "must be in [0, 1]");
    require_positive("analytic_mapping.dq_max", dq_max);
    require_positive("analytic_mapping.ik.tolerance", ik.tolerance);
    require(ik.max_iterations >= 0, "analytic_mapping.ik.max_iterations", ik.max_iterations, "must be >= 0");
    require_non_negative("analytic_mapping.ik.damping", ik.damping);
  }
};

/// The oracle mapping between a source arm (`SrcArm`, N joints) and a target arm (`DstArm`, M
/// joints), any N, M >= 2; models `ArmMapping`. See this file's description for the formulas,
/// the branch rule and where it is continuous.
template <class SrcArm, class DstArm>
class AnalyticMapping {
  static_assert(std::is_same_v<typename SrcArm::scalar_type, typename DstArm::scalar_type>,
                "AnalyticMapping<SrcArm, DstArm>: both arms must use the same scalar type");

 public:
  using source_arm = SrcArm;                        ///< The arm the policy was trained on.
  using target_arm = DstArm;                        ///< The arm the policy is transferred to.
  using Scalar = typename DstArm::scalar_type;      ///< Scalar type.
  static constexpr int src_dof = SrcArm::dof;       ///< N.
  static constexpr int dst_dof = DstArm::dof;       ///< M.
  using SrcJoints = Vector<Scalar, src_dof>;        ///< Normalised source joints `q / pi`.
  using DstJoints = Vector<Scalar, dst_dof>;        ///< Normalised target joints `q / pi`.
  using SrcAction = Vector<Scalar, src_dof>;        ///< Source action in [-1, 1]^N.
  using DstAction = Vector<Scalar, dst_dof>;        ///< Target action in [-1, 1]^M.
  using Options = AnalyticMappingOptions;           ///< Settings.
  using JointJacobian = Eigen::Matrix<Scalar, src_dof, dst_dof>;         ///< d T_s / d q_dst (normalised units).
  using JointInverseJacobian = Eigen::Matrix<Scalar, dst_dof, src_dof>;  ///< d T_s^-1 / d q_src (normalised units).
  using ActionJacobian = Eigen::Matrix<Scalar, dst_dof, src_dof>;        ///< d T_a / d a_src at fixed joints.
  using ActionInverseJacobian = Eigen::Matrix<Scalar, src_dof, dst_dof>; ///< d T_a^-1 / d a_dst at fixed joints.

  /// The mapping between `src` and `dst` (defaults: equal links of reach 1); throws
  /// `std::invalid_argument` for bad options.
  explicit AnalyticMapping(SrcArm src = SrcArm::uniform(), DstArm dst = DstArm::uniform(), Options opt = {})
      : src_(src), dst_(dst), opt_(opt) {
    opt_.validate();
  }

  /// `T_s`: the source joints (normalised) whose end effector matches target joints `q_dst`.
  /// `J` (optional): `d T_s / d q_dst`, on the elbow rule's branch (`PlanarArm::inverse_kinematics`'s
  /// derivative times the target arm's Jacobian).
  [[nodiscard]] SrcJoints map_joints(const DstJoints& q_dst, JointJacobian* J = nullptr) const {
    return transfer_joints(dst_, src_, q_dst, J);
  }

  /// `T_s` keeping the branch of `q_src_prev` (normalised): damped least squares warm-started
  /// from it (N >= 3), or the closed-form branch nearer to it (N = 2); wrapped to [-1, 1) as
  /// `Mapping::map_joints_near` is. Continuous along a trajectory when called with the previous
  /// result.
  [[nodiscard]] SrcJoints map_joints_near(const DstJoints& q_dst, const SrcJoints& q_src_prev) const {
    return wrap_joints<Scalar, src_dof>(transfer_joints_near(dst_, src_, q_dst, q_src_prev));
  }

  /// `T_s^-1`: the target joints (normalised) whose end effector matches source joints `q_src`.
  /// `J` (optional): `d T_s^-1 / d q_src`.
  [[nodiscard]] DstJoints unmap_joints(const SrcJoints& q_src, JointInverseJacobian* J = nullptr) const {
    return transfer_joints(src_, dst_, q_src, J);
  }

  /// `T_a`: the target action moving the end effector as `a_src` moves the source's, at target
  /// joints `q_dst` (the source arm at `map_joints(q_dst)`). `J` (optional): `d T_a / d a_src` at
  /// fixed `q_dst`, exact where `T_a` is smooth: with the locked joints, the branch of the
  /// null-space term's goal and the bound that sets its scale held (each piece is smooth), and
  /// through `PlanarArm::inverse_kinematics`'s derivative for the goal.
  [[nodiscard]] DstAction map_action(const SrcAction& a_src, const DstJoints& q_dst, ActionJacobian* J = nullptr) const {
    return map_action(a_src, q_dst, map_joints(q_dst), J);
  }

  /// `T_a` with the source joints `q_src = map_joints(q_dst)` already known (saves one IK).
  [[nodiscard]] DstAction map_action(const SrcAction& a_src, const DstJoints& q_dst, const SrcJoints& q_src,
                                     ActionJacobian* J = nullptr) const {
    return transfer_action(src_, dst_, a_src, q_src, q_dst, J);
  }

  /// `T_a` for a 2-joint target keeping to elbow branch `branch` (see this file's description):
  /// the target action towards `IK_d(p_next, branch)`, where `p_next` is the source's end
  /// effector after `a_src` from source joints `q_src` (normalised, e.g. `map_joints_near`'s), at
  /// target joints `q_dst` (normalised). `branch` is updated: to the other branch where the short
  /// way round to the goal would turn the base joint through +-pi and the other branch's would
  /// not. `J` (optional): `d T_a / d a_src` at fixed joints, with the branch held.
  [[nodiscard]] DstAction map_action_on_branch(const SrcAction& a_src, const DstJoints& q_dst, const SrcJoints& q_src,
                                               Elbow& branch, ActionJacobian* J = nullptr) const
    requires(dst_dof == 2)
  {
    const Scalar dq = Scalar(opt_.dq_max);
    const typename SrcArm::Configuration raw = q_src * pi_v<Scalar> + dq * a_src.cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
    const typename SrcArm::Configuration next = SrcArm::clamp_to_limits(raw);
    const Scalar rr = dst_.reach() / src_.reach();
    const typename DstArm::Point p = src_.end_effector(next) * rr;
    const typename DstArm::Configuration q = q_dst * pi_v<Scalar>;
    // The short way round from q to the goal turns the base through +-pi (the goal's base is in
    // [-pi, pi], so the straight joint-space move is the long way round).
    auto blocked = [&](const typename DstArm::Configuration& g) { return std::abs(g[0] - q[0]) > pi_v<Scalar>; };
    typename DstArm::IkJacobian G;
    typename DstArm::Configuration goal = dst_.inverse_kinematics(p, branch, opt_.ik, J ? &G : nullptr).q;
    if (blocked(goal)) {
      const Elbow other = branch == Elbow::positive ? Elbow::negative : Elbow::positive;
      typename DstArm::IkJacobian Go;
      const typename DstArm::Configuration alt = dst_.inverse_kinematics(p, other, opt_.ik, J ? &Go : nullptr).q;
      if (!blocked(alt)) {
        branch = other;
        goal = alt;
        if (J) G = Go;
      }
    }
    const DstAction step = (goal - q) / dq;
    Eigen::Matrix<Scalar, dst_dof, dst_dof> d_box;
    const DstAction out = clip_to_unit_box<Scalar, dst_dof>(step, J ? &d_box : nullptr);
    if (J) {
      // d step / d a = G dp / da / dq, dp / da = rr J_s(next) d next / da, d next / da = dq on the
      // joints that neither the action's clip nor the limits hold.
      Eigen::Matrix<Scalar, 2, src_dof> dp = rr * src_.jacobian(next);
      for (int j = 0; j < src_dof; ++j) {
        const bool free = std::abs(a_src[j]) < Scalar(1) && raw[j] > SrcArm::q_min && raw[j] < SrcArm::q_max;
        dp.col(j) *= free ? dq : Scalar(0);
      }
      *J = d_box * (G * dp / dq);
    }
    return out;
  }

  /// `T_a^-1`: the source action moving the end effector as `a_dst` moves the target's, at source
  /// joints `q_src` (the target arm at `unmap_joints(q_src)`).
  /// `J` (optional): `d T_a^-1 / d a_dst` at fixed `q_src`.
  [[nodiscard]] SrcAction unmap_action(const DstAction& a_dst, const SrcJoints& q_src,
                                       ActionInverseJacobian* J = nullptr) const {
    return transfer_action(dst_, src_, a_dst, unmap_joints(q_src), q_src, J);
  }

  /// The elbow branch the rule picks for configuration `q` (rad, or normalised: the sign is the
  /// same) of any arm: the sign of `sum(q[1..])`, zero counting as positive.
  template <int K>
  [[nodiscard]] static Elbow elbow_of(const Vector<Scalar, K>& q) noexcept {
    return q.template tail<K - 1>().sum() >= Scalar(0) ? Elbow::positive : Elbow::negative;
  }

  /// The source arm.
  [[nodiscard]] const SrcArm& source() const noexcept { return src_; }
  /// The target arm.
  [[nodiscard]] const DstArm& target() const noexcept { return dst_; }
  /// The settings.
  [[nodiscard]] const Options& options() const noexcept { return opt_; }

 private:
  template <class From, class To>
  Vector<Scalar, To::dof> transfer_joints(const From& from, const To& to, const Vector<Scalar, From::dof>& qn,
                                          Eigen::Matrix<Scalar, To::dof, From::dof>* J = nullptr) const {
    const typename From::Configuration q = qn * pi_v<Scalar>;
    const Scalar rr = to.reach() / from.reach();
    const typename To::Point p = from.end_effector(q) * rr;
    typename To::IkJacobian G;
    const Vector<Scalar, To::dof> out = to.inverse_kinematics(p, elbow_of<From::dof>(q), opt_.ik, J ? &G : nullptr).q / pi_v<Scalar>;
    // d(out) / d(qn) = (1 / pi) G rr J_from (pi): the factors of pi cancel.
    if (J) *J = G * (rr * from.jacobian(q));
    return out;
  }

  template <class From, class To>
  Vector<Scalar, To::dof> transfer_joints_near(const From& from, const To& to, const Vector<Scalar, From::dof>& qn,
                                               const Vector<Scalar, To::dof>& prev_n) const {
    const typename From::Configuration q = qn * pi_v<Scalar>;
    const typename To::Point p = from.end_effector(q) * (to.reach() / from.reach());
    const typename To::Configuration prev = prev_n * pi_v<Scalar>;
    if constexpr (To::dof == 2) {
      const auto a = to.inverse_kinematics(p, Elbow::positive, opt_.ik).q;
      const auto b = to.inverse_kinematics(p, Elbow::negative, opt_.ik).q;
      auto dist = [&](const typename To::Configuration& c) {
        typename To::Configuration d = c - prev;
        for (int i = 0; i < To::dof; ++i) d[i] = wrap_angle(d[i]);
        return d.cwiseAbs().maxCoeff();
      };
      return (dist(a) <= dist(b) ? a : b) / pi_v<Scalar>;
    } else {
      return to.inverse_kinematics_from(p, prev, opt_.ik).q / pi_v<Scalar>;
    }
  }

  // The damped pseudo-inverse of arm `to`'s Jacobian `J` applied to `v`, with the adaptive
  // damping of this file's description (`kinematics::damped_solve`).
  template <class To>
  Vector<Scalar, To::dof> damped_solve(const To& to, const typename To::Jacobian& J, const Vector<Scalar, 2>& v) const {
    return kinematics::damped_solve<Scalar, To::dof>(J, v, to.reach(), {opt_.singular_threshold, opt_.damping});
  }

  // Action of arm `to` at joints `q_to_n` reproducing the end-effector displacement (in reaches)
  // of action `a` of arm `from` at joints `q_from_n`, plus the null-space term; `J_a` (optional):
  // its derivative in `a` (see `map_action`).
  template <class From, class To>
  Vector<Scalar, To::dof> transfer_action(const From& from, const To& to, const Vector<Scalar, From::dof>& a,
                                          const Vector<Scalar, From::dof>& q_from_n,
                                          const Vector<Scalar, To::dof>& q_to_n,
                                          Eigen::Matrix<Scalar, To::dof, From::dof>* J_a = nullptr) const {
    constexpr int K = To::dof, NF = From::dof;
    using DA = Eigen::Matrix<Scalar, K, NF>;
    const typename From::Configuration q_from = q_from_n * pi_v<Scalar>;
    const typename To::Configuration q_to = q_to_n * pi_v<Scalar>;
    const Scalar rr = to.reach() / from.reach();
    const Vector<Scalar, 2> v = from.jacobian(q_from) * a * rr;
    // Joints at a limit that the solution would push further out are locked (their Jacobian
    // column removed) and the rest re-solved: the environment would clamp them anyway.
    typename To::Jacobian J = to.jacobian(q_to);
    Vector<Scalar, K> keep = Vector<Scalar, K>::Ones();
    const Vector<Scalar, K> primary = kinematics::solve_with_joint_locking<Scalar, K>(
        J, keep, q_to, [&](const typename To::Jacobian& Jl) { return damped_solve(to, Jl, v); });
    // With the locked joints held, primary = J^+ v is linear in a.
    Eigen::Matrix<Scalar, K, 2> P;
    DA d_primary;
    if (J_a) {
      P = kinematics::damped_pseudo_inverse<Scalar, K>(J, to.reach(), {opt_.singular_threshold, opt_.damping});
      d_primary = P * (rr * from.jacobian(q_from));
    }
    const Scalar m1 = primary.cwiseAbs().maxCoeff();
    if (opt_.nullspace_gain <= 0 || !(m1 < Scalar(1))) {
      Eigen::Matrix<Scalar, K, K> d_clip;
      const Vector<Scalar, K> out = clip_to_unit_box<Scalar, K>(primary, J_a ? &d_clip : nullptr);
      if (J_a) *J_a = d_clip * d_primary;
      return out;
    }
    // Secondary objective, in the null space of J: move towards the pose of arm `to` that
    // corresponds (T_s^-1 or T_s, elbow rule on the *predicted* next pose of arm `from`) to where
    // `a` takes arm `from`.
    const Scalar dq = Scalar(opt_.dq_max);
    const typename From::Configuration raw = q_from + dq * a;
    const typename From::Configuration next = From::clamp_to_limits(raw);
    const typename To::Point p = from.end_effector(next) * rr;
    typename To::IkJacobian G;
    const typename To::Configuration goal =
        to.inverse_kinematics(p, elbow_of<From::dof>(next), opt_.ik, J_a ? &G : nullptr).q;
    Vector<Scalar, K> d;
    for (int i = 0; i < K; ++i) d[i] = J.col(i).isZero(0) ? Scalar(0) : wrap_angle(goal[i] - q_to[i]) / dq;
    const Vector<Scalar, K> null = Scalar(opt_.nullspace_gain) * (d - damped_solve(to, J, Vector<Scalar, 2>(J * d)));
    // The null-space term is at most as large as the source action (so a zero action maps to zero)
    // and is scaled by the largest s in [0, 1] with |primary + s null|_inf <= 1: the end-effector
    // part is never scaled.
    const Scalar cap = a.cwiseAbs().maxCoeff(), mn = null.cwiseAbs().maxCoeff();
    Scalar s = mn > cap ? cap / mn : Scalar(1);
    int bound = -1;  // the entry whose box bound sets s (-1: the cap or 1)
    for (int i = 0; i < K; ++i) {
      const Scalar t = null[i] > Scalar(0)   ? (Scalar(1) - primary[i]) / null[i]
                       : null[i] < Scalar(0) ? (Scalar(-1) - primary[i]) / null[i]
                                             : s;
      if (t < s) s = t, bound = i;
    }
    const Scalar scale = std::max(Scalar(0), s);
    if (J_a) {
      // d null / da = g (I - J^+ J) dd / da, dd / da = G dp / da / dq on the free joints,
      // dp / da = rr J_from(next) d next / da, d next / da = dq on the joints the clamp leaves.
      Eigen::Matrix<Scalar, 2, NF> dp = rr * from.jacobian(next);
      for (int j = 0; j < NF; ++j) dp.col(j) *= (raw[j] > From::q_min && raw[j] < From::q_max) ? dq : Scalar(0);
      DA dd = G * dp / dq;
      for (int i = 0; i < K; ++i)
        if (J.col(i).isZero(0)) dd.row(i).setZero();
      const DA d_null = Scalar(opt_.nullspace_gain) * (dd - P * (J * dd));
      Eigen::Matrix<Scalar, 1, NF> ds = Eigen::Matrix<Scalar, 1, NF>::Zero();
      if (s > Scalar(0)) {
        if (bound >= 0) {
          const Scalar b = null[bound] > Scalar(0) ? Scalar(1) : Scalar(-1);
          ds = (-d_primary.row(bound) * null[bound] - (b - primary[bound]) * d_null.row(bound)) / (null[bound] * null[bound]);
        } else if (mn > cap) {
          Index ka = 0, kn = 0;
          a.cwiseAbs().maxCoeff(&ka);
          null.cwiseAbs().maxCoeff(&kn);
          Eigen::Matrix<Scalar, 1, NF> d_cap = Eigen::Matrix<Scalar, 1, NF>::Zero();
          d_cap[ka] = a[ka] >= Scalar(0) ? Scalar(1) : Scalar(-1);
          const Eigen::Matrix<Scalar, 1, NF> d_mn = (null[kn] >= Scalar(0) ? Scalar(1) : Scalar(-1)) * d_null.row(kn);
          ds = (d_cap * mn - cap * d_mn) / (mn * mn);
        }
      }
      *J_a = d_primary + scale * d_null + null * ds;
    }
    return primary + scale * null;
  }

  SrcArm src_;
  DstArm dst_;
  Options opt_;
};

static_assert(DifferentiableArmMapping<AnalyticMapping<PlanarArm<2>, PlanarArm<3>>>);

}  // namespace armxfer
