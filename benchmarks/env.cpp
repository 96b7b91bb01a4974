// Environment stepping throughput: VecEnv<Env<PlanarArm<N>, Task>>::step over B environments (one
// core), for Reach and Push, N in {2, 3, 7}, B in {1, 64, 1024, 16384}; and a single Env::step.
//
// The action batch is fixed (drawn once, uniform in [-1, 1]), so only stepping is timed. Episodes
// end by the step limit (or, rarely, by success) and auto-reset, which is part of the timing.
// items_per_second is environment steps per second.
//
//   bench_env --benchmark_min_time=0.1
#include <armxfer/core/random.hpp>
#include <armxfer/env/env.hpp>
#include <armxfer/env/vec_env.hpp>
#include <benchmark/benchmark.h>

#include <cstdint>

namespace {

using armxfer::Index;
using ReachTask = armxfer::Task<armxfer::Reach>;
using PushTask = armxfer::Task<armxfer::Push>;

template <class V>
typename V::ActBatch fixed_actions(Index batch) {
  armxfer::Rng rng(7);
  typename V::ActBatch a(V::act_dim, batch);
  for (Index j = 0; j < a.rows(); ++j)
    for (Index b = 0; b < batch; ++b) a(j, b) = rng.uniform<float>(-1.0f, 1.0f);
  return a;
}

// VecEnv::step: shape and finiteness checks, the batched step kernel, auto-reset.
template <class TaskT, int N>
void BM_VecEnvStep(benchmark::State& state) {
  using V = armxfer::VecEnv<armxfer::Env<armxfer::PlanarArm<N>, TaskT>>;
  const Index batch = state.range(0);
  V venv(batch);
  venv.reset(1);
  const typename V::ActBatch actions = fixed_actions<V>(batch);
  for (auto _ : state) {
    venv.step(actions);
    benchmark::DoNotOptimize(venv.observations().data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(batch) * static_cast<std::int64_t>(state.iterations()));
}

// VecEnv::step_range over the whole batch: the same without the per-step action checks.
template <class TaskT, int N>
void BM_VecEnvStepRange(benchmark::State& state) {
  using V = armxfer::VecEnv<armxfer::Env<armxfer::PlanarArm<N>, TaskT>>;
  const Index batch = state.range(0);
  V venv(batch);
  venv.reset(1);
  const typename V::ActBatch actions = fixed_actions<V>(batch);
  for (auto _ : state) {
    venv.step_range(actions, 0, batch);
    benchmark::DoNotOptimize(venv.observations().data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(batch) * static_cast<std::int64_t>(state.iterations()));
}

// One Env::step at a time, resetting with the next seed when an episode ends.
template <class TaskT, int N>
void BM_EnvStep(benchmark::State& state) {
  using E = armxfer::Env<armxfer::PlanarArm<N>, TaskT>;
  E env;
  std::uint64_t seed = 1;
  env.reset(seed);
  armxfer::Rng rng(7);
  typename E::Action action;
  for (int j = 0; j < N; ++j) action[j] = rng.uniform<float>(-1.0f, 1.0f);
  for (auto _ : state) {
    const typename E::Result r = env.step(action);
    benchmark::DoNotOptimize(r.reward);
    if (r.terminated || r.truncated) env.reset(++seed);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void batches(benchmark::internal::Benchmark* b) {
  for (const int batch : {1, 64, 1024, 16384}) b->Arg(batch);
}

BENCHMARK_TEMPLATE(BM_VecEnvStep, ReachTask, 2)->Apply(batches);
BENCHMARK_TEMPLATE(BM_VecEnvStep, ReachTask, 3)->Apply(batches);
BENCHMARK_TEMPLATE(BM_VecEnvStep, ReachTask, 7)->Apply(batches);
BENCHMARK_TEMPLATE(BM_VecEnvStep, PushTask, 2)->Apply(batches);
BENCHMARK_TEMPLATE(BM_VecEnvStep, PushTask, 3)->Apply(batches);
BENCHMARK_TEMPLATE(BM_VecEnvStep, PushTask, 7)->Apply(batches);
BENCHMARK_TEMPLATE(BM_VecEnvStepRange, ReachTask, 2)->Apply(batches);
BENCHMARK_TEMPLATE(BM_VecEnvStepRange, PushTask, 2)->Apply(batches);
BENCHMARK_TEMPLATE(BM_EnvStep, ReachTask, 2);
BENCHMARK_TEMPLATE(BM_EnvStep, ReachTask, 3);
BENCHMARK_TEMPLATE(BM_EnvStep, ReachTask, 7);
BENCHMARK_TEMPLATE(BM_EnvStep, PushTask, 2);
BENCHMARK_TEMPLATE(BM_EnvStep, PushTask, 3);
BENCHMARK_TEMPLATE(BM_EnvStep, PushTask, 7);

}  // namespace

BENCHMARK_MAIN();
