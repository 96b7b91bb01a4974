// PPO benchmarks: training throughput (env steps/s including updates), time to 95% success on
// 2-DoF Reach, and policy inference throughput.
#include <armxfer/rl/evaluate.hpp>
#include <armxfer/rl/ppo.hpp>

#include <benchmark/benchmark.h>
#include <chrono>

using namespace armxfer;
using E = Env<PlanarArm<2>, Task<Reach>>;
using Policy = GaussianPolicy<Mlp<4, 64, 64, 2>>;

// Env steps per second of PPO iterations (rollout + update) with the default config.
static void BM_PpoTrainingThroughput(benchmark::State& state) {
  PPOConfig cfg;
  cfg.threads = int(state.range(0));
  cfg.total_timesteps = std::int64_t(1) << 40;  // never reached; iterations are driven here
  PPO<Policy> ppo(cfg);
  VecEnv<E> env(cfg.num_envs);
  for (auto _ : state) benchmark::DoNotOptimize(ppo.iterate(env).approx_kl);
  state.SetItemsProcessed(state.iterations() * cfg.batch_size());
  state.SetLabel("env-steps/s incl. updates, 64x64, threads=" + std::to_string(cfg.threads));
}
BENCHMARK(BM_PpoTrainingThroughput)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Wall seconds from scratch until the deterministic policy reaches 95% success over 200 seeded
// episodes, evaluated at the first iteration at or past each multiple of 204800 env steps (every
// 12-13 iterations of the default 16384-step batch, every 50 of a 4096-step one); evaluation time
// excluded. One seed per benchmark arg.
static void BM_TimeTo95(benchmark::State& state) {
  constexpr std::int64_t eval_every = 204'800;
  for (auto _ : state) {
    PPOConfig cfg;
    cfg.seed = std::uint64_t(state.range(0));
    cfg.total_timesteps = 6'000'000;
    PPO<Policy> ppo(cfg);
    VecEnv<E> env(cfg.num_envs);
    double train_s = 0, steps = 0;
    bool reached = false;
    std::int64_t next_eval = eval_every;
    auto t0 = std::chrono::steady_clock::now();
    ppo.learn(env, [&](const IterationLog& l) {
      if (l.total_timesteps < next_eval) return true;
      next_eval += eval_every;
      train_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      reached = evaluate(ppo.policy(), E{}, 200, 12345).success_rate >= 0.95;
      steps = double(l.total_timesteps);
      t0 = std::chrono::steady_clock::now();
      return !reached;
    });
    state.SetIterationTime(train_s);
    state.counters["reached"] = reached;
    state.counters["env_steps"] = steps;
  }
}
BENCHMARK(BM_TimeTo95)->DenseRange(1, 5)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

// Deterministic actions per second of a 64x64 policy, batched forward at B samples.
static void BM_PolicyInference(benchmark::State& state) {
  const Index B = state.range(0);
  Policy p = PPO<Policy>::fresh_policy(PPOConfig{});
  Eigen::Matrix<float, 4, Eigen::Dynamic> obs = Eigen::Matrix<float, 4, Eigen::Dynamic>::Random(4, B);
  if (B == 1) {
    const Vector<float, 4> o = obs.col(0);
    for (auto _ : state) benchmark::DoNotOptimize(p.act(o));
  } else {
    for (auto _ : state) benchmark::DoNotOptimize(p.net.forward(obs).data());
  }
  state.SetItemsProcessed(state.iterations() * B);
}
BENCHMARK(BM_PolicyInference)->Arg(1)->Arg(64)->Arg(1024);

BENCHMARK_MAIN();
