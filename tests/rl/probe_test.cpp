// Probe environments in the style of "Debugging RL, Without the Agonizing Pain" (Andy Jones):
// each isolates one part of PPO, and the value and policy must learn the known answer within a
// small budget.
#include <armxfer/rl/ppo.hpp>

#include <catch2/catch.hpp>

using namespace armxfer;

namespace {
enum class Probe { constant, obs_dependent, action_dependent, two_step, obs_action };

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
        case Probe::constant: r = 1; break;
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

using ProbePolicy = GaussianPolicy<Mlp<1, 16, 1>>;
using ProbeCritic = BasicMlp<float, Tanh, 1, 16, 1>;

PPOConfig probe_config(std::int64_t steps) {
  PPOConfig c;
  c.num_envs = 16;
  c.n_steps = 8;
  c.epochs = 4;    // the probes' budgets were measured at 4 epochs
  c.ent_coef = 0;  // and without an entropy bonus
  c.minibatch_size = 32;
  c.total_timesteps = steps;
  c.normalize_obs = false;  // read the critic on raw observations
  c.learning_rate = 3e-3;
  c.gamma = 0.9;
  c.seed = 3;
  return c;
}

template <Probe P>
PPO<ProbePolicy, ProbeCritic> train_probe(std::int64_t steps) {
  PPO<ProbePolicy, ProbeCritic> ppo(probe_config(steps));
  ProbeVecEnv<P> env(16);
  ppo.learn(env);
  return ppo;
}

float value(const PPO<ProbePolicy, ProbeCritic>& ppo, float o) { return ppo.critic().forward(Vector<float, 1>(o))[0]; }
float mean_action(const PPO<ProbePolicy, ProbeCritic>& ppo, float o) {
  return ppo.policy().net.forward(Vector<float, 1>(o))[0];
}
}  // namespace

TEST_CASE("probe 1: a constant reward is learned by the value", "[rl][probe]") {
  const auto ppo = train_probe<Probe::constant>(10'000);
  CHECK(value(ppo, 0) == Approx(1.0).margin(0.05));
}

TEST_CASE("probe 2: an observation-dependent reward is learned by the value", "[rl][probe]") {
  const auto ppo = train_probe<Probe::obs_dependent>(20'000);
  CHECK(value(ppo, 1) == Approx(1.0).margin(0.1));
  CHECK(value(ppo, -1) == Approx(-1.0).margin(0.1));
}

TEST_CASE("probe 3: an action-dependent reward is learned by the policy", "[rl][probe]") {
  const auto ppo = train_probe<Probe::action_dependent>(30'000);
  CHECK(mean_action(ppo, 0) == Approx(0.5).margin(0.1));
}

TEST_CASE("probe 4: a two-step discounted reward is learned by the value", "[rl][probe]") {
  const auto ppo = train_probe<Probe::two_step>(20'000);
  CHECK(value(ppo, 1) == Approx(1.0).margin(0.1));
  CHECK(value(ppo, 0) == Approx(0.9).margin(0.1));  // gamma * 1
}

TEST_CASE("probe 5: an observation-and-action-dependent reward is learned by the policy", "[rl][probe]") {
  const auto ppo = train_probe<Probe::obs_action>(40'000);
  CHECK(mean_action(ppo, 1) == Approx(0.5).margin(0.15));
  CHECK(mean_action(ppo, -1) == Approx(-0.5).margin(0.15));
}
