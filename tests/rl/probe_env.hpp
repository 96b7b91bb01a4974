// Probe environments in the style of "Debugging RL, Without the Agonizing Pain" (Andy Jones),
// batched with VecEnv's interface: each isolates one part of PPO (probe_test.cpp, ppo_options_test.cpp).
#pragma once
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>

#include <Eigen/Core>
#include <cstdint>

namespace rl_test {
using namespace armxfer;

/// The probes. Every episode is one step long but for `two_step`; `truncated` ends each of its
/// one-step episodes by the time limit (truncation), not by termination.
enum class Probe { constant, obs_dependent, action_dependent, two_step, obs_action, truncated };

/// A batched one-dimensional probe environment with VecEnv's interface.
template <Probe P>
struct ProbeVecEnv {
  static constexpr int obs_dim = 1, act_dim = 1;
  using ObsBatch = Batch<float, 1>;
  using ActBatch = Batch<float, 1>;
  struct Stats {
    BatchScalar<float> ret, final_distance;
    Eigen::Array<std::int32_t, 1, Eigen::Dynamic> length;
    Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> success;
  };
  explicit ProbeVecEnv(Index n) : rng(11) {
    obs.setZero(1, n);
    final_obs.setZero(1, n);
    rew.setZero(n);
    trunc.setZero(n);
    done.setZero(n);
    t.setZero(n);
    last.ret.setZero(n);
    last.final_distance.setZero(n);
    last.length.setOnes(n);
    last.success.setZero(n);
  }
  Index size() const { return obs.cols(); }
  void draw(Index b) {
    t[b] = 0;
    obs(0, b) = (P == Probe::obs_dependent || P == Probe::obs_action) ? (rng.uniform() < 0.5 ? -1.0f : 1.0f) : 0.0f;
  }
  const ObsBatch& reset(std::uint64_t) {
    for (Index b = 0; b < size(); ++b) draw(b);
    return obs;
  }
  void step(const ActBatch& a) {
    for (Index b = 0; b < size(); ++b) {
      float r = 0;
      bool d = true;
      switch (P) {
        case Probe::constant:
        case Probe::truncated: r = 1; break;
        case Probe::obs_dependent: r = obs(0, b); break;
        case Probe::action_dependent: r = -(a(0, b) - 0.5f) * (a(0, b) - 0.5f); break;
        case Probe::obs_action: r = -(a(0, b) - 0.5f * obs(0, b)) * (a(0, b) - 0.5f * obs(0, b)); break;
        case Probe::two_step:
          d = t[b] == 1;
          r = d ? 1.0f : 0.0f;
          break;
      }
      rew[b] = r;
      done[b] = d;
      trunc[b] = d && P == Probe::truncated;
      if (d) {
        final_obs(0, b) = obs(0, b);
        last.ret[b] = r;
        draw(b);
      } else {
        t[b] += 1;
        obs(0, b) = 1.0f;
      }
    }
  }
  const ObsBatch& observations() const { return obs; }
  const BatchScalar<float>& rewards() const { return rew; }
  const Eigen::Array<std::uint8_t, 1, Eigen::Dynamic>& truncated() const { return trunc; }
  bool episode_done(Index b) const { return done[b] != 0; }
  const ObsBatch& final_observation() const { return final_obs; }
  const Stats& last_episode() const { return last; }

  ObsBatch obs, final_obs;
  BatchScalar<float> rew;
  Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> trunc, done;
  Eigen::Array<std::int32_t, 1, Eigen::Dynamic> t;
  Stats last;
  Rng rng;
};

}  // namespace rl_test
