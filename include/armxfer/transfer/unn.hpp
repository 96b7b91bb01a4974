#pragma once
/// @file
/// @brief The Universal Notice Network baseline (Mounsif et al. 2019, "Universal Notice Network:
/// Transferable Knowledge Among Agents"): a modular policy network
/// `encoder_i -> shared task module -> decoder_i`, its transfer to another arm (copy the task
/// module, fresh robot-specific modules, task module frozen), and the latent-space alignment of
/// LS-UNN (Mounsif et al. 2020) on aligned trajectory pairs (`align_unn`).
///
/// ## The network (`UnnNet`)
/// An observation is the joint block `q / pi` (`Dof` entries) followed by the task block
/// (`TaskDim` entries: end effector, target, ball, ..., the same physical quantities for every
/// arm). With `phi` the latent activation (`Tanh` by default):
/// - **encoder** (robot-specific): `z = phi(E(q))`, `Dof -> L`;
/// - **task module** (shared, morphology-independent): `z' = phi(T([z, task]))`, `L + TaskDim -> L'`;
/// - **decoder** (robot-specific): `mu = D([z', q])`, `L' + Dof -> Dof` joint increments (the
///   action mean of a `GaussianPolicy`). The decoder sees the joints again because a redundant
///   arm's joint increments for one task-space intent depend on its configuration; a decoder whose
///   input is `L'` alone (`latent' only`) is also accepted, chosen by its `in_dim` at compile time
///   (`UnnNet::decoder_sees_joints`).
///
/// The three modules are `BasicMlp`s (any type with `BasicMlp`'s layer interface, `UnnModule`),
/// but their parameters live in ONE flat buffer owned by the `UnnNet`, `[encoder | task module |
/// decoder]` (`params()`, `grads()`, the layout PPO, Adam and checkpoints expect): each module's
/// `Dense` layers are views into it (rebound on every copy and move). The modules' own buffers
/// are not used, so the modules are not exposed; use the segment views (`encoder_params()`,
/// `task_module_params()`, `decoder_params()`) and `encode`.
///
/// `UnnNet` models `DifferentiableNet`, so `GaussianPolicy<UnnNet<...>>` is trained by the
/// unchanged `PPO<Policy, Critic>`.
///
/// ## Freezing
/// `freeze_task_module(true)` (also `freeze_encoder`, `freeze_decoder`): `backward` still
/// propagates the gradient THROUGH a frozen module (to the encoder and to the returned input
/// gradient) but sets the frozen module's parameter gradient to zero. With PPO this leaves the
/// frozen parameters bit-identical: PPO sums the workers' (zero) gradients, the global-norm clip
/// only scales them (zero stays zero), and `Adam` has no weight decay, so with `m = v = 0` its
/// update of a zero-gradient entry is `lr * 0 / (0 + eps) = 0`. The one way a frozen entry can
/// still move is an Adam state with nonzero moments for it (an optimiser that trained the module
/// before it was frozen): start a fresh optimiser (a new `PPO`) after freezing. Freezing is a flag
/// of the network object: it is copied with it (so PPO's per-chunk worker copies honour it) but
/// it is not part of `params()`, so it is not stored in checkpoints; set it again after loading.
///
/// ## Value function
/// A UNN is a policy architecture; the critic is PPO's default, a plain
/// `BasicMlp<Scalar, Tanh, obs_dim, 64, 64, 1>` on the full observation, and it is trained from
/// scratch on the target arm (a fresh `PPO(config, policy)` makes a fresh critic): a value
/// function is specific to the arm's dynamics and is not transferred.
///
/// ## Compile-time checks
/// A composition whose sizes disagree does not compile; the `static_assert`s sit in
/// `detail::SizesAgreeUnn...<Got, Expected>` class templates, so the diagnostic prints both sizes.
///
/// ## Parts
/// This header includes the whole baseline:
/// - transfer/unn/size_checks.hpp: the `detail::SizesAgreeUnn...` compile-time diagnostics;
/// - transfer/unn/network.hpp: `UnnModule`, `UnnNet`, `StandardUnn`, `UnnNetwork`;
/// - transfer/unn/transplant.hpp: `make_unn_target`, `compose_unn`, `make_unn_target_policy`;
/// - transfer/unn/align.hpp: `UnnAlignConfig`, `UnnAlignLosses`, `UnnAlignReport`,
///   `measure_unn_alignment`, `align_unn`.
#include <armxfer/transfer/unn/size_checks.hpp>
#include <armxfer/transfer/unn/network.hpp>
#include <armxfer/transfer/unn/transplant.hpp>
#include <armxfer/transfer/unn/align.hpp>
