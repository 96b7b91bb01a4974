#pragma once
/// @file
/// @brief The interface every mapping between two arms shares (`ArmMapping`), and
/// `map_observation`, which maps an observation's joint block and passes its task block through.
///
/// A mapping is between **arms**, not environments (docs/architecture.md): `T_s` maps the target arm's
/// joints to the source arm's joints, `T_a` a source action (normalised joint increments) to a
/// target action, given the target arm's joints. Joints are in the observation's normalised
/// units `q / pi`. The task block of an observation (errors, end effector, ball, target,
/// distances, in units of the reach) is the same physical quantity for every arm and passes
/// through unchanged, so a mapping fitted on Reach applies to Push as well.
#include <armxfer/core/types.hpp>
#include <armxfer/kinematics/angles.hpp>

#include <Eigen/Core>
#include <cmath>
#include <concepts>

namespace armxfer {

/// A mapping from a target arm to a source arm.
///
/// Requires `Map::source_arm`, `Map::target_arm` (arms with `dof`), `Map::Scalar`, and, with
/// N = source dof and M = target dof:
/// - `map.map_joints(q_dst)`: `T_s`, M normalised target joints -> N normalised source joints;
/// - `map.map_action(a_src, q_dst)`: `T_a`, N source action entries and the M normalised target
///   joints -> M target action entries in [-1, 1].
template <class Map>
concept ArmMapping =
    requires {
      typename Map::source_arm;
      typename Map::target_arm;
      typename Map::Scalar;
      requires Map::source_arm::dof > 0 && Map::target_arm::dof > 0;
    } &&
    requires(const Map& m, const Vector<typename Map::Scalar, Map::target_arm::dof>& q_dst,
             const Vector<typename Map::Scalar, Map::source_arm::dof>& a_src) {
      { m.map_joints(q_dst) } -> std::convertible_to<Vector<typename Map::Scalar, Map::source_arm::dof>>;
      { m.map_action(a_src, q_dst) } -> std::convertible_to<Vector<typename Map::Scalar, Map::target_arm::dof>>;
    };

/// `v` scaled down (if needed) so that its largest absolute entry is at most 1: the direction is
/// kept, unlike entry-wise clipping. A vector with a non-finite entry is returned unchanged.
///
/// `d_v` (optional): the derivative of the result with respect to `v`: the identity where
/// `|v|_inf <= 1`, else `I / m - v sign(v_k) e_k^T / m^2` with `m = |v_k|` the largest entry (the
/// first of equal ones).
template <class Scalar, int K>
[[nodiscard]] Vector<Scalar, K> clip_to_unit_box(const Vector<Scalar, K>& v,
                                                 Eigen::Matrix<Scalar, K, K>* d_v = nullptr) noexcept {
  const Scalar m = v.cwiseAbs().maxCoeff();
  if (d_v) {
    d_v->setIdentity();
    if (m > Scalar(1)) {
      Index k = 0;
      v.cwiseAbs().maxCoeff(&k);
      *d_v /= m;
      d_v->col(k) -= v * ((v[k] >= Scalar(0) ? Scalar(1) : Scalar(-1)) / (m * m));
    }
  }
  return m > Scalar(1) ? Vector<Scalar, K>(v / m) : v;
}

/// The source-arm observation for target-arm observation `obs_dst` of task `TaskT`: the joint
/// block (first M entries, `q / pi`) mapped by `map.map_joints`, the task block (the remaining
/// `TaskT::task_dim` entries) passed through unchanged.
template <class TaskT, ArmMapping Map>
[[nodiscard]] Vector<typename Map::Scalar, Map::source_arm::dof + TaskT::task_dim> map_observation(
    const Map& map, const Vector<typename Map::Scalar, Map::target_arm::dof + TaskT::task_dim>& obs_dst) {
  constexpr int N = Map::source_arm::dof, M = Map::target_arm::dof;
  Vector<typename Map::Scalar, N + TaskT::task_dim> out;
  out.template head<N>() = map.map_joints(Vector<typename Map::Scalar, M>(obs_dst.template head<M>()));
  out.template tail<TaskT::task_dim>() = obs_dst.template tail<TaskT::task_dim>();
  return out;
}

}  // namespace armxfer
