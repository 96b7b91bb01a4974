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
#include <armxfer/core/error.hpp>
#include <armxfer/core/size_check.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/kinematics/planar_arm.hpp>
#include <armxfer/transfer/arm_mapping.hpp>

#include <Eigen/Core>
#include <cmath>
#include <concepts>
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
/// **Tracking a redundant source.** A source arm with N >= 3 joints reaches each point with a
/// whole family of configurations, so the one the policy would be in is not a function of the
/// target joints. When the mapping has `map_joints_near` (`AnalyticMapping`, `Mapping`),
/// `T_s` then tracks it through the episode: the first `act` after `reset()` uses
/// `map_joints(q_dst)`; each later one uses `map_joints_near(q_dst, q_pred)`, where
/// `q_pred = clip(q_src + dq_max a_src, -pi, pi)` is where the source arm would be after the
/// previous action (the source's own posture, moved as its policy moved it), pulled onto the target's
/// end effector. `act` is then non-const and one `Transferred` drives one episode at a time
/// (`evaluate` gives each episode its own copy). With N = 2, or a mapping without
/// `map_joints_near`, `T_s` is stateless.
///
/// **A 2-joint target keeps to a branch.** When the source is tracked and the mapping has
/// `map_action_on_branch` and `elbow_of` (`AnalyticMapping` with M = 2), `T_a` is that: the episode
/// starts on the target's own elbow branch (`elbow_of(q_dst)`), and the mapping changes it where
/// the base joint would have to turn through its limit.
///
/// Sizes: `task_dim = Policy::obs_dim - Map::source_arm::dof`,
/// `obs_dim = Map::target_arm::dof + task_dim`, `act_dim = Map::target_arm::dof`.
/// `act` is `const` when the policy's `act` is (a `GaussianPolicy`) and `T_s` is stateless, else
/// non-const; `reset()` starts an episode (it forwards to the policy's, if it has one).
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
  /// True when `T_s` tracks the source configuration through an episode (see the class).
  static constexpr bool tracks_source =
      src_dof >= 3 && requires(const Map& m, const Vector<Scalar, dst_dof>& qd, const Vector<Scalar, src_dof>& qs) {
        { m.map_joints_near(qd, qs) } -> std::convertible_to<Vector<Scalar, src_dof>>;
      };
  /// True when `T_a` keeps the target to an elbow branch through an episode (see the class).
  static constexpr bool follows_branch =
      tracks_source && requires(const Map& m, const Vector<Scalar, src_dof>& a, const Vector<Scalar, dst_dof>& qd,
                                const Vector<Scalar, src_dof>& qs, Elbow& b) {
        { m.map_action_on_branch(a, qd, qs, b) } -> std::convertible_to<Vector<Scalar, dst_dof>>;
        { m.elbow_of(qd) } -> std::convertible_to<Elbow>;
      };
  static constexpr int task_dim = Policy::obs_dim - src_dof;  ///< Task block size.
  static constexpr int obs_dim = dst_dof + task_dim;          ///< Target observation size.
  static constexpr int act_dim = dst_dof;                     ///< Target action size.
  using Observation = Vector<Scalar, obs_dim>;                ///< Target observation.
  using Action = Vector<Scalar, act_dim>;                     ///< Target action.
  using SourceObservation = Vector<Scalar, Policy::obs_dim>;  ///< What the policy sees.
  using SourceAction = Vector<Scalar, Policy::act_dim>;       ///< What the policy outputs.

  /// `policy` acting through `map`; `dq_max` (rad, > 0): the source arm's joint increment of a
  /// unit action (its task's `dq_max`), used only when `tracks_source`.
  Transferred(Policy policy, Map map, double dq_max = 0.1)
      : policy_(std::move(policy)), map_(std::move(map)), dq_max_(Scalar(dq_max)) {
    require(std::isfinite(dq_max) && dq_max > 0, "Transferred: dq_max", dq_max, "must be finite and > 0");
  }

  /// The source observation the policy sees for target observation `obs`: `T_s` on the joint
  /// block (tracked, when `tracks_source`, from the last `act`), the task block unchanged.
  [[nodiscard]] SourceObservation source_observation(const Observation& obs) const {
    SourceObservation o;
    o.template head<src_dof>() = source_joints(Vector<Scalar, dst_dof>(obs.template head<dst_dof>()));
    o.template tail<task_dim>() = obs.template tail<task_dim>();
    return o;
  }

  /// The target action for target observation `obs` (a policy with a `const` `act`, stateless `T_s`).
  [[nodiscard]] Action act(const Observation& obs) const
    requires(!tracks_source && requires(const Policy& p, const SourceObservation& o) { p.act(o); })
  {
    return step_with(policy_, obs).action;
  }

  /// The target action for target observation `obs`; advances the tracked source configuration.
  [[nodiscard]] Action act(const Observation& obs) {
    const Step st = step_with(policy_, obs);
    if constexpr (tracks_source) {
      // Where the source arm would be after its action (the environment's step, normalised units).
      const Scalar step = dq_max_ / pi_v<Scalar>;
      q_pred_ = (st.q_src + step * st.a_src.cwiseMax(Scalar(-1)).cwiseMin(Scalar(1))).cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
      branch_ = st.branch;
      tracking_ = true;
    }
    return st.action;
  }

  /// Starts an episode: forgets the tracked source configuration and resets the policy (when it
  /// has a `reset()`).
  void reset()
    requires(tracks_source || requires(Policy& p) { p.reset(); })
  {
    tracking_ = false;
    if constexpr (requires(Policy& p) { p.reset(); }) policy_.reset();
  }

  /// The source-arm policy.
  [[nodiscard]] Policy& policy() noexcept { return policy_; }
  /// The source-arm policy (read-only).
  [[nodiscard]] const Policy& policy() const noexcept { return policy_; }
  /// The mapping.
  [[nodiscard]] const Map& mapping() const noexcept { return map_; }

 private:
  using SrcJoints = Vector<Scalar, src_dof>;

  // T_s at target joints q_dst (normalised): tracked from the last prediction, or stateless.
  SrcJoints source_joints(const Vector<Scalar, dst_dof>& q_dst) const {
    if constexpr (tracks_source) {
      if (tracking_) return map_.map_joints_near(q_dst, q_pred_);
    }
    return map_.map_joints(q_dst);
  }

  struct Step {
    Action action;        // a_dst, in [-1, 1]^M
    SrcJoints q_src;      // T_s(q_dst), normalised
    SourceAction a_src;   // the policy's action
    Elbow branch;         // the target's elbow branch after the step (used only when follows_branch)
  };

  template <class P>
  Step step_with(P& policy, const Observation& obs) const {
    const Vector<Scalar, dst_dof> q_dst = obs.template head<dst_dof>();
    Step st;
    st.q_src = source_joints(q_dst);
    SourceObservation o;
    o.template head<src_dof>() = st.q_src;
    o.template tail<task_dim>() = obs.template tail<task_dim>();
    st.a_src = policy.act(o);
    Action a;
    st.branch = branch_;
    if constexpr (follows_branch) {
      if (!tracking_) st.branch = map_.elbow_of(q_dst);  // the episode starts on the target's own branch
      a = map_.map_action_on_branch(st.a_src, q_dst, st.q_src, st.branch);
    } else if constexpr (requires { map_.map_action(st.a_src, q_dst, st.q_src); }) {
      a = map_.map_action(st.a_src, q_dst, st.q_src);
    } else {
      a = map_.map_action(st.a_src, q_dst);
    }
    st.action = clip_to_unit_box<Scalar, act_dim>(a);
    return st;
  }

  Policy policy_;
  Map map_;
  Scalar dq_max_;
  // Tracking state (used only when tracks_source): the predicted source joints (normalised).
  SrcJoints q_pred_ = SrcJoints::Zero();
  Elbow branch_ = Elbow::positive;  // the target's elbow branch (used only when follows_branch)
  bool tracking_ = false;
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
