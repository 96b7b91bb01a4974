#pragma once
/// @file
/// @brief `train_unn_source` and `train_unn_target`: PPO training of UNN policies (see
/// transfer/unn.hpp) through `train_ppo`, for the study.
///
/// Typical use, 2-DoF source to 3-DoF target on a task `T`:
/// @code
/// using Src = StandardUnn<2, T::task_dim>;
/// using Dst = StandardUnn<3, T::task_dim>;
/// auto src = train_unn_source<Src>(Env<PlanarArm<2>, T>{}, cfg, opt);
/// auto init = make_unn_target_policy<Dst>(src.policy, seed);   // task module copied and frozen
/// // optional (Reach UNNs): align_unn(init, src.policy, dataset, align_by_time(dataset), {});
/// auto dst = train_unn_target(Env<PlanarArm<3>, T>{}, init, cfg, opt);
/// @endcode
#include <armxfer/core/concepts.hpp>
#include <armxfer/env/vec_env.hpp>
#include <armxfer/rl/gaussian_policy.hpp>
#include <armxfer/rl/ppo.hpp>
#include <armxfer/rl/train.hpp>
#include <armxfer/transfer/unn.hpp>

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

namespace armxfer {

/// @brief The outcome of `train_unn_source` or `train_unn_target`.
/// @tparam Policy the trained policy type (`GaussianPolicy<UnnNet<...>>`).
template <class Policy>
struct UnnTrainResult {
  Policy policy;                  ///< The trained policy (its normaliser and freeze flags included).
  std::vector<CurvePoint> curve;  ///< `train_ppo`'s learning curve (one point per evaluation).
  std::int64_t total_steps = 0;   ///< Environment steps trained.
};

/// @brief Trains a target-arm UNN policy with PPO, its task module frozen (bit-identical
/// throughout): `PPO<GaussianPolicy<Net>>(cfg', initial)` with a fresh critic on
/// `VecEnv<E>(cfg.num_envs, env.arm(), env.task())`, through `train_ppo`.
///
/// `cfg'` is `cfg` with `normalize_obs = initial.normalize_input`: a policy whose task module was
/// trained on normalised task features keeps normalising (PPO would otherwise switch the
/// normaliser off), and one trained on raw features is not given a normaliser. (With the
/// normaliser on, PPO keeps updating its statistics, the task block's included.) Other freeze
/// flags of `initial` (encoder, decoder) are kept.
/// @param env the target environment (its arm and task parameters are used).
/// @param initial the initial target policy, e.g. `make_unn_target_policy<Net>(source, seed)`,
///        possibly aligned by `align_unn`.
/// @param cfg PPO's configuration.
/// @param opt `train_ppo`'s options (evaluations, CSV logs, checkpoints in `opt.out_dir` if set).
/// @param freeze_task_module whether to freeze the task module (the UNN baseline: true).
/// @param on_iteration `train_ppo`'s per-iteration callback (e.g. progress).
template <UnnNetwork Net, class E>
[[nodiscard]] UnnTrainResult<GaussianPolicy<Net>> train_unn_target(
    const E& env, GaussianPolicy<Net> initial, const PPOConfig& cfg, const TrainOptions& opt = {},
    bool freeze_task_module = true, const std::function<void(const IterationLog&)>& on_iteration = {}) {
  static_assert(check_policy_for<GaussianPolicy<Net>, E>());
  PPOConfig c = cfg;
  c.normalize_obs = initial.normalize_input;
  initial.net.freeze_task_module(freeze_task_module);
  PPO<GaussianPolicy<Net>> ppo(c, std::move(initial));
  VecEnv<E> venv(c.num_envs, env.arm(), env.task());
  UnnTrainResult<GaussianPolicy<Net>> out;
  out.curve = train_ppo(ppo, venv, opt, on_iteration);
  out.policy = ppo.policy();
  out.total_steps = ppo.total_steps();
  return out;
}

/// @brief Trains a UNN policy from scratch on the source arm with PPO: `train_unn_target` from
/// PPO's fresh policy for `cfg` (orthogonal from `cfg.seed`; with `cfg.normalize_obs` it learns a
/// normaliser, whose task-block statistics `make_unn_target_policy` carries over), nothing frozen.
/// The same numbers as `PPO<GaussianPolicy<Net>>(cfg)` trained by `train_ppo`.
/// @tparam Net the UNN type, e.g. `StandardUnn<E::dof, E::task_type::task_dim>`.
/// @param env the environment (its arm and task parameters are used).
/// @param cfg PPO's configuration.
/// @param opt `train_ppo`'s options.
/// @param on_iteration `train_ppo`'s per-iteration callback.
template <UnnNetwork Net, class E>
[[nodiscard]] UnnTrainResult<GaussianPolicy<Net>> train_unn_source(
    const E& env, const PPOConfig& cfg, const TrainOptions& opt = {},
    const std::function<void(const IterationLog&)>& on_iteration = {}) {
  return train_unn_target(env, PPO<GaussianPolicy<Net>>::fresh_policy(cfg), cfg, opt, false, on_iteration);
}

}  // namespace armxfer
