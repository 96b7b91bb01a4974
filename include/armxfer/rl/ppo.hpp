#pragma once
/// @file
/// @brief `PPO<Policy>`: proximal policy optimisation (Schulman et al. 2017) over a `VecEnv`.
///
/// The update reads as in CleanRL's `ppo_continuous_action.py`: collect `n_steps` x `num_envs`
/// transitions, compute GAE advantages, then for `epochs` passes over shuffled minibatches minimise
///   `L = L_clip + vf_coef * L_value - ent_coef * entropy`,
/// with the ratio `r = pi(a|s) / pi_old(a|s)` and the clipped surrogate
/// `L_clip = mean(max(-A r, -A clip(r, 1 - clip_coef, 1 + clip_coef)))`.
///
/// Determinism: every random draw comes from streams derived from `Config::seed` (one per
/// environment lane for the action noise, one for minibatch shuffling), and each minibatch
/// gradient is the ordered sum of `grad_chunks` fixed chunks, whichever thread computed them.
/// So a run gives the same numbers for any `threads`.
///
/// Parts: rl/ppo_config.hpp (`PPOConfig`), rl/ppo_loss.hpp (the loss of a minibatch chunk), and
/// rl/ppo.hxx (the out-of-class member definitions of `PPO`, included at the end of this header).
#include <armxfer/core/error.hpp>
#include <armxfer/core/parallel.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/env/vec_env.hpp>
#include <armxfer/nn/adam.hpp>
#include <armxfer/nn/mlp.hpp>
#include <armxfer/rl/gaussian_policy.hpp>
#include <armxfer/rl/ppo_config.hpp>
#include <armxfer/rl/ppo_loss.hpp>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <vector>

namespace armxfer {

/// What one PPO iteration measured (logged with SB3's key names).
struct IterationLog {
  std::int64_t iteration = 0;        ///< 1-based iteration.
  std::int64_t total_timesteps = 0;  ///< time/total_timesteps: environment steps so far.
  double fps = 0;                    ///< time/fps: environment steps per wall second, updates included.
  double ep_rew_mean = NAN;          ///< rollout/ep_rew_mean over the last 100 finished episodes.
  double ep_len_mean = NAN;          ///< rollout/ep_len_mean.
  double success_rate = NAN;         ///< rollout/success_rate.
  double approx_kl = 0;              ///< train/approx_kl (mean over minibatches of the last epoch).
  double clip_fraction = 0;          ///< train/clip_fraction.
  double entropy_loss = 0;           ///< train/entropy_loss (negative entropy).
  double value_loss = 0;             ///< train/value_loss.
  double policy_gradient_loss = 0;   ///< train/policy_gradient_loss.
  double explained_variance = 0;     ///< train/explained_variance.
  double std = 0;                    ///< train/std: mean action standard deviation.
  double learning_rate = 0;          ///< train/learning_rate.
};

/// PPO for a `GaussianPolicy<Net>` (`Policy`), with a value network `Critic` over the same
/// (normalised) observations. See the file comment for the algorithm.
template <class Policy, class Critic = BasicMlp<typename Policy::Scalar, Tanh, Policy::obs_dim, 64, 64, 1>>
class PPO {
 public:
  using Config = PPOConfig;                          ///< Hyperparameters.
  using policy_type = Policy;                        ///< The policy being trained.
  using critic_type = Critic;                        ///< The value network.
  using Net = typename Policy::net_type;             ///< The policy's mean network.
  using Scalar = typename Policy::Scalar;            ///< Scalar type.
  static constexpr int obs_dim = Policy::obs_dim;    ///< Observation size.
  static constexpr int act_dim = Policy::act_dim;    ///< Action size.
  static_assert(Critic::in_dim == obs_dim && Critic::out_dim == 1,
                "PPO<Policy, Critic>: the critic must map obs_dim observations to one value");
  /// Called after every iteration; return false to stop training.
  using Callback = std::function<bool(const IterationLog&)>;

