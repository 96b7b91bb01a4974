#pragma once
/// @file
/// @brief `Transferred<Policy, Map>`: a source-arm policy driving a target arm through a mapping
/// (report III.1): `s_src = T_s(s_dst)`, `a_src = pi(s_src)`, `a_dst = T_a(a_src, q_dst)`.
///
/// A `Transferred` of a policy for `Env<SrcArm, T>` through a mapping `<SrcArm, DstArm>` models
/// `PolicyFor<Transferred<...>, Env<DstArm, T>>`. A composition whose sizes disagree does not
/// compile, and the diagnostic names the sizes: the checks are `static_assert`s inside small
/// class templates whose template arguments are the two sizes (`detail::SizesAgree...<Got,
/// Expected>`), so the compiler prints both numbers in the instantiation context. The policy
/// and the mapping are checked against each other when `Transferred<Policy, Map>` is
/// instantiated; against an environment by `check_transferred_for<T, E>()` and
/// `make_transferred<E>(policy, map)`.
#include <armxfer/core/concepts.hpp>
#include <armxfer/core/size_check.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/transfer/arm_mapping.hpp>

#include <Eigen/Core>
#include <type_traits>
#include <utility>

namespace armxfer {

namespace detail {

// Fails to compile, printing both sizes, unless the policy's act_dim (Got) equals the mapping's
// source-arm dof (Expected).
ARMXFER_SIZE_CHECK_EQUAL(SizesAgreePolicyActDimVsMappingSourceDof,
                         "Transferred<Policy, Map>: size mismatch: the policy's act_dim (Got) differs from the "
                         "mapping's source-arm dof (Expected)");

/// Fails to compile, printing both sizes, unless the policy's obs_dim (Got) exceeds the mapping's
/// source-arm dof (SourceDof): the observation must be the joint block and a task block.
template <int Got, int SourceDof>
struct SizesAgreePolicyObsDimVsMappingSourceDof {
  static_assert(Got > SourceDof,
                "Transferred<Policy, Map>: size mismatch: the policy's obs_dim (Got) must be larger than the "
                "mapping's source-arm dof (SourceDof); see SizesAgreePolicyObsDimVsMappingSourceDof<Got, SourceDof>");
  static constexpr bool value = Got > SourceDof;  ///< True when the sizes agree.
};

// Fails to compile, printing both sizes, unless the mapping's target-arm dof (Got) equals the
// environment's dof (Expected).
ARMXFER_SIZE_CHECK_EQUAL(SizesAgreeMappingTargetDofVsEnvDof,
                         "Transferred<Policy, Map> used with Env: size mismatch: the mapping's target-arm dof "
                         "(Got) differs from the environment's dof (Expected)");

// Fails to compile, printing both sizes, unless the policy's task block size (Got) equals the
// environment's (Expected): a policy for another task.
ARMXFER_SIZE_CHECK_EQUAL(SizesAgreePolicyTaskDimVsEnvTaskDim,
                         "Transferred<Policy, Map> used with Env: size mismatch: the policy's task block size "
                         "(Got) differs from the environment's task_dim (Expected), a policy for another task?");

}  // namespace detail

/// A policy trained on the source arm of `Map`, acting on the target arm.
///
/// `act(obs_dst)`: the joint block of `obs_dst` (`q_dst / pi`) is mapped by `T_s`
/// (`map.map_joints`), the task block passes through, the policy acts on that source
/// observation, and its action goes through `T_a` (`map.map_action(a_src, q_dst)`; or
/// `map.map_action(a_src, q_dst, q_src)` when the mapping has that overload, which reuses
/// `T_s(q_dst)`), then is scaled into [-1, 1] keeping its direction (`clip_to_unit_box`).
///
/// Sizes: `task_dim = Policy::obs_dim - Map::source_arm::dof`,
/// `obs_dim = Map::target_arm::dof + task_dim`, `act_dim = Map::target_arm::dof`.
/// `act` is `const` when the policy's `act` is (a `GaussianPolicy`), else non-const (a scripted
/// controller with a plan); `reset()` forwards to the policy's, if it has one.
template <class Policy, ArmMapping Map>
class Transferred {
  static constexpr int src_dof = Map::source_arm::dof;
  static constexpr int dst_dof = Map::target_arm::dof;
  static_assert(detail::SizesAgreePolicyActDimVsMappingSourceDof<Policy::act_dim, src_dof>::value);
  static_assert(detail::SizesAgreePolicyObsDimVsMappingSourceDof<Policy::obs_dim, src_dof>::value);

