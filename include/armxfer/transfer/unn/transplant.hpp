#pragma once
/// @file
/// @brief Moving UNN modules between networks (see transfer/unn.hpp): `make_unn_target` (the
/// source's task module copied into a fresh target-arm network and frozen), `compose_unn` (one
/// network's encoder and decoder with another's task module, frozen) and
/// `make_unn_target_policy` (the target `GaussianPolicy`, with the source's normaliser statistics
/// for the task block). Parameters are copied bit for bit; the fresh modules are orthogonal from
/// seeded streams. Mismatched task blocks or latent sizes do not compile.
#include <armxfer/core/random.hpp>
#include <armxfer/rl/gaussian_policy.hpp>
#include <armxfer/transfer/unn/network.hpp>
#include <armxfer/transfer/unn/size_checks.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <numbers>
#include <type_traits>

namespace armxfer {

// ---- transfer between arms ------------------------------------------------------------------

/// @brief The target network of a UNN transfer: the task module copied from `source`, a fresh
/// encoder and decoder (orthogonal, from `seed`), and the task module frozen.
///
/// Both networks must share the task module's type, the task block and the latent activation
/// (checked at compile time, naming the sizes).
/// @tparam TargetNet the target arm's `UnnNet` type.
/// @param source the trained source network.
/// @param seed the seed of the fresh encoder and decoder (streams `derive_seed(seed, 21)` and `22`).
/// @param hidden_gain the gain of the fresh modules' hidden layers.
/// @param output_gain the gain of the decoder's last layer (0.01, PPO's policy-head gain, so the
///        untrained target starts with actions near 0).
template <UnnNetwork TargetNet, UnnNetwork SourceNet>
[[nodiscard]] TargetNet make_unn_target(const SourceNet& source, std::uint64_t seed,
                                        typename TargetNet::Scalar hidden_gain =
                                            std::numbers::sqrt2_v<typename TargetNet::Scalar>,
                                        typename TargetNet::Scalar output_gain = typename TargetNet::Scalar(0.01)) {
  static_assert(detail::SizesAgreeUnnTargetTaskDimVsSourceTaskDim<TargetNet::task_dim, SourceNet::task_dim>::value);
  static_assert(detail::SizesAgreeUnnTargetLatentVsSourceLatent<TargetNet::latent_dim, SourceNet::latent_dim>::value);
  static_assert(std::is_same_v<typename TargetNet::task_module_type, typename SourceNet::task_module_type>,
                "make_unn_target: the target and the source must have the same task module type");
  static_assert(std::is_same_v<typename TargetNet::latent_activation, typename SourceNet::latent_activation>,
                "make_unn_target: the target and the source must have the same latent activation");
  TargetNet t;
  Rng re(derive_seed(seed, 21)), rd(derive_seed(seed, 22));
  t.init_encoder(re, hidden_gain);
  t.init_decoder(rd, hidden_gain, output_gain);
  t.task_module_params() = source.task_module_params();
  t.freeze_task_module(true);
  return t;
}

/// @brief A UNN made of the encoder and decoder of `bases` and the task module of `task`, with
/// the task module frozen and the others not: e.g. the target arm's base modules, aligned on
/// Reach (`align_unn`), with the source's Push task module.
/// @param bases the network whose encoder and decoder are copied.
/// @param task the network whose task module is copied.
/// @return `UnnNet<bases' encoder, task's task module, bases' decoder, bases' dof, task's task_dim>`.
template <UnnNetwork BasesNet, UnnNetwork TaskNet>
[[nodiscard]] auto compose_unn(const BasesNet& bases, const TaskNet& task) {
  static_assert(std::is_same_v<typename BasesNet::latent_activation, typename TaskNet::latent_activation>,
                "compose_unn: both networks must have the same latent activation");
  UnnNet<typename BasesNet::encoder_type, typename TaskNet::task_module_type, typename BasesNet::decoder_type,
         BasesNet::dof, TaskNet::task_dim, typename BasesNet::latent_activation>
      out;
  out.encoder_params() = bases.encoder_params();
  out.decoder_params() = bases.decoder_params();
  out.task_module_params() = task.task_module_params();
  out.freeze_task_module(true);
  return out;
}

/// @brief The target policy of a UNN transfer: `make_unn_target<TargetNet>(source.net, seed)`
/// as the mean network, `log_std = init_log_std`, and the observation normaliser carried over
/// for the shared part.
///
/// When `source` normalises its input (`normalize_input`) and has seen data, the target's
/// normaliser gets the source's statistics for the task block (so the frozen task module sees
/// its inputs scaled as in training) and mean 0, variance 1 for the joint block, at the source's
/// count (PPO's updates then move the joint statistics towards the target arm's, slowly at a
/// large count). Without a normaliser on the source, the target normalises nothing either.
/// @param source the trained source policy.
/// @param seed the seed of the fresh encoder and decoder.
/// @param init_log_std the initial log standard deviation (PPO's default `init_log_std`).
template <UnnNetwork TargetNet, UnnNetwork SourceNet>
[[nodiscard]] GaussianPolicy<TargetNet> make_unn_target_policy(const GaussianPolicy<SourceNet>& source,
                                                               std::uint64_t seed, double init_log_std = -0.5) {
  GaussianPolicy<TargetNet> p;
  p.net = make_unn_target<TargetNet>(source.net, seed);
  p.log_std.setConstant(typename TargetNet::Scalar(init_log_std));
  p.normalize_input = source.normalize_input;
  if (source.normalize_input && source.normalizer.count() > 0) {
    constexpr int T = TargetNet::task_dim, Nd = TargetNet::dof;
    Eigen::Matrix<double, TargetNet::in_dim, 1> mean, m2;
    const double count = source.normalizer.count();
    mean.template head<Nd>().setZero();
    m2.template head<Nd>().setConstant(count);  // variance m2 / count = 1
    mean.template tail<T>() = source.normalizer.mean().template tail<T>();
    m2.template tail<T>() = source.normalizer.m2().template tail<T>();
    p.normalizer.set_moments(mean, m2, count);
  }
  return p;
}

}  // namespace armxfer
