// Transfer-layer costs (one core):
// - mapping inference, T_s + T_a per sample, for B samples: the analytic oracle (closed-form IK of
//   the 2-link source, damped pseudo-inverse with the null-space term) and the learned mapping
//   (64-64 tanh networks), the latter both sample by sample and batched (one matrix product per
//   layer for the whole batch); B = 1, 64, 1024;
// - a transferred policy's action against the plain policy's: GaussianPolicy<Mlp<4, 64, 64, 2>>
//   (random initialisation) on its own 2-joint observation, and through Mapping<2, 3> or
//   AnalyticMapping<2, 3> on a 3-joint observation (overhead ratio = the two times' quotient);
// - Mapping<2, 3>::fit time per epoch on a synthetic dataset of 100k pairs (batch 256, all
//   pair, cycle and kinematic terms on), reported as the manual time of one epoch;
// - PPO fine-tuning throughput through the chain T_a(mu(T_s(s))) (make_finetune_policy, the
//   study's configuration: mapping frozen, learning rate 1e-4) of a random 2-DoF Push policy on
//   3-DoF Push, env steps/s including updates, one thread, for the naive, analytic and learned
//   mappings (learned: unconditioned without refinement, as the time/dtw variants; kinematic:
//   state-conditioned T_a with 2 refinement iterations), against PPO from scratch on 3-DoF Push.
// items_per_second is samples (or actions, or pairs) per second.
//
//   bench_transfer --benchmark_min_time=0.2
#include <armxfer/core/random.hpp>
#include <armxfer/nn/mlp.hpp>
#include <armxfer/rl/gaussian_policy.hpp>
#include <armxfer/rl/ppo.hpp>
#include <armxfer/transfer/transfer.hpp>
#include <benchmark/benchmark.h>

#include <cstdint>
#include <type_traits>

