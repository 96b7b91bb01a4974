#pragma once
/// @file
/// @brief The UNN's concepts: `UnnModule` (what a module of a `UnnNet` provides) and
/// `UnnNetwork` (what the UNN algorithms take).
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/rl/gaussian_policy.hpp>

#include <concepts>
#include <cstddef>

namespace armxfer {

/// @brief A module of a `UnnNet`: a `DifferentiableNet` with `BasicMlp`'s layer interface
/// (`num_layers`, `num_params`, `param_offset(i)`, `layer<I>()` with `rebind`, and
/// `init_orthogonal(rng, hidden_gain, output_gain)`), so that its layers can view the
/// `UnnNet`'s flat buffer. Every `BasicMlp` models it.
template <class M>
concept UnnModule = DifferentiableNet<M> && requires(M& m, Rng& rng, typename M::Scalar* p) {
  { M::num_layers } -> std::convertible_to<int>;
  { M::num_params } -> std::convertible_to<int>;
  { M::param_offset(std::size_t(0)) } -> std::convertible_to<Index>;
  m.template layer<0>().rebind(p, p);
  m.init_orthogonal(rng, typename M::Scalar(1), typename M::Scalar(1));
};

/// @brief Whether `N` is a `UnnNet` (has the encoder/task-module/decoder structure).
template <class N>
concept UnnNetwork = DifferentiableNet<N> && requires(N& n, const N& cn) {
  typename N::encoder_type;
  typename N::task_module_type;
  typename N::decoder_type;
  typename N::latent_activation;
  { N::dof } -> std::convertible_to<int>;
  { N::task_dim } -> std::convertible_to<int>;
  n.freeze_task_module(true);
  cn.task_module_params();
};

}  // namespace armxfer