 public:
  using policy_type = Policy;                     ///< The source-arm policy.
  using mapping_type = Map;                       ///< The mapping.
  using Scalar = typename Map::Scalar;            ///< Scalar type.
  static constexpr int task_dim = Policy::obs_dim - src_dof;  ///< Task block size.
  static constexpr int obs_dim = dst_dof + task_dim;          ///< Target observation size.
  static constexpr int act_dim = dst_dof;                     ///< Target action size.
  using Observation = Vector<Scalar, obs_dim>;                ///< Target observation.
  using Action = Vector<Scalar, act_dim>;                     ///< Target action.
  using SourceObservation = Vector<Scalar, Policy::obs_dim>;  ///< What the policy sees.
  using SourceAction = Vector<Scalar, Policy::act_dim>;       ///< What the policy outputs.

  /// `policy` acting through `map`.
  Transferred(Policy policy, Map map) : policy_(std::move(policy)), map_(std::move(map)) {}

  /// The source observation the policy sees for target observation `obs`: `T_s` on the joint
  /// block, the task block unchanged.
  [[nodiscard]] SourceObservation source_observation(const Observation& obs) const {
    SourceObservation o;
    o.template head<src_dof>() = map_.map_joints(Vector<Scalar, dst_dof>(obs.template head<dst_dof>()));
    o.template tail<task_dim>() = obs.template tail<task_dim>();
    return o;
  }

  /// The target action for target observation `obs` (policy with a `const` `act`).
  [[nodiscard]] Action act(const Observation& obs) const
    requires requires(const Policy& p, const SourceObservation& o) { p.act(o); }
  {
    return act_with(policy_, obs);
  }

  /// The target action for target observation `obs`.
  [[nodiscard]] Action act(const Observation& obs) { return act_with(policy_, obs); }

  /// Resets the policy (when it has a `reset()`), e.g. at an episode start.
  void reset()
    requires requires(Policy& p) { p.reset(); }
  {
    policy_.reset();
  }

  /// The source-arm policy.
  [[nodiscard]] Policy& policy() noexcept { return policy_; }
  /// The source-arm policy (read-only).
  [[nodiscard]] const Policy& policy() const noexcept { return policy_; }
  /// The mapping.
  [[nodiscard]] const Map& mapping() const noexcept { return map_; }

 private:
  template <class P>
  Action act_with(P& policy, const Observation& obs) const {
    const Vector<Scalar, dst_dof> q_dst = obs.template head<dst_dof>();
    SourceObservation o;
    o.template head<src_dof>() = map_.map_joints(q_dst);
    o.template tail<task_dim>() = obs.template tail<task_dim>();
    const SourceAction a_src = policy.act(o);
    Action a;
    if constexpr (requires { map_.map_action(a_src, q_dst, Vector<Scalar, src_dof>(o.template head<src_dof>())); }) {
      a = map_.map_action(a_src, q_dst, Vector<Scalar, src_dof>(o.template head<src_dof>()));
    } else {
      a = map_.map_action(a_src, q_dst);
    }
    return clip_to_unit_box<Scalar, act_dim>(a);
  }

  Policy policy_;
  Map map_;
};

/// Compile-time check that `Transferred` type `T` fits environment `E`, with diagnostics that
/// print the sizes (the mapping's target dof against `E::dof`, the policy's task block against
/// `E::task_type::task_dim`); returns true. Instantiate it where a transferred policy meets an
/// environment.
template <class T, class E>
constexpr bool check_transferred_for() {
  static_assert(detail::SizesAgreeMappingTargetDofVsEnvDof<T::mapping_type::target_arm::dof, E::dof>::value);
  static_assert(detail::SizesAgreePolicyTaskDimVsEnvTaskDim<T::task_dim, E::task_type::task_dim>::value);
  static_assert(check_policy_for<T, E>());
  return true;
}

/// `Transferred<Policy, Map>(policy, map)`, checked at compile time against environment type `E`
/// (`check_transferred_for`), so a mismatched composition fails with the sizes named.
template <class E, class Policy, ArmMapping Map>
[[nodiscard]] Transferred<Policy, Map> make_transferred(Policy policy, Map map) {
  static_assert(check_transferred_for<Transferred<Policy, Map>, E>());
  return Transferred<Policy, Map>(std::move(policy), std::move(map));
}

}  // namespace armxfer
