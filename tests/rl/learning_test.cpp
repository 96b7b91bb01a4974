// Learning outcome at a fixed seed and step budget (never wall-clock): 2-DoF Reach with the
// default PPO config.
#include <armxfer/rl/evaluate.hpp>
#include <armxfer/rl/ppo.hpp>

#include <catch2/catch.hpp>

using namespace armxfer;

TEST_CASE("PPO with the default config solves 2-DoF Reach (>= 95% over 200 seeded episodes)", "[rl][learning]") {
  using E = Env<PlanarArm<2>, Task<Reach>>;
  PPOConfig cfg;  // defaults, but for the budget
  cfg.total_timesteps = 3'000'000;
  cfg.seed = 1;
  PPO<GaussianPolicy<Mlp<4, 64, 64, 2>>> ppo(cfg);
  VecEnv<E> env(cfg.num_envs);
  double best = 0;
  ppo.learn(env, [&](const IterationLog& l) {
    if (l.iteration % 100 == 0 || l.iteration == cfg.num_iterations()) {
      best = evaluate(ppo.policy(), E{}, 200, 12345).success_rate;
      INFO("iteration " << l.iteration << " success " << best);
    }
    return true;
  });
  const auto stats = evaluate(ppo.policy(), E{}, 200, 12345);
  INFO("final success " << stats.success_rate << " return " << stats.mean_return);
  CHECK(stats.success_rate >= 0.95);
  CHECK(stats.mean_final_distance < 0.1);
}
