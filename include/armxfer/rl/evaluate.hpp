#pragma once
/// @file
/// @brief Deterministic evaluation of any policy over K seeded episodes (report IV.1.5 statistics).
#include <armxfer/core/concepts.hpp>
#include <armxfer/env/vec_env.hpp>

#include <cstdint>
#include <vector>

namespace armxfer {

/// Statistics of K evaluation episodes.
struct EvalStats {
  int episodes = 0;             ///< K.
  double success_rate = 0;      ///< Fraction of episodes that ended in success.
  double mean_return = 0;       ///< Mean undiscounted return.
  double mean_final_distance = 0;  ///< Mean task distance at the last step (reaches).
  double mean_length = 0;       ///< Mean episode length (steps).
  std::vector<double> returns;  ///< Per-episode returns, in seed order.
  std::vector<std::uint8_t> successes;  ///< Per-episode success flags.
};

/// Runs `episodes` episodes of `policy` (deterministic: `policy.act`) on copies of `env`
/// (`Env<Arm, Task>`); episode k uses seed `VecEnv<E>::episode_seed(seed, k, 0)`, so every arm of the
/// same reach sees the same targets, balls and start points. A policy whose `act` is not `const`
/// keeps state across an episode: each episode then runs on its own copy of `policy`, reset first
/// when it has a `reset()`, so the result is the same as running the episodes one by one.
template <class Policy, class E>
  requires PolicyFor<Policy, E>
EvalStats evaluate(const Policy& policy, const E& env, int episodes, std::uint64_t seed) {
  require(episodes > 0, "evaluate: episodes", episodes, "must be > 0");
  constexpr bool stateless = requires(const Policy& p, const typename E::Observation& o) { p.act(o); };
  // One copy per episode for a stateful policy (none for a stateless one).
  std::vector<Policy> copies;
  if constexpr (!stateless) {
    copies.assign(std::size_t(episodes), policy);
    if constexpr (requires(Policy& p) { p.reset(); })
      for (Policy& p : copies) p.reset();
  }
  auto act = [&](Index b, const typename E::Observation& o) {
    if constexpr (stateless) return policy.act(o);
    else return copies[std::size_t(b)].act(o);
  };
  VecEnv<E> vec(episodes, env.arm(), env.task());
  vec.reset(seed);
  EvalStats s;
  s.episodes = episodes;
  s.returns.assign(std::size_t(episodes), 0.0);
  s.successes.assign(std::size_t(episodes), 0);
  std::vector<std::uint8_t> finished(std::size_t(episodes), 0);
  int remaining = episodes;
  typename VecEnv<E>::ActBatch actions(E::act_dim, episodes);
  while (remaining > 0) {
    for (Index b = 0; b < episodes; ++b) {
      if (finished[std::size_t(b)]) actions.col(b).setZero();
      else actions.col(b) = act(b, typename E::Observation(vec.observations().col(b)));
    }
    vec.step(actions);
    for (Index b = 0; b < episodes; ++b) {
      if (finished[std::size_t(b)] || !vec.episode_done(b)) continue;
      finished[std::size_t(b)] = 1;
      --remaining;
      const auto& ep = vec.last_episode();
      s.returns[std::size_t(b)] = ep.ret[b];
      s.successes[std::size_t(b)] = ep.success[b];
      s.success_rate += ep.success[b];
      s.mean_return += ep.ret[b];
      s.mean_final_distance += ep.final_distance[b];
      s.mean_length += ep.length[b];
    }
  }
  s.success_rate /= episodes;
  s.mean_return /= episodes;
  s.mean_final_distance /= episodes;
  s.mean_length /= episodes;
  return s;
}

}  // namespace armxfer
