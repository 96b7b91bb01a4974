// Fuzz target: Env::step and VecEnv::step on arbitrary actions (any float, NaN and infinities
// included), Reach and Push. A non-finite action must be refused; every accepted step must leave
// finite observations and rewards.
#include "fuzz_support.hpp"

#include <armxfer/env/env.hpp>
#include <armxfer/env/push.hpp>
#include <armxfer/env/reach.hpp>
#include <armxfer/env/vec_env.hpp>

#include <cstdlib>
#include <cstring>

namespace {

template <class E>
void run(const std::uint8_t* data, std::size_t size) {
  using namespace armxfer;
  constexpr int A = E::act_dim;
  const std::size_t floats = size / sizeof(float);
  if (floats < std::size_t(A)) return;
  std::uint64_t seed = 0;
  std::memcpy(&seed, data, std::min(size, sizeof seed));
  E env;
  env.reset(seed);
  VecEnv<E> vec(3);
  vec.reset(seed);
  typename VecEnv<E>::ActBatch batch(A, 3);
  for (std::size_t k = 0; k + A <= floats; k += A) {
    typename E::Action a;
    std::memcpy(a.data(), data + k * sizeof(float), A * sizeof(float));
    fuzz::expect_refusal_or_success([&] {
      const auto r = env.step(a);
      if (!r.observation.allFinite() || !std::isfinite(r.reward)) std::abort();
      if (r.terminated || r.truncated) env.reset(seed + k);
    });
    for (Index b = 0; b < 3; ++b) batch.col(b) = a * float(b + 1);
    fuzz::expect_refusal_or_success([&] {
      vec.step(batch);
      if (!vec.observations().allFinite() || !vec.rewards().allFinite()) std::abort();
    });
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace armxfer;
  run<Env<PlanarArm<3>, Task<Reach>>>(data, size);
  run<Env<PlanarArm<2>, Task<Push>>>(data, size);
  return 0;
}
