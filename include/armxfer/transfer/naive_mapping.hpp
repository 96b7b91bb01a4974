#pragma once
/// @file
/// @brief `NaiveMapping<SrcArm, DstArm>`: the copy-the-joints transfer baseline (no learning, no
/// kinematics).
#include <armxfer/core/types.hpp>
#include <armxfer/kinematics/planar_arm.hpp>
#include <armxfer/transfer/differentiable_mapping.hpp>

#include <Eigen/Core>

namespace armxfer {

/// The naive transfer baseline: the source joints are the first target joints (extra source
/// joints at zero when the source has more), and the source action drives the first target joints
/// (extra target joints held still, action 0). No learning, no kinematics.
template <class SrcArm, class DstArm>
class NaiveMapping {
 public:
  using source_arm = SrcArm;                    ///< The arm the policy was trained on.
  using target_arm = DstArm;                    ///< The arm the policy is transferred to.
  using Scalar = typename DstArm::scalar_type;  ///< Scalar type.
  static constexpr int src_dof = SrcArm::dof;   ///< N.
  static constexpr int dst_dof = DstArm::dof;   ///< M.
  static constexpr int common = src_dof < dst_dof ? src_dof : dst_dof;  ///< min(N, M).
  using JointJacobian = Eigen::Matrix<Scalar, src_dof, dst_dof>;   ///< d T_s / d q_dst.
  using ActionJacobian = Eigen::Matrix<Scalar, dst_dof, src_dof>;  ///< d T_a / d a_src.

  /// `T_s`: the first min(N, M) target joints, zeros after. `J` (optional): its derivative, the
  /// selection of those joints.
  [[nodiscard]] Vector<Scalar, src_dof> map_joints(const Vector<Scalar, dst_dof>& q_dst, JointJacobian* J = nullptr) const {
    if (J) *J = JointJacobian::Identity();
    Vector<Scalar, src_dof> q = Vector<Scalar, src_dof>::Zero();
    q.template head<common>() = q_dst.template head<common>();
    return q;
  }
  /// `T_a`: the source action on the first min(N, M) target joints, zeros after. `J` (optional):
  /// its derivative in `a_src`.
  [[nodiscard]] Vector<Scalar, dst_dof> map_action(const Vector<Scalar, src_dof>& a_src,
                                                   const Vector<Scalar, dst_dof>& /*q_dst*/, ActionJacobian* J = nullptr) const {
    if (J) *J = ActionJacobian::Identity();
    Vector<Scalar, dst_dof> a = Vector<Scalar, dst_dof>::Zero();
    a.template head<common>() = a_src.template head<common>();
    return a;
  }
};

static_assert(DifferentiableArmMapping<NaiveMapping<PlanarArm<2>, PlanarArm<3>>>);

}  // namespace armxfer