namespace {

using armxfer::Index;
using Arm2 = armxfer::PlanarArm<2>;
using Arm3 = armxfer::PlanarArm<3>;
using Learned = armxfer::Mapping<Arm2, Arm3>;
using Analytic = armxfer::AnalyticMapping<Arm2, Arm3>;
using Policy = armxfer::GaussianPolicy<armxfer::Mlp<4, 64, 64, 2>>;

template <int Rows>
Eigen::Matrix<float, Rows, Eigen::Dynamic> uniform_matrix(Index cols, std::uint64_t seed, float lo = -1.0f, float hi = 1.0f) {
  armxfer::Rng rng(seed);
  Eigen::Matrix<float, Rows, Eigen::Dynamic> m(Rows, cols);
  for (Index c = 0; c < cols; ++c)
    for (int r = 0; r < Rows; ++r) m(r, c) = rng.uniform<float>(lo, hi);
  return m;
}

Policy random_policy() {
  armxfer::Rng rng(3);
  Policy p;
  p.net = armxfer::Mlp<4, 64, 64, 2>(rng);
  return p;
}

// T_s + T_a per sample, sample by sample.
template <class Map>
void BM_InferenceLoop(benchmark::State& state) {
  const Index B = state.range(0);
  const Map map;
  const auto q = uniform_matrix<3>(B, 1, -0.9f, 0.9f);
  const auto a = uniform_matrix<2>(B, 2);
  Eigen::Matrix<float, 3, Eigen::Dynamic> out(3, B);
  for (auto _ : state) {
    for (Index b = 0; b < B; ++b) {
      const armxfer::Vector<float, 3> qd = q.col(b);
      const armxfer::Vector<float, 2> qs = map.map_joints(qd);
      if constexpr (requires { map.map_action(a.col(b), qd, qs); }) {
        out.col(b) = map.map_action(armxfer::Vector<float, 2>(a.col(b)), qd, qs);
      } else {
        benchmark::DoNotOptimize(qs.data());
        out.col(b) = map.map_action(armxfer::Vector<float, 2>(a.col(b)), qd);
      }
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(B) * static_cast<std::int64_t>(state.iterations()));
}

// T_s + T_a of the learned mapping on the whole batch at once.
void BM_LearnedInferenceBatched(benchmark::State& state) {
  const Index B = state.range(0);
  Learned map;
  const auto q = uniform_matrix<3>(B, 1, -0.9f, 0.9f);
  const auto a = uniform_matrix<2>(B, 2);
  for (auto _ : state) {
    const auto& qs = map.map_joints_batch(q);
    benchmark::DoNotOptimize(qs.data());
    const auto ad = map.map_action_batch(a, q);
    benchmark::DoNotOptimize(ad.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(B) * static_cast<std::int64_t>(state.iterations()));
}

void BM_PolicyAct(benchmark::State& state) {
  const Policy policy = random_policy();
  const auto obs = uniform_matrix<4>(256, 5);
  Index k = 0;
  for (auto _ : state) {
    const auto a = policy.act(Policy::Observation(obs.col(k)));
    benchmark::DoNotOptimize(a.data());
    k = (k + 1) & 255;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

template <class Map>
void BM_TransferredAct(benchmark::State& state) {
  const armxfer::Transferred<Policy, Map> t(random_policy(), Map{});
  const auto obs = uniform_matrix<5>(256, 5, -0.9f, 0.9f);
  Index k = 0;
  for (auto _ : state) {
    const auto a = t.act(typename armxfer::Transferred<Policy, Map>::Observation(obs.col(k)));
    benchmark::DoNotOptimize(a.data());
    k = (k + 1) & 255;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// One training epoch over 100k synthetic pairs (one long episode, pair-level: no split).
void BM_MappingEpoch(benchmark::State& state) {
  const Index P = 100000;
  armxfer::AlignedDataset<2, 3> d;
  d.resize(P, 1);
  d.src_obs = uniform_matrix<4>(P, 11);
  d.dst_obs = uniform_matrix<5>(P, 12);
  d.src_act = uniform_matrix<2>(P, 13);
  d.dst_act = uniform_matrix<3>(P, 14);
  d.src_ee = uniform_matrix<2>(P, 15);
  d.dst_ee = uniform_matrix<2>(P, 16);
  for (Index i = 0; i < P; ++i) {
    d.step[i] = static_cast<std::int32_t>(i);
    d.episode[i] = 0;
  }
  d.src_done.setZero();
  d.dst_done.setZero();
  d.offsets = {0, P};
  d.seeds = {0};
  d.targets.setZero();
  d.src_steps.setZero();
  d.dst_steps.setZero();
  d.src_success.setZero();
  d.dst_success.setZero();
  armxfer::IndexPairs pairs;
  pairs.reserve(std::size_t(P));
  for (Index i = 0; i < P; ++i) pairs.push_back({i, i});
  armxfer::MappingConfig cfg;
  cfg.epochs = static_cast<int>(state.range(0));
  cfg.validation_fraction = 0;
  cfg.w_kinematic = 1.0;
  for (auto _ : state) {
    Learned map;
    const auto rep = map.fit(d, pairs, cfg);
    state.SetIterationTime(rep.seconds / cfg.epochs);
  }
  state.SetItemsProcessed(P * static_cast<std::int64_t>(state.iterations()));
}

using SrcPush = armxfer::Env<Arm2, armxfer::Task<armxfer::Push>>;
using DstPush = armxfer::Env<Arm3, armxfer::Task<armxfer::Push>>;
using PushCritic = armxfer::BasicMlp<float, armxfer::Tanh, DstPush::obs_dim, 64, 64, 1>;
struct Kinematic {};  // Learned with the kinematic variant's configuration

template <class Map>
auto finetune_mapping() {
  if constexpr (std::is_same_v<Map, Kinematic>) {
    armxfer::MappingConfig c;
    c.conditioned_action = true;
    c.refine_iterations = 2;
    return Learned(Arm2::uniform(), Arm3::uniform(), c);
  } else {
    return Map{};
  }
}

// The PPO configuration of the throughput benchmarks: defaults, one thread, a budget never reached.
armxfer::PPOConfig one_thread_ppo() {
  armxfer::PPOConfig cfg;
  cfg.threads = 1;
  cfg.total_timesteps = std::int64_t(1) << 40;  // iterations are driven here
  return cfg;
}

// PPO iterations (rollout + update) on 3-DoF Push; items = env steps.
template <class Ppo>
void iterate_push(benchmark::State& state, Ppo& ppo, const armxfer::PPOConfig& cfg) {
  armxfer::VecEnv<DstPush> env(cfg.num_envs);
  for (auto _ : state) benchmark::DoNotOptimize(ppo.iterate(env).approx_kl);
  state.SetItemsProcessed(state.iterations() * cfg.batch_size());
}

template <class Map>
void BM_FinetuneThroughput(benchmark::State& state) {
  armxfer::Rng rng(3);
  armxfer::GaussianPolicy<armxfer::Mlp<SrcPush::obs_dim, 64, 64, SrcPush::act_dim>> source;
  source.net = decltype(source.net)(rng);
  armxfer::PPOConfig cfg = one_thread_ppo();
  cfg.learning_rate = 1e-4;
  auto policy = armxfer::make_finetune_policy(source, finetune_mapping<Map>(), false, true);
  armxfer::PPO<decltype(policy), PushCritic> ppo(cfg, policy);
  iterate_push(state, ppo, cfg);
}

void BM_ScratchPushThroughput(benchmark::State& state) {
  const armxfer::PPOConfig cfg = one_thread_ppo();
  armxfer::PPO<armxfer::GaussianPolicy<armxfer::Mlp<DstPush::obs_dim, 64, 64, DstPush::act_dim>>, PushCritic> ppo(cfg);
  iterate_push(state, ppo, cfg);
}

// UNN PPO on 2-DoF Push as the study's source Push stage trains it: a fresh task module between
// a Reach UNN's encoder and decoder, both frozen; raw observations (the study's UNN stages run
// without the normaliser). Items = env steps.
void BM_UnnSourcePushThroughput(benchmark::State& state) {
  using Net = armxfer::StandardUnn<2, SrcPush::task_type::task_dim>;
  using Ppo = armxfer::PPO<armxfer::GaussianPolicy<Net>>;
  armxfer::PPOConfig cfg = one_thread_ppo();
  cfg.normalize_obs = false;
  auto policy = Ppo::fresh_policy(cfg);
  policy.net.freeze_encoder(true);
  policy.net.freeze_decoder(true);
  Ppo ppo(cfg, policy);
  armxfer::VecEnv<SrcPush> env(cfg.num_envs);
  for (auto _ : state) benchmark::DoNotOptimize(ppo.iterate(env).approx_kl);
  state.SetItemsProcessed(state.iterations() * cfg.batch_size());
}

}  // namespace

BENCHMARK_TEMPLATE(BM_InferenceLoop, Analytic)->Arg(1)->Arg(64)->Arg(1024);
BENCHMARK_TEMPLATE(BM_InferenceLoop, Learned)->Arg(1)->Arg(64)->Arg(1024);
BENCHMARK(BM_LearnedInferenceBatched)->Arg(1)->Arg(64)->Arg(1024);
BENCHMARK(BM_PolicyAct);
BENCHMARK_TEMPLATE(BM_TransferredAct, Learned);
BENCHMARK_TEMPLATE(BM_TransferredAct, Analytic);
BENCHMARK_TEMPLATE(BM_FinetuneThroughput, armxfer::NaiveMapping<Arm2, Arm3>)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_TEMPLATE(BM_FinetuneThroughput, Analytic)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_TEMPLATE(BM_FinetuneThroughput, Learned)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_TEMPLATE(BM_FinetuneThroughput, Kinematic)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ScratchPushThroughput)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_UnnSourcePushThroughput)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MappingEpoch)->Arg(2)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
