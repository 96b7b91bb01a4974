#pragma once
/// @file
/// @brief The out-of-class member definitions of `PPO<Policy, Critic>` (rl/ppo.hpp, which includes
/// this file at its end, so they are visible wherever the class is): the constructor,
/// `fresh_policy`, `learn`, `iterate`, and the private `allocate`, `collect` (the rollout) and
/// `update` (the epochs of minibatch steps). Including this file alone includes rl/ppo.hpp first.
#include <armxfer/rl/ppo.hpp>

#include <armxfer/core/error.hpp>
#include <armxfer/core/parallel.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/nn/adam.hpp>
#include <armxfer/rl/gae.hpp>
#include <armxfer/rl/gaussian_policy.hpp>
#include <armxfer/rl/ppo_loss.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <numbers>
#include <utility>

namespace armxfer {

// The heavy members, defined outside the class: an inline (in-class) member is instantiated even
// under an `extern template` declaration, and these ones <armxfer/instances.txx> keeps out.

template <class Policy, class Critic>
PPO<Policy, Critic>::PPO(const Config& config, Policy policy) : cfg_(config), policy_(std::move(policy)) {
  cfg_.validate();
  Rng rng(derive_seed(cfg_.seed, 7));
  if constexpr (requires { critic_.init_orthogonal(rng, Scalar(1), Scalar(1)); })
    critic_.init_orthogonal(rng, std::numbers::sqrt2_v<Scalar>, Scalar(1));
  if (!policy_.normalize_input || !cfg_.normalize_obs) policy_.normalize_input = cfg_.normalize_obs && policy_.normalize_input;
  actor_opt_ = std::make_unique<Adam<Scalar>>(policy_.net.params().size(), adam_config());
  log_std_opt_ = std::make_unique<Adam<Scalar>>(act_dim, adam_config());
  critic_opt_ = std::make_unique<Adam<Scalar>>(critic_.params().size(), adam_config());
  lane_rng_.resize(cfg_.num_envs);
  for (int b = 0; b < cfg_.num_envs; ++b) lane_rng_[b].reseed(derive_seed(cfg_.seed, 1000 + std::uint64_t(b)));
  shuffle_rng_.reseed(derive_seed(cfg_.seed, 3));
  allocate();
}

template <class Policy, class Critic>
Policy PPO<Policy, Critic>::fresh_policy(const Config& config) {
  Policy p;
  Rng rng(derive_seed(config.seed, 5));
  if constexpr (requires { p.net.init_orthogonal(rng, Scalar(1), Scalar(1)); })
    p.net.init_orthogonal(rng, std::numbers::sqrt2_v<Scalar>, Scalar(0.01));
  p.log_std.setConstant(Scalar(config.init_log_std));
  p.normalize_input = config.normalize_obs;
  return p;
}

template <class Policy, class Critic>
template <class V>
void PPO<Policy, Critic>::learn(V& env, const Callback& on_iteration) {
  while (iteration_ < cfg_.num_iterations()) {
    const IterationLog log = iterate(env);
    if (on_iteration && !on_iteration(log)) break;
  }
}

template <class Policy, class Critic>
template <class V>
IterationLog PPO<Policy, Critic>::iterate(V& env) {
  static_assert(V::obs_dim == obs_dim && V::act_dim == act_dim,
                "PPO::iterate: the environment's obs_dim/act_dim differ from the policy's");
  require(env.size() == cfg_.num_envs, "PPO::iterate: env.size()", env.size(),
          concat("must equal ppo.num_envs = ", cfg_.num_envs));
  const auto t0 = std::chrono::steady_clock::now();
  if (!started_) {
    env.reset(derive_seed(cfg_.seed, 2));
    started_ = true;
  }
  ++iteration_;
  IterationLog log;
  log.iteration = iteration_;
  const Scalar lr = cfg_.anneal_lr
                        ? Scalar(cfg_.learning_rate * (1.0 - double(iteration_ - 1) / double(cfg_.num_iterations())))
                        : Scalar(cfg_.learning_rate);
  log.learning_rate = lr;
  collect(env);
  update(lr, log);
  total_steps_ += cfg_.batch_size();
  log.total_timesteps = total_steps_;
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  log.fps = double(cfg_.batch_size()) / std::max(dt, 1e-9);
  if (!episodes_.empty()) {
    double r = 0, l = 0, s = 0;
    for (const auto& e : episodes_) {
      r += e.ret;
      l += e.length;
      s += e.success;
    }
    log.ep_rew_mean = r / double(episodes_.size());
    log.ep_len_mean = l / double(episodes_.size());
    log.success_rate = s / double(episodes_.size());
  }
  log.std = policy_.log_std.array().exp().mean();
  return log;
}

template <class Policy, class Critic>
void PPO<Policy, Critic>::allocate() {
  const Index n = cfg_.batch_size(), B = cfg_.num_envs;
  obs_.resize(obs_dim, n);
  act_.resize(act_dim, n);
  logp_.resize(1, n);
  val_.resize(n);
  rew_.resize(n);
  done_.resize(n);
  adv_.resize(n);
  ret_.resize(n);
  last_val_.resize(B);
  env_actions_.resize(act_dim, B);
  obs_n_.resize(obs_dim, B);
  const Index mb = cfg_.minibatch_size;
  mb_obs_.resize(obs_dim, mb);
  mb_act_.resize(act_dim, mb);
  mb_logp_.resize(1, mb);
  mb_adv_.resize(1, mb);
  mb_ret_.resize(1, mb);
  mb_val_.resize(1, mb);
  perm_.resize(std::size_t(n));
  // Copies of the networks (a composed network need not be default-constructible).
  workers_.assign(std::size_t(cfg_.grad_chunks), Worker{policy_.net, critic_, {}, {}, {}, {}});
  pool_ = std::make_unique<ThreadPool>(cfg_.threads);
}

template <class Policy, class Critic>
template <class V>
void PPO<Policy, Critic>::collect(V& env) {
  const Index B = cfg_.num_envs, T = cfg_.n_steps;
  const Scalar gamma = Scalar(cfg_.gamma);
  const Vector<Scalar, act_dim> std_dev = policy_.log_std.array().exp().matrix();
  const Scalar log_std_sum = policy_.log_std.sum(), half_log_2pi = Scalar(0.9189385332046727418);
  for (Index t = 0; t < T; ++t) {
    const auto& raw = env.observations();
    if (cfg_.normalize_obs && policy_.normalize_input) policy_.normalizer.update(raw);
    if (policy_.normalize_input) obs_n_ = policy_.normalizer.normalize(raw);
    else obs_n_ = raw;
    const auto& mean = policy_.net.forward(obs_n_);
    const auto& value = critic_.forward(obs_n_);
    obs_.middleCols(t * B, B) = obs_n_;
    val_.segment(t * B, B) = value.row(0).transpose();
    for (Index b = 0; b < B; ++b) {
      Scalar sq = 0;
      for (int j = 0; j < act_dim; ++j) {
        const Scalar z = lane_rng_[b].template normal<Scalar>();
        sq += z * z;
        const Scalar a = mean(j, b) + std_dev[j] * z;
        act_(j, t * B + b) = a;
        env_actions_(j, b) = a;
      }
      logp_(0, t * B + b) = -(Scalar(0.5) * sq + log_std_sum + Scalar(act_dim) * half_log_2pi);
    }
    if (!env_actions_.allFinite())
      throw NumericalError(concat("PPO: non-finite action in iteration ", iteration_, " (policy output diverged)"));
    env.step(env_actions_);
    for (Index b = 0; b < B; ++b) {
      Scalar r = env.rewards()[b];
      const bool d = env.episode_done(b);
      if (d && env.truncated()[b]) {
        const Vector<Scalar, obs_dim> fo = policy_.input(Vector<Scalar, obs_dim>(env.final_observation().col(b)));
        r += gamma * critic_.forward(fo)[0];
      }
      rew_[t * B + b] = r;
      done_[t * B + b] = d;
      if (d) {
        episodes_.push_back({double(env.last_episode().ret[b]), double(env.last_episode().length[b]),
                             double(env.last_episode().success[b])});
        if (episodes_.size() > 100) episodes_.pop_front();
      }
    }
  }
  const auto& raw = env.observations();
  if (policy_.normalize_input) obs_n_ = policy_.normalizer.normalize(raw);
  else obs_n_ = raw;
  last_val_ = critic_.forward(obs_n_).row(0).transpose();
  compute_gae<Scalar>(T, B, rew_, val_, done_, last_val_, gamma, Scalar(cfg_.gae_lambda), adv_, ret_);
}

template <class Policy, class Critic>
void PPO<Policy, Critic>::update(Scalar lr, IterationLog& log) {
  const Index n = cfg_.batch_size(), mb = cfg_.minibatch_size, chunks = cfg_.grad_chunks;
  const Index cs = mb / chunks;
  for (Index i = 0; i < n; ++i) perm_[std::size_t(i)] = i;
  for (auto& w : workers_) {
    w.actor = policy_.net;
    w.critic = critic_;
  }
  for (int epoch = 0; epoch < cfg_.epochs; ++epoch) {
    // Fisher-Yates shuffle from the run's own stream.
    for (Index i = n - 1; i > 0; --i) std::swap(perm_[std::size_t(i)], perm_[shuffle_rng_.below(std::uint64_t(i + 1))]);
    double kl_sum = 0, clip_sum = 0, pg_sum = 0, v_sum = 0;
    for (Index start = 0; start < n; start += mb) {
      for (Index k = 0; k < mb; ++k) {
        const Index i = perm_[std::size_t(start + k)];
        mb_obs_.col(k) = obs_.col(i);
        mb_act_.col(k) = act_.col(i);
        mb_logp_[k] = logp_[i];
        mb_adv_[k] = adv_[i];
        mb_ret_[k] = ret_[i];
        mb_val_[k] = val_[i];
      }
      if (cfg_.norm_adv) {
        const double mean = mb_adv_.template cast<double>().mean();
        const double var = (mb_adv_.template cast<double>().array() - mean).square().mean();
        mb_adv_ = ((mb_adv_.template cast<double>().array() - mean) / (std::sqrt(var) + 1e-8)).matrix().template cast<Scalar>();
      }
      pool_->run(int(chunks), [&](int c) {
        Worker& w = workers_[std::size_t(c)];
        w.actor.zero_grad();
        w.critic.zero_grad();
        w.log_std_grad.setZero();
        const Index c0 = c * cs;
        w.terms = ppo_chunk_loss(w.actor, policy_.log_std, w.log_std_grad, w.critic, mb_obs_.middleCols(c0, cs),
                                 mb_act_.middleCols(c0, cs), mb_logp_.middleCols(c0, cs), mb_adv_.middleCols(c0, cs),
                                 mb_ret_.middleCols(c0, cs), mb_val_.middleCols(c0, cs), cfg_, mb, w.d_mean,
                                 w.d_value);
      });
      // Ordered reduction of the chunk gradients.
      policy_.net.grads() = workers_[0].actor.grads();
      critic_.grads() = workers_[0].critic.grads();
      Vector<Scalar, act_dim> log_std_grad = workers_[0].log_std_grad;
      PpoLossTerms terms = workers_[0].terms;
      for (std::size_t c = 1; c < workers_.size(); ++c) {
        policy_.net.grads() += workers_[c].actor.grads();
        critic_.grads() += workers_[c].critic.grads();
        log_std_grad += workers_[c].log_std_grad;
        terms.policy_loss += workers_[c].terms.policy_loss;
        terms.value_loss += workers_[c].terms.value_loss;
        terms.approx_kl += workers_[c].terms.approx_kl;
        terms.clipped += workers_[c].terms.clipped;
      }
      const double loss = (terms.policy_loss + cfg_.vf_coef * terms.value_loss) / double(mb) +
                          ppo_entropy_loss(policy_.log_std, log_std_grad, cfg_.ent_coef);
      if (!std::isfinite(loss) || !policy_.net.grads().allFinite() || !critic_.grads().allFinite() ||
          !log_std_grad.allFinite())
        throw NumericalError(concat("PPO: non-finite loss or gradient in iteration ", iteration_, " (loss = ", loss, ")"));
      // Gradient-norm clipping, separately for the policy (net + log_std) and the critic: the
      // value loss is in return units and would otherwise dominate a joint norm and starve the
      // policy of gradient.
      const double policy_norm = std::sqrt(policy_.net.grads().template cast<double>().squaredNorm() +
                                           log_std_grad.template cast<double>().squaredNorm());
      if (policy_norm > cfg_.max_grad_norm) {
        const Scalar s = Scalar(cfg_.max_grad_norm / (policy_norm + 1e-6));
        policy_.net.grads() *= s;
        log_std_grad *= s;
      }
      clip_grad_norm(critic_.grads(), cfg_.max_grad_norm);
      if (iteration_ > cfg_.critic_warmup_iterations) {
        actor_opt_->step(policy_.net.params(), policy_.net.grads(), lr);
        log_std_opt_->step(policy_.log_std, log_std_grad, lr);
      }
      critic_opt_->step(critic_.params(), critic_.grads(), lr);
      if (!policy_.net.params().allFinite() || !critic_.params().allFinite() || !policy_.log_std.allFinite())
        throw NumericalError(concat("PPO: non-finite parameter after the update in iteration ", iteration_));
      for (auto& w : workers_) {
        w.actor.params() = policy_.net.params();
        w.critic.params() = critic_.params();
      }
      kl_sum += terms.approx_kl / double(mb);
      clip_sum += terms.clipped / double(mb);
      pg_sum += terms.policy_loss / double(mb);
      v_sum += terms.value_loss / double(mb);
    }
    const double nmb = double(n / mb);
    log.approx_kl = kl_sum / nmb;
    log.clip_fraction = clip_sum / nmb;
    log.policy_gradient_loss = pg_sum / nmb;
    log.value_loss = v_sum / nmb;
    if (cfg_.target_kl > 0 && log.approx_kl > cfg_.target_kl) break;
  }
  log.entropy_loss = -double(gaussian_entropy<Scalar, act_dim>(policy_.log_std));
  const double var_ret = (ret_.template cast<double>().array() - ret_.template cast<double>().mean()).square().mean();
  const Eigen::ArrayXd res = (ret_ - val_).template cast<double>().array();
  const double var_res = (res - res.mean()).square().mean();
  log.explained_variance = var_ret > 0 ? 1.0 - var_res / var_ret : NAN;
}

}  // namespace armxfer
