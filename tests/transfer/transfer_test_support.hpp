// Helpers shared by the transfer tests.
#pragma once
#include "../io/temp_dir.hpp"

#include <armxfer/core/concepts.hpp>
#include <armxfer/env/vec_env.hpp>

#include <cstdint>

namespace transfer_test {

// Success statistics of K episodes.
struct Outcome {
  int episodes = 0;
  int successes = 0;
  double mean_length = 0;
  [[nodiscard]] double rate() const { return episodes ? double(successes) / episodes : 0.0; }
};

// Runs K episodes one after the other with the seeds `evaluate` uses (episode k:
// VecEnv<E>::episode_seed(seed, k, 0)), resetting the policy before each when it has reset().
// `evaluate` itself needs a const act() and interleaves the K episodes step by step, which a
// stateful controller (ScriptedReach/ScriptedPush and their Transferred wrappers) cannot follow.
template <class P, class E>
  requires armxfer::PolicyFor<P, E>
Outcome run_sequential(P& policy, E env, int episodes, std::uint64_t seed) {
  Outcome out;
  out.episodes = episodes;
  long steps = 0;
  for (int k = 0; k < episodes; ++k) {
    auto obs = env.reset(armxfer::VecEnv<E>::episode_seed(seed, k, 0));
    if constexpr (requires { policy.reset(); }) policy.reset();
    for (;;) {
      const auto r = env.step(policy.act(obs));
      obs = r.observation;
      if (r.terminated || r.truncated) {
        out.successes += r.terminated;
        break;
      }
    }
    steps += env.steps();
  }
  out.mean_length = double(steps) / episodes;
  return out;
}

// A unique temporary directory, removed at scope exit.
using io_test::TempDir;

}  // namespace transfer_test