  /// A fresh policy and critic, orthogonally initialised from `config.seed` (gain sqrt(2) hidden,
  /// 0.01 policy head, 1 value head).
  explicit PPO(const Config& config) : PPO(config, fresh_policy(config)) {}

  /// Trains the given initial policy (e.g. a transferred one); a fresh critic.
  PPO(const Config& config, Policy policy);

  /// A policy with orthogonal initialisation from `config.seed` and `config.init_log_std`.
  static Policy fresh_policy(const Config& config);

  /// Runs iterations on `env` (a `VecEnv`) until `config.total_timesteps` (or the callback says stop).
  /// `env` must have `num_envs` environments; it is reset with a seed derived from `config.seed`
  /// on the first iteration. Throws `NumericalError` naming the iteration on a NaN or infinity.
  template <class V>
  void learn(V& env, const Callback& on_iteration = {});

  /// One rollout of `n_steps` on every environment, then the PPO update. `V` is a `VecEnv` (or
  /// any batched environment with its interface: reset, step, observations, rewards, truncated,
  /// episode_done, final_observation, last_episode, size).
  template <class V>
  IterationLog iterate(V& env);

  /// The policy (with its normaliser).
  [[nodiscard]] const Policy& policy() const noexcept { return policy_; }
  /// The policy, mutable (e.g. to freeze parts of a composed network).
  [[nodiscard]] Policy& policy() noexcept { return policy_; }
  /// The value network.
  [[nodiscard]] const Critic& critic() const noexcept { return critic_; }
  /// The configuration.
  [[nodiscard]] const Config& config() const noexcept { return cfg_; }
  /// Iterations done.
  [[nodiscard]] std::int64_t iteration() const noexcept { return iteration_; }
  /// Environment steps done.
  [[nodiscard]] std::int64_t total_steps() const noexcept { return total_steps_; }
  /// True when `learn` would do nothing more.
  [[nodiscard]] bool finished() const noexcept { return iteration_ >= cfg_.num_iterations(); }

  /// Writes the whole training state (policy, normaliser, critic, optimisers, random streams,
  /// counters, recent episodes) for a bit-identical resume.
  template <class Writer>
  void save_state(Writer& w) const {
    w.write_matrix(policy_.net.params());
    w.write_matrix(policy_.log_std);
    w.write_matrix(policy_.normalizer.mean());
    w.write_matrix(policy_.normalizer.m2());
    w.write(policy_.normalizer.count());
    w.write(policy_.normalize_input);
    w.write_matrix(critic_.params());
    for (const auto* opt : {actor_opt_.get(), log_std_opt_.get(), critic_opt_.get()}) {
      w.write_matrix(opt->m());
      w.write_matrix(opt->v());
      w.write(std::int64_t(opt->t()));
    }
    for (const auto& r : lane_rng_) w.write_rng(r);
    w.write_rng(shuffle_rng_);
    w.write(iteration_);
    w.write(total_steps_);
    w.write(started_);
    w.write(std::uint64_t(episodes_.size()));
    for (const auto& e : episodes_) {
      w.write(e.ret);
      w.write(e.length);
      w.write(e.success);
    }
  }

