#include "../io/temp_dir.hpp"

#include <armxfer/rl/checkpoint.hpp>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

using namespace armxfer;
namespace fs = std::filesystem;

namespace {
using E2 = Env<PlanarArm<2>, Task<Reach>>;
using Pol2 = GaussianPolicy<Mlp<4, 16, 16, 2>>;
using Cri2 = BasicMlp<float, Tanh, 4, 16, 16, 1>;

PPOConfig small_config() {
  PPOConfig c;
  c.num_envs = 8;
  c.n_steps = 16;
  c.minibatch_size = 32;
  c.total_timesteps = 8 * 16 * 6;
  c.seed = 7;
  return c;
}

}  // namespace

TEST_CASE("resuming from a checkpoint continues bit-identically", "[rl][io]") {
  const io_test::TempDir tmp;
  const fs::path& dir = tmp.path();
  const PPOConfig cfg = small_config();
  // Uninterrupted run.
  PPO<Pol2, Cri2> full(cfg);
  VecEnv<E2> env_full(cfg.num_envs);
  full.learn(env_full);
  // Interrupted after 3 iterations, saved, reloaded, finished.
  PPO<Pol2, Cri2> part(cfg);
  VecEnv<E2> env_part(cfg.num_envs);
  part.learn(env_part, [](const IterationLog& l) { return l.iteration < 3; });
  REQUIRE(part.iteration() == 3);
  save_checkpoint(dir / "c.ckpt", part, env_part);
  auto loaded = load_checkpoint<Pol2, Cri2, E2>(dir / "c.ckpt");
  loaded.ppo.learn(loaded.env);
  CHECK(loaded.ppo.iteration() == full.iteration());
  CHECK(loaded.ppo.policy().net.params() == full.policy().net.params());
  CHECK(loaded.ppo.policy().log_std == full.policy().log_std);
  CHECK(loaded.ppo.critic().params() == full.critic().params());
  CHECK(loaded.env.observations() == env_full.observations());
}

TEST_CASE("a checkpoint of another arm or task, a corrupt or a truncated one is refused", "[rl][io]") {
  const io_test::TempDir tmp;
  const fs::path& dir = tmp.path();
  const PPOConfig cfg = small_config();
  PPO<Pol2, Cri2> ppo(cfg);
  VecEnv<E2> env(cfg.num_envs);
  ppo.iterate(env);
  save_checkpoint(dir / "c.ckpt", ppo, env);
  using E3 = Env<PlanarArm<3>, Task<Reach>>;
  using Pol3 = GaussianPolicy<Mlp<5, 16, 16, 3>>;
  using Cri3 = BasicMlp<float, Tanh, 5, 16, 16, 1>;
  CHECK_THROWS_WITH((load_checkpoint<Pol3, Cri3, E3>(dir / "c.ckpt")),
                    Catch::Contains("shape mismatch") && Catch::Contains("arm=2") && Catch::Contains("arm=3"));
  using P2 = Env<PlanarArm<2>, Task<Push>>;
  using PolP = GaussianPolicy<Mlp<10, 16, 16, 2>>;
  using CriP = BasicMlp<float, Tanh, 10, 16, 16, 1>;
  CHECK_THROWS_WITH((load_checkpoint<PolP, CriP, P2>(dir / "c.ckpt")), Catch::Contains("task=push"));
  // Flip one byte in the body.
  Bytes bytes = read_file_bytes(dir / "c.ckpt");
  Bytes bad = bytes;
  bad[bad.size() / 2] ^= std::byte{0x40};
  write_file_atomic(dir / "bad.ckpt", bad);
  CHECK_THROWS_WITH((load_checkpoint<Pol2, Cri2, E2>(dir / "bad.ckpt")), Catch::Contains("checksum"));
  Bytes cut(bytes.begin(), bytes.begin() + long(bytes.size() * 2 / 3));
  write_file_atomic(dir / "cut.ckpt", cut);
  CHECK_THROWS_WITH((load_checkpoint<Pol2, Cri2, E2>(dir / "cut.ckpt")), Catch::Contains("truncated"));
  CHECK_NOTHROW(load_checkpoint<Pol2, Cri2, E2>(dir / "c.ckpt"));
}

TEST_CASE("the whole training state is identical whatever the thread count", "[rl]") {
  // Policy, log_std, normaliser, critic, the three optimisers' moments and step counts, the random
  // streams, the counters and the recent episodes (PPO::save_state), and the environments' state.
  PPOConfig c1 = small_config();
  c1.threads = 1;
  PPOConfig c2 = c1;
  c2.threads = 2;
  PPOConfig c4 = c1;
  c4.threads = 4;
  auto run = [](const PPOConfig& c) -> Bytes {
    PPO<Pol2, Cri2> ppo(c);
    VecEnv<E2> env(c.num_envs);
    ppo.learn(env);
    ByteWriter w;
    ppo.save_state(w);
    env.save_state(w);
    return w.bytes();
  };
  const Bytes s1 = run(c1);
  CHECK(run(c2) == s1);
  CHECK(run(c4) == s1);
  PPOConfig other = c1;
  other.seed = 8;
  CHECK(run(other) != s1);
}

TEST_CASE("critic warm-up: only the critic learns in the first iterations, then the policy too", "[rl]") {
  PPOConfig c = small_config();
  c.critic_warmup_iterations = 3;
  PPO<Pol2, Cri2> ppo(c);
  VecEnv<E2> env(c.num_envs);
  const Eigen::VectorXf policy0 = ppo.policy().net.params();
  const auto log_std0 = ppo.policy().log_std;
  Eigen::VectorXf critic_before = ppo.critic().params();
  for (int it = 1; it <= 3; ++it) {
    ppo.iterate(env);
    CHECK(ppo.policy().net.params() == policy0);
    CHECK(ppo.policy().log_std == log_std0);
    CHECK(ppo.critic().params() != critic_before);
    critic_before = ppo.critic().params();
  }
  ppo.iterate(env);
  CHECK(ppo.policy().net.params() != policy0);
  CHECK(ppo.policy().log_std != log_std0);
  PPOConfig bad = small_config();
  bad.critic_warmup_iterations = -1;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("ppo.critic_warmup_iterations") && Catch::Contains("-1"));
}
