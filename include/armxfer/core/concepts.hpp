#pragma once
/// @file
/// @brief The concepts that make compositions checkable: `Environment<E>` and `PolicyFor<P, E>`.
#include <concepts>
#include <cstdint>
#include <type_traits>

namespace armxfer {

/// An episodic environment with fixed-size observations and actions.
///
/// Requires `E::obs_dim`, `E::act_dim`, the vector types `E::Observation` and `E::Action` of those
/// sizes, `reset(seed)` returning the first observation and `step(action)` returning a result with
/// `observation`, `reward`, `terminated` and `truncated`.
template <class E>
concept Environment = requires(E env, const typename E::Action& a, std::uint64_t seed) {
  typename E::Scalar;
  typename E::Observation;
  typename E::Action;
  requires E::obs_dim > 0 && E::act_dim > 0;
  requires E::Observation::RowsAtCompileTime == E::obs_dim;
  requires E::Action::RowsAtCompileTime == E::act_dim;
  { env.reset(seed) } -> std::convertible_to<typename E::Observation>;
  { env.step(a).observation } -> std::convertible_to<typename E::Observation>;
  { env.step(a).reward } -> std::convertible_to<typename E::Scalar>;
  { env.step(a).terminated } -> std::convertible_to<bool>;
  { env.step(a).truncated } -> std::convertible_to<bool>;
};

/// A deterministic policy for environment `E`: `p.act(observation)` returns an `E::Action`.
///
/// Policies declare the sizes they were built for (`P::obs_dim`, `P::act_dim`); they must match the
/// environment's. Use `check_policy_for<P, E>()` to get a message that names the disagreeing sizes.
template <class P, class E>
concept PolicyFor = Environment<E> && requires(P& p, const typename E::Observation& o) {
  requires P::obs_dim == E::obs_dim;
  requires P::act_dim == E::act_dim;
  { p.act(o) } -> std::convertible_to<typename E::Action>;
};

/// Compile-time check with readable messages: instantiate it where a policy meets an environment.
template <class P, class E>
constexpr bool check_policy_for() {
  static_assert(Environment<E>, "check_policy_for<P, E>: E does not model armxfer::Environment");
  static_assert(P::obs_dim == E::obs_dim,
                "policy/environment mismatch: the policy's obs_dim differs from the environment's obs_dim");
  static_assert(P::act_dim == E::act_dim,
                "policy/environment mismatch: the policy's act_dim differs from the environment's act_dim");
  return true;
}

}  // namespace armxfer
