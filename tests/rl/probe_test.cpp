// Probe environments in the style of "Debugging RL, Without the Agonizing Pain" (Andy Jones):
// each isolates one part of PPO, and the value and policy must learn the known answer within a
// small budget. The margins, 0.01 for values and 0.02 for mean actions, are 15 or more times the
// errors the tests print, and far below the gaps a wrong discount or a missing bootstrap opens
// (0.5 and 1).
#include "probe_env.hpp"

#include <armxfer/rl/ppo.hpp>

#include <catch2/catch.hpp>
#include <cstdio>

using namespace armxfer;
using rl_test::Probe;
using rl_test::ProbeVecEnv;

namespace {
using ProbePolicy = GaussianPolicy<Mlp<1, 16, 1>>;
using ProbeCritic = BasicMlp<float, Tanh, 1, 16, 1>;

PPOConfig probe_config(std::int64_t steps, double gamma = 0.9) {
  PPOConfig c;
  c.num_envs = 16;
  c.n_steps = 8;
  c.epochs = 4;    // the probes' budgets were measured at 4 epochs
  c.ent_coef = 0;  // and without an entropy bonus
  c.minibatch_size = 32;
  c.total_timesteps = steps;
  c.normalize_obs = false;  // read the critic on raw observations
  c.learning_rate = 3e-3;
  c.gamma = gamma;
  c.seed = 3;
  return c;
}

template <Probe P>
PPO<ProbePolicy, ProbeCritic> train_probe(std::int64_t steps, double gamma = 0.9) {
  PPO<ProbePolicy, ProbeCritic> ppo(probe_config(steps, gamma));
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
  std::printf("probe 1: V(0) = %.4f (expected 1)\n", value(ppo, 0));
  CHECK(value(ppo, 0) == Approx(1.0).margin(0.01));
}

TEST_CASE("probe 2: an observation-dependent reward is learned by the value", "[rl][probe]") {
  const auto ppo = train_probe<Probe::obs_dependent>(20'000);
  std::printf("probe 2: V(1) = %.4f, V(-1) = %.4f (expected 1, -1)\n", value(ppo, 1), value(ppo, -1));
  CHECK(value(ppo, 1) == Approx(1.0).margin(0.01));
  CHECK(value(ppo, -1) == Approx(-1.0).margin(0.01));
}

TEST_CASE("probe 3: an action-dependent reward is learned by the policy", "[rl][probe]") {
  const auto ppo = train_probe<Probe::action_dependent>(30'000);
  std::printf("probe 3: mu(0) = %.4f (expected 0.5)\n", mean_action(ppo, 0));
  CHECK(mean_action(ppo, 0) == Approx(0.5).margin(0.02));
}

TEST_CASE("probe 4: a two-step discounted reward is learned by the value", "[rl][probe]") {
  // gamma = 0.5, so that V(0) = gamma * 1 is far from what gamma = 1 (1.0) or no discounting of
  // the second step would give.
  const auto ppo = train_probe<Probe::two_step>(20'000, 0.5);
  std::printf("probe 4: V(1) = %.4f, V(0) = %.4f (expected 1, 0.5)\n", value(ppo, 1), value(ppo, 0));
  CHECK(value(ppo, 1) == Approx(1.0).margin(0.01));
  CHECK(value(ppo, 0) == Approx(0.5).margin(0.01));  // gamma * 1
}

TEST_CASE("probe 5: an observation-and-action-dependent reward is learned by the policy", "[rl][probe]") {
  const auto ppo = train_probe<Probe::obs_action>(40'000);
  std::printf("probe 5: mu(1) = %.4f, mu(-1) = %.4f (expected 0.5, -0.5)\n", mean_action(ppo, 1), mean_action(ppo, -1));
  CHECK(mean_action(ppo, 1) == Approx(0.5).margin(0.02));
  CHECK(mean_action(ppo, -1) == Approx(-0.5).margin(0.02));
}

TEST_CASE("probe 6: a truncated episode bootstraps from the value of its final observation", "[rl][probe]") {
  // Reward 1 in every step, every episode cut by the time limit after one step from the same
  // observation: with the bootstrap V = 1 + gamma V = 1 / (1 - gamma) = 2 at gamma = 0.5; an
  // episode treated as terminated would give V = 1.
  const auto ppo = train_probe<Probe::truncated>(20'000, 0.5);
  std::printf("probe 6: V(0) = %.4f (expected 2; 1 without the bootstrap)\n", value(ppo, 0));
  CHECK(value(ppo, 0) == Approx(2.0).margin(0.01));
}
