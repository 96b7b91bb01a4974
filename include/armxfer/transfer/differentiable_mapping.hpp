#pragma once
/// @file
/// @brief `DifferentiableArmMapping`: a mapping between two arms whose `T_s` and `T_a` also
/// return their Jacobians, as optional outputs next to the values (the last argument, a pointer;
/// `nullptr` computes none).
///
/// With N source joints and M target joints, in the observation's normalised units (joints
/// `q / pi`, actions in [-1, 1]):
/// - `map.map_joints(q_dst, &J)`, `J = d T_s / d q_dst` (N x M);
/// - `map.map_action(a_src, q_dst, &J)`, `J = d T_a / d a_src` at fixed `q_dst` (M x N).
///
/// A mapping is piecewise smooth (joint locking, branch rules, the box scaling): a Jacobian is
/// that of the piece the arguments lie in. Fine-tuning through a fixed mapping
/// (`TransferChainNet`) back-propagates through `J^T`. `NaiveMapping`, `AnalyticMapping` and the
/// learned `Mapping` model it.
#include <armxfer/core/types.hpp>
#include <armxfer/transfer/arm_mapping.hpp>

#include <Eigen/Core>
#include <concepts>

namespace armxfer {

/// An `ArmMapping` whose `map_joints` and `map_action` take an optional Jacobian output (see this
/// file's description).
template <class Map>
concept DifferentiableArmMapping =
    ArmMapping<Map> &&
    requires(const Map& m, const Vector<typename Map::Scalar, Map::target_arm::dof>& q_dst,
             const Vector<typename Map::Scalar, Map::source_arm::dof>& a_src,
             Eigen::Matrix<typename Map::Scalar, Map::source_arm::dof, Map::target_arm::dof>* d_joints,
             Eigen::Matrix<typename Map::Scalar, Map::target_arm::dof, Map::source_arm::dof>* d_action) {
      { m.map_joints(q_dst, d_joints) } -> std::convertible_to<Vector<typename Map::Scalar, Map::source_arm::dof>>;
      { m.map_action(a_src, q_dst, d_action) } -> std::convertible_to<Vector<typename Map::Scalar, Map::target_arm::dof>>;
    };

}  // namespace armxfer
