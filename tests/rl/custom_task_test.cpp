// PPO, checkpoints and evaluation compose with a task the library does not know (hold_task.hpp).
#include "../env/hold_task.hpp"
#include "../io/temp_dir.hpp"

#include <armxfer/rl/checkpoint.hpp>
#include <armxfer/rl/evaluate.hpp>
#include <armxfer/rl/ppo.hpp>

#include <catch2/catch.hpp>
#include <cstdio>

using namespace armxfer;
using hold_task::Hold;

namespace {
using E = Env<PlanarArm<2>, Task<Hold>>;
using Pol = GaussianPolicy<Mlp<E::obs_dim, 64, 64, E::act_dim>>;
using Cri = BasicMlp<float, Tanh, E::obs_dim, 64, 64, 1>;
}  // namespace

TEST_CASE("a hold-task checkpoint names the task's state and resumes bit-identically", "[rl][task]") {
  const io_test::TempDir tmp;
  PPOConfig cfg;
  cfg.num_envs = 8;
  cfg.n_steps = 16;
  cfg.minibatch_size = 32;
  cfg.total_timesteps = 8 * 16 * 4;
  cfg.seed = 3;
  PPO<Pol, Cri> full(cfg);
  VecEnv<E> env_full(cfg.num_envs);
  full.learn(env_full);
  PPO<Pol, Cri> part(cfg);
  VecEnv<E> env_part(cfg.num_envs);
  part.learn(env_part, [](const IterationLog& l) { return l.iteration < 2; });
  save_checkpoint(tmp.path() / "hold.ckpt", part, env_part);
  CHECK(peek_container_header(tmp.path() / "hold.ckpt").shape_tag.find("task=hold state=q,ee,target,held") !=
        std::string::npos);
  auto loaded = load_checkpoint<Pol, Cri, E>(tmp.path() / "hold.ckpt");
  CHECK(loaded.env.state().held.matrix() == env_part.state().held.matrix());
  loaded.ppo.learn(loaded.env);
  CHECK(loaded.ppo.policy().net.params() == full.policy().net.params());
  CHECK(loaded.env.observations() == env_full.observations());
}

TEST_CASE("PPO with the default config learns the hold task (2-DoF, 1M steps, seed 1)", "[rl][learning][task]") {
  PPOConfig cfg;
  cfg.total_timesteps = 1'000'000;
  cfg.seed = 1;
  PPO<Pol, Cri> ppo(cfg);
  VecEnv<E> env(cfg.num_envs);
  const auto before = evaluate(ppo.policy(), E{}, 200, 12345);
  ppo.learn(env);
  const auto after = evaluate(ppo.policy(), E{}, 200, 12345);
  std::printf("PPO, 2-DoF hold, %lld steps, seed 1: success %.3f (untrained %.3f), return %.2f\n",
              (long long)ppo.total_steps(), after.success_rate, before.success_rate, after.mean_return);
  CHECK(after.success_rate >= 0.9);
  CHECK(before.success_rate <= 0.1);
}