  /// Restores the state written by `save_state` (same shapes and config).
  template <class Reader>
  void load_state(Reader& r) {
    read_into(r, policy_.net.params(), "policy parameters");
    read_into(r, policy_.log_std, "log_std");
    Eigen::Matrix<double, obs_dim, 1> mean, m2;
    r.read_matrix(mean, "normalizer mean");
    r.read_matrix(m2, "normalizer m2");
    const double count = r.template read<double>("normalizer count");
    policy_.normalizer.set_moments(mean, m2, count);
    policy_.normalize_input = r.template read<bool>("normalize flag");
    read_into(r, critic_.params(), "critic parameters");
    for (auto* opt : {actor_opt_.get(), log_std_opt_.get(), critic_opt_.get()}) {
      typename Adam<Scalar>::Buffer m, v;
      r.read_matrix(m, "adam m");
      r.read_matrix(v, "adam v");
      const auto t = r.template read<std::int64_t>("adam t");
      opt->set_state(m, v, t);
    }
    for (auto& rng : lane_rng_) r.read_rng(rng, "lane rng");
    r.read_rng(shuffle_rng_, "shuffle rng");
    iteration_ = r.template read<std::int64_t>("iteration");
    total_steps_ = r.template read<std::int64_t>("total steps");
    started_ = r.template read<bool>("started");
    const auto n = r.template read<std::uint64_t>("episode count");
    episodes_.clear();
    for (std::uint64_t i = 0; i < n; ++i) {
      Episode e;
      e.ret = r.template read<double>("episode return");
      e.length = r.template read<double>("episode length");
      e.success = r.template read<double>("episode success");
      episodes_.push_back(e);
    }
  }

 private:
  struct Episode {
    double ret, length, success;
  };
  /// Per-chunk copies of the networks (own workspaces and gradients).
  struct Worker {
    Net actor;
    Critic critic;
    Vector<Scalar, act_dim> log_std_grad;
    Eigen::Matrix<Scalar, act_dim, Eigen::Dynamic> d_mean;
    Eigen::Matrix<Scalar, 1, Eigen::Dynamic> d_value;
    PpoLossTerms terms;
  };

  AdamConfig<Scalar> adam_config() const {
    AdamConfig<Scalar> c;
    c.lr = Scalar(cfg_.learning_rate);
    return c;
  }

  template <class Reader, class Dst>
  static void read_into(Reader& r, Dst&& dst, const char* what) {
    Eigen::Matrix<Scalar, Eigen::Dynamic, 1> tmp;
    r.read_matrix(tmp, what);
    if (tmp.size() != dst.size())
      throw FormatError(concat("checkpoint: ", what, " has ", tmp.size(), " entries, expected ", dst.size()));
    dst = tmp;
  }

  void allocate();

  template <class V>
  void collect(V& env);

  void update(Scalar lr, IterationLog& log);

  Config cfg_;
  Policy policy_;
  Critic critic_;
  std::unique_ptr<Adam<Scalar>> actor_opt_, log_std_opt_, critic_opt_;
  std::vector<Rng> lane_rng_;
  Rng shuffle_rng_;
  std::int64_t iteration_ = 0, total_steps_ = 0;
  bool started_ = false;
  std::deque<Episode> episodes_;
  // Rollout storage, column i = t * num_envs + b.
  Eigen::Matrix<Scalar, obs_dim, Eigen::Dynamic> obs_;
  Eigen::Matrix<Scalar, act_dim, Eigen::Dynamic> act_;
  Eigen::Matrix<Scalar, 1, Eigen::Dynamic> logp_;
  Eigen::Matrix<Scalar, Eigen::Dynamic, 1> val_, rew_, adv_, ret_, last_val_;
  Eigen::Array<std::uint8_t, Eigen::Dynamic, 1> done_;
  Batch<Scalar, act_dim> env_actions_;
  Eigen::Matrix<Scalar, obs_dim, Eigen::Dynamic> obs_n_;
  // Minibatch storage.
  Eigen::Matrix<Scalar, obs_dim, Eigen::Dynamic> mb_obs_;
  Eigen::Matrix<Scalar, act_dim, Eigen::Dynamic> mb_act_;
  Eigen::Matrix<Scalar, 1, Eigen::Dynamic> mb_logp_, mb_adv_, mb_ret_, mb_val_;
  std::vector<Index> perm_;
  std::vector<Worker> workers_;
  std::unique_ptr<ThreadPool> pool_;
};

}  // namespace armxfer

#include <armxfer/rl/ppo.hxx>
