// Forward and backward throughput of the default policy-sized network, Mlp<4, 64, 64, 2> (float),
// over batches of 1 to 4096 samples. FLOPs: 2 * In * Out per layer per sample for the forward
// pass; 4 * In * Out for the backward pass (dW and dX, each a product of the same size).

// GCC 12.1/12.2 false positive (bug 105593, fixed in 12.3) inside its own AVX-512 intrinsics
// headers ("'__Y' may be used uninitialized"), reported wherever Eigen's packets are inlined.
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12 && __GNUC_MINOR__ < 3
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <armxfer/nn/adam.hpp>
#include <armxfer/nn/mlp.hpp>
#include <benchmark/benchmark.h>

namespace {

using Net = armxfer::Mlp<4, 64, 64, 2>;
constexpr double forward_flops_per_sample = 2.0 * (4 * 64 + 64 * 64 + 64 * 2);

void set_counters(benchmark::State& state, double flops_per_sample) {
  const auto samples = static_cast<double>(state.iterations()) * static_cast<double>(state.range(0));
  state.SetItemsProcessed(static_cast<std::int64_t>(samples));
  state.counters["GFLOPS"] = benchmark::Counter(samples * flops_per_sample * 1e-9, benchmark::Counter::kIsRate);
}

void BM_MlpForward(benchmark::State& state) {
  const armxfer::Index batch = state.range(0);
  armxfer::Rng rng(1);
  Net net(rng);
  const Eigen::MatrixXf x = Eigen::MatrixXf::Random(Net::in_dim, batch);
  net.forward(x);
  for (auto _ : state) {
    const auto& y = net.forward(x);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, forward_flops_per_sample);
}

void BM_MlpBackward(benchmark::State& state) {
  const armxfer::Index batch = state.range(0);
  armxfer::Rng rng(2);
  Net net(rng);
  const Eigen::MatrixXf x = Eigen::MatrixXf::Random(Net::in_dim, batch);
  const Eigen::MatrixXf d = Eigen::MatrixXf::Random(Net::out_dim, batch);
  net.forward(x);
  for (auto _ : state) {
    const auto& dx = net.backward(d);
    benchmark::DoNotOptimize(dx.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, 2.0 * forward_flops_per_sample);
}

void BM_MlpForwardSingle(benchmark::State& state) {
  armxfer::Rng rng(3);
  Net net(rng);
  Net::Input x = Net::Input::Random();
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    Net::Output y = net.forward(x);
    benchmark::DoNotOptimize(y.data());
  }
  set_counters(state, forward_flops_per_sample);
}

void BM_AdamStep(benchmark::State& state) {
  Net net;
  net.grads().setConstant(1e-3f);
  armxfer::Adam<float> adam(Net::num_params);
  for (auto _ : state) {
    adam.step(net.params(), net.grads());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * Net::num_params);
}

}  // namespace

BENCHMARK(BM_MlpForward)->Arg(1)->Arg(64)->Arg(1024)->Arg(4096);
BENCHMARK(BM_MlpBackward)->Arg(1)->Arg(64)->Arg(1024)->Arg(4096);
BENCHMARK(BM_MlpForwardSingle)->Arg(1);
BENCHMARK(BM_AdamStep)->Arg(Net::num_params);

BENCHMARK_MAIN();
