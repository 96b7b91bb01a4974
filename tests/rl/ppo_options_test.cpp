// PPO's switches, each against a run with it off: advantage normalisation, the target-KL early
// stop, the policy's gradient-norm clip and the learning-rate schedule.
#include "probe_env.hpp"

#include <armxfer/io/binary.hpp>
#include <armxfer/rl/ppo.hpp>

#include <catch2/catch.hpp>
#include <cstdio>

using namespace armxfer;
using rl_test::Probe;
using rl_test::ProbeVecEnv;

namespace {
using ProbePolicy = GaussianPolicy<Mlp<1, 16, 1>>;
using ProbeCritic = BasicMlp<float, Tanh, 1, 16, 1>;
using Ppo = PPO<ProbePolicy, ProbeCritic>;

PPOConfig probe_config() {
  PPOConfig c;
  c.num_envs = 16;
  c.n_steps = 8;
  c.epochs = 4;
  c.minibatch_size = 32;
  c.total_timesteps = 16 * 8 * 3;
  c.normalize_obs = false;
  c.ent_coef = 0;
  c.seed = 5;
  return c;
}

// The whole training state (policy, log_std, normaliser, critic, optimisers, random streams).
Bytes state(const Ppo& ppo) {
  ByteWriter w;
  ppo.save_state(w);
  return w.bytes();
}

float max_abs_change(const Eigen::VectorXf& a, const Eigen::VectorXf& b) { return (a - b).cwiseAbs().maxCoeff(); }
}  // namespace

TEST_CASE("norm_adv: equal advantages normalise to zero and leave the policy as it is", "[rl][ppo]") {
  // Probe::constant: one observation, reward 1, one-step episodes, so every advantage in a
  // minibatch is the same 1 - V(0). Normalised, each is 0 and the policy gradient vanishes.
  for (const bool norm : {true, false}) {
    PPOConfig c = probe_config();
    c.norm_adv = norm;
    Ppo ppo(c);
    ProbeVecEnv<Probe::constant> env(c.num_envs);
    const Eigen::VectorXf policy0 = ppo.policy().net.params(), critic0 = ppo.critic().params();
    const auto log_std0 = ppo.policy().log_std;
    ppo.iterate(env);
    INFO("norm_adv = " << norm);
    CHECK(ppo.critic().params() != critic0);  // the critic learns either way
    if (norm) {
      CHECK(ppo.policy().net.params() == policy0);
      CHECK(ppo.policy().log_std == log_std0);
    } else {
      CHECK(max_abs_change(ppo.policy().net.params(), policy0) > 1e-4f);
      CHECK(ppo.policy().log_std != log_std0);
    }
  }
}

TEST_CASE("target_kl: the epochs stop after the first one whose approximate KL exceeds it", "[rl][ppo]") {
  PPOConfig one = probe_config();
  one.epochs = 1;
  PPOConfig stop = probe_config();  // 4 epochs, but any KL above 1e-12 stops after the first
  stop.target_kl = 1e-12;
  PPOConfig all = probe_config();  // 4 epochs, no early stop
  auto after_one_iteration = [](const PPOConfig& c) {
    Ppo ppo(c);
    ProbeVecEnv<Probe::obs_action> env(c.num_envs);
    const IterationLog log = ppo.iterate(env);
    REQUIRE(log.approx_kl > 1e-12);
    return state(ppo);
  };
  const Bytes s_one = after_one_iteration(one);
  CHECK(after_one_iteration(stop) == s_one);
  CHECK(after_one_iteration(all) != s_one);
}

TEST_CASE("max_grad_norm bounds the policy's and the critic's steps", "[rl][ppo]") {
  // Adam divides by the gradient's scale, so a gradient clipped to a norm of 1e-9 moves each
  // parameter by at most lr * 1e-9 / eps = 1e-7 per step (eps = 1e-5, lr = 1e-3); unclipped, by
  // about lr.
  for (const double max_norm : {1e-9, 0.5}) {
    PPOConfig c = probe_config();
    c.max_grad_norm = max_norm;
    c.ent_coef = 0.01;  // the entropy gradient is clipped with the policy's
    Ppo ppo(c);
    ProbeVecEnv<Probe::obs_action> env(c.num_envs);
    const Eigen::VectorXf policy0 = ppo.policy().net.params(), critic0 = ppo.critic().params();
    const Eigen::VectorXf log_std0 = ppo.policy().log_std;
    ppo.iterate(env);  // 4 epochs x 4 minibatches = 16 Adam steps
    const float dp = max_abs_change(ppo.policy().net.params(), policy0);
    const float ds = max_abs_change(ppo.policy().log_std, log_std0);
    const float dc = max_abs_change(ppo.critic().params(), critic0);
    std::printf("max_grad_norm %g: largest change of a policy parameter %.3g, log_std %.3g, critic %.3g\n", max_norm,
                dp, ds, dc);
    if (max_norm < 1e-6) {
      CHECK(dp < 16 * 1e-7f);
      CHECK(ds < 16 * 1e-7f);
      CHECK(dc < 16 * 1e-7f);
    } else {
      CHECK(dp > 1e-3f);
      CHECK(ds > 1e-3f);
      CHECK(dc > 1e-3f);
    }
  }
}

TEST_CASE("anneal_lr: the learning rate falls linearly from learning_rate towards 0", "[rl][ppo]") {
  PPOConfig on = probe_config();
  on.total_timesteps = 16 * 8 * 4;  // 4 iterations
  PPOConfig off = on;
  off.anneal_lr = false;
  Ppo a(on), b(off);
  ProbeVecEnv<Probe::obs_action> env_a(on.num_envs), env_b(off.num_envs);
  for (int k = 1; k <= 4; ++k) {
    const IterationLog la = a.iterate(env_a), lb = b.iterate(env_b);
    INFO("iteration " << k);
    CHECK(la.learning_rate == Approx(on.learning_rate * (1.0 - (k - 1) / 4.0)).epsilon(1e-6));
    CHECK(lb.learning_rate == Approx(off.learning_rate).epsilon(1e-6));
    // The first iteration runs at the full rate in both; from the second on the steps differ.
    if (k == 1) CHECK(state(a) == state(b));
    else CHECK(a.policy().net.params() != b.policy().net.params());
  }
}
