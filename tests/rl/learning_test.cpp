// Learning outcome at a fixed seed and step budget (never wall-clock): 2-DoF Reach with the
// default PPO config.
#include <armxfer/rl/evaluate.hpp>
#include <armxfer/rl/ppo.hpp>

#include <catch2/catch.hpp>
#include <cstdio>

using namespace armxfer;

TEST_CASE("PPO with the default config solves 2-DoF Reach (>= 95% over 200 seeded episodes)", "[rl][learning]") {
  using E = Env<PlanarArm<2>, Task<Reach>>;
  PPOConfig cfg;  // defaults, but for the budget
  cfg.total_timesteps = 3'000'000;
  cfg.seed = 1;
  PPO<GaussianPolicy<Mlp<4, 64, 64, 2>>> ppo(cfg);
  VecEnv<E> env(cfg.num_envs);
  ppo.learn(env);
  const auto stats = evaluate(ppo.policy(), E{}, 200, 12345);
  std::printf("PPO, 2-DoF Reach, %lld steps, seed 1: success %.3f, return %.2f, final distance %.4f\n",
              (long long)ppo.total_steps(), stats.success_rate, stats.mean_return, stats.mean_final_distance);
  CHECK(stats.success_rate >= 0.95);
  CHECK(stats.mean_final_distance < 0.1);
}
