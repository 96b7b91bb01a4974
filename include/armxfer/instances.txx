#pragma once
/// \file
/// The explicit instantiations held by the compiled `armxfer::instances` library.
///
/// A translation unit that links `armxfer::instances` gets `ARMXFER_INSTANCES` defined, and
/// `<armxfer/armxfer.hpp>` then includes this file: its `extern template` declarations tell the
/// compiler not to instantiate these templates again, so the program compiles only its own code.
/// Without the library the same headers instantiate everything themselves (header-only mode), and
/// any other arm size, policy or network works in both modes.
///
/// Held, for every arm size in the library's list (`ARMXFER_INSTANCE_ARM`), on `Task<Reach>` and
/// `Task<Push>`, with the default policy `PolicyOf<N, Task>` (a `GaussianPolicy` over
/// `Mlp<obs, 64, 64, act>`) and the default critic: `PPO` (its training loop included),
/// `train_ppo` and `evaluate`. For every pair of arms in its list (`ARMXFER_INSTANCE_PAIR`): `Mapping`'s
/// initialisation, fitting and file format (the members a program calls; the rest are inline), `record_aligned` with scripted and with default Reach
/// policies on both arms, and `evaluate` of the default Push policy transferred through the
/// mapping. Only the members defined outside their class are kept out of the user's translation
/// unit; the small inline ones are compiled as usual.
#include <armxfer/instances_abi.hpp>
#include <armxfer/env/env.hpp>
#include <armxfer/env/scripted.hpp>
#include <armxfer/env/vec_env.hpp>
#include <armxfer/nn/mlp.hpp>
#include <armxfer/rl/evaluate.hpp>
#include <armxfer/rl/gaussian_policy.hpp>
#include <armxfer/rl/ppo.hpp>
#include <armxfer/rl/train.hpp>
#include <armxfer/transfer/aligned.hpp>
#include <armxfer/transfer/mapping.hpp>
#include <armxfer/transfer/transferred.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

namespace armxfer::instances {

/// The environment of an arm of `N` joints on `Task<T>`.
template <int N, class T>
using EnvOf = Env<PlanarArm<N>, Task<T>>;
/// The default policy of `EnvOf<N, T>`: a Gaussian over a 64-64 tanh MLP.
template <int N, class T>
using PolicyOf = GaussianPolicy<Mlp<EnvOf<N, T>::obs_dim, 64, 64, EnvOf<N, T>::act_dim>>;
/// PPO of the default policy and critic on `EnvOf<N, T>`.
template <int N, class T>
using PPOOf = PPO<PolicyOf<N, T>>;
/// The learned mapping from an arm of `N` joints to one of `M`.
template <int N, int M>
using MappingOf = Mapping<PlanarArm<N>, PlanarArm<M>>;

}  // namespace armxfer::instances

/// The instantiations of one arm size `N` on task tag `T`; `EXTERN` is `extern` or empty.
#define ARMXFER_INSTANCE_ARM_TASK(EXTERN, N, T)                                                                 \
  EXTERN template class PPO<instances::PolicyOf<N, T>>;                                                       \
  EXTERN template void instances::PPOOf<N, T>::learn(VecEnv<instances::EnvOf<N, T>>&,                          \
                                                     const instances::PPOOf<N, T>::Callback&);                 \
  EXTERN template IterationLog instances::PPOOf<N, T>::iterate(VecEnv<instances::EnvOf<N, T>>&);              \
  EXTERN template std::vector<CurvePoint> train_ppo(instances::PPOOf<N, T>&, VecEnv<instances::EnvOf<N, T>>&, \
                                                    const TrainOptions&,                                       \
                                                    const std::function<void(const IterationLog&)>&);          \
  EXTERN template EvalStats evaluate(const instances::PolicyOf<N, T>&, const instances::EnvOf<N, T>&, int,    \
                                     std::uint64_t);

/// The instantiations of one arm size `N`, both tasks.
#define ARMXFER_INSTANCE_ARM(EXTERN, N)    \
  ARMXFER_INSTANCE_ARM_TASK(EXTERN, N, Reach) \
  ARMXFER_INSTANCE_ARM_TASK(EXTERN, N, Push)

/// The instantiations of the arm pair `N` -> `M`.
#define ARMXFER_INSTANCE_PAIR(EXTERN, N, M)                                                                      \
  EXTERN template void instances::MappingOf<N, M>::initialize(std::uint64_t);                                  \
  EXTERN template MappingReport instances::MappingOf<N, M>::fit(const instances::MappingOf<N, M>::Dataset&,     \
                                                                const IndexPairs&, const MappingConfig&);       \
  EXTERN template void instances::MappingOf<N, M>::save(const std::filesystem::path&) const;                    \
  EXTERN template instances::MappingOf<N, M> instances::MappingOf<N, M>::load(const std::filesystem::path&);    \
  EXTERN template AlignedDataset<N, M> record_aligned(ScriptedReach<PlanarArm<N>>&, ScriptedReach<PlanarArm<M>>&, \
                                                      const instances::EnvOf<N, Reach>&,                        \
                                                      const instances::EnvOf<M, Reach>&, int, std::uint64_t);   \
  EXTERN template AlignedDataset<N, M> record_aligned(instances::PolicyOf<N, Reach>&,                           \
                                                      instances::PolicyOf<M, Reach>&,                           \
                                                      const instances::EnvOf<N, Reach>&,                        \
                                                      const instances::EnvOf<M, Reach>&, int, std::uint64_t);   \
  EXTERN template EvalStats evaluate(                                                                          \
      const Transferred<instances::PolicyOf<N, Push>, instances::MappingOf<N, M>>&,                              \
      const instances::EnvOf<M, Push>&, int, std::uint64_t);

#ifdef ARMXFER_INSTANCES
// The lists the library was built with (ARMXFER_INSTANCE_ARMS and ARMXFER_INSTANCE_PAIRS in CMake),
// generated at configure time: `ARMXFER_INSTANCE_ARMS(X)` expands to `X(N)` for every arm and
// `ARMXFER_INSTANCE_PAIRS(X)` to `X(N, M)` for every pair.
#include <armxfer/instance_list.hpp>
namespace armxfer {
namespace instances::detail {
/// Every program that uses the instances references the library's alignment tag.
[[maybe_unused]] inline const int abi_check = ARMXFER_INSTANCES_ABI();
}  // namespace instances::detail
#define ARMXFER_EXTERN_ARM(N) ARMXFER_INSTANCE_ARM(extern, N)
#define ARMXFER_EXTERN_PAIR(N, M) ARMXFER_INSTANCE_PAIR(extern, N, M)
ARMXFER_INSTANCE_ARMS(ARMXFER_EXTERN_ARM)
ARMXFER_INSTANCE_PAIRS(ARMXFER_EXTERN_PAIR)
#undef ARMXFER_EXTERN_ARM
#undef ARMXFER_EXTERN_PAIR
}  // namespace armxfer
#endif
