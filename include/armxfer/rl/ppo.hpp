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
#include <armxfer/core/error.hpp>
#include <armxfer/core/parallel.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/env/vec_env.hpp>
#include <armxfer/nn/adam.hpp>
#include <armxfer/nn/mlp.hpp>
#include <armxfer/rl/gae.hpp>
#include <armxfer/rl/gaussian_policy.hpp>

#include <boost/hana/adapt_struct.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <vector>

namespace armxfer {

/// Every PPO hyperparameter, with documented defaults (they solve 2- and 3-DoF Reach and Push).
struct PPOConfig {
  std::int64_t total_timesteps = 2'000'000;  ///< Environment steps of the whole run.
  int num_envs = 64;              ///< Environments stepped together (VecEnv batch).
  int n_steps = 256;              ///< Steps per environment per rollout (batch 64 x 256 = 16384).
  int epochs = 6;                 ///< Passes over each rollout (6: as reliable as 8 on Reach and Push at 3/4 of the update's cost; README, "PPO").
  int minibatch_size = 512;       ///< Transitions per gradient step; must divide num_envs * n_steps.
  double learning_rate = 1e-3;    ///< Adam step size at the start.
  bool anneal_lr = true;          ///< Linear decay of the learning rate to 0 over the run.
  double gamma = 0.99;            ///< Discount factor (0.99: going the long way round a joint limit pays off; at 0.98 staying stuck is worth more).
  double gae_lambda = 0.95;       ///< GAE lambda.
  double clip_coef = 0.2;         ///< Surrogate clipping range epsilon.
  bool clip_vloss = false;        ///< Clip the value loss around the old values (by clip_coef).
  double ent_coef = 0.01;         ///< Entropy bonus weight (0.01: the std stays near 0.35 instead of collapsing to 0.07; 2-DoF Reach 97-98% -> 98-99% and 2-DoF Push 93-94% -> 95.5-96% on seeds 1-3; 0.02 costs Push; README, "The entropy bonus").
  double vf_coef = 0.5;           ///< Value loss weight.
  double max_grad_norm = 0.5;     ///< Gradient-norm clip, applied to the policy and to the critic separately.
  double target_kl = 0.0;         ///< Stop the epochs early when approx KL exceeds this (<= 0: off).
  bool norm_adv = true;           ///< Normalise advantages per minibatch.
  bool normalize_obs = true;      ///< Running observation normalisation (saved with the policy).
  double init_log_std = -0.5;     ///< Initial log standard deviation of the Gaussian.
  int critic_warmup_iterations = 0;  ///< First iterations in which only the critic learns (the policy and its log-std stay fixed): for fine-tuning a given policy under a fresh critic, whose first advantages are noise.
  int threads = 2;                ///< Threads (never changes results).
  int grad_chunks = 2;            ///< Fixed split of each minibatch (changes results; keep fixed).
  std::uint64_t seed = 1;         ///< Seed of everything random in the run.

  /// Transitions per rollout.
  [[nodiscard]] std::int64_t batch_size() const noexcept { return std::int64_t(num_envs) * n_steps; }
  /// Number of rollout/update iterations of the run.
  [[nodiscard]] std::int64_t num_iterations() const noexcept {
    return std::max<std::int64_t>(1, total_timesteps / batch_size());
  }

  /// Throws `std::invalid_argument` naming the first bad field and its value.
  void validate() const {
    require(total_timesteps > 0, "ppo.total_timesteps", total_timesteps, "must be > 0");
    require(num_envs > 0, "ppo.num_envs", num_envs, "must be > 0");
    require(n_steps > 0, "ppo.n_steps", n_steps, "must be > 0");
    require(epochs > 0, "ppo.epochs", epochs, "must be > 0");
    require(minibatch_size > 0 && batch_size() % minibatch_size == 0, "ppo.minibatch_size", minibatch_size,
            concat("must be > 0 and divide num_envs * n_steps = ", batch_size()));
    require_positive("ppo.learning_rate", learning_rate);
    require(std::isfinite(gamma) && gamma >= 0 && gamma <= 1, "ppo.gamma", gamma, "must be in [0, 1]");
    require(std::isfinite(gae_lambda) && gae_lambda >= 0 && gae_lambda <= 1, "ppo.gae_lambda", gae_lambda,
            "must be in [0, 1]");
    require_positive("ppo.clip_coef", clip_coef);
    require_non_negative("ppo.ent_coef", ent_coef);
    require_non_negative("ppo.vf_coef", vf_coef);
    require_positive("ppo.max_grad_norm", max_grad_norm);
    require(std::isfinite(target_kl), "ppo.target_kl", target_kl, "must be finite (<= 0 disables)");
    require(std::isfinite(init_log_std) && init_log_std > -10 && init_log_std < 3, "ppo.init_log_std", init_log_std,
            "must be in (-10, 3)");
    require(critic_warmup_iterations >= 0, "ppo.critic_warmup_iterations", critic_warmup_iterations, "must be >= 0");
    require(threads >= 1 && threads <= 256, "ppo.threads", threads, "must be in [1, 256]");
    require(grad_chunks >= 1 && minibatch_size % grad_chunks == 0, "ppo.grad_chunks", grad_chunks,
            concat("must be >= 1 and divide ppo.minibatch_size = ", minibatch_size));
  }
};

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

/// Sums of the loss terms over a chunk (divide by the minibatch size for means).
struct PpoLossTerms {
  double policy_loss = 0;  ///< Sum of clipped-surrogate terms.
  double value_loss = 0;   ///< Sum of 0.5 (V - R)^2 terms (clipped if configured).
  double approx_kl = 0;    ///< Sum of (r - 1) - log r.
  double clipped = 0;      ///< Count of |r - 1| > clip_coef.
};

/// The PPO loss of one chunk of a minibatch and its gradient, accumulated into the networks'
/// `grads()` and `log_std_grad`. Every term is divided by `minibatch` (the full minibatch size),
/// so chunk gradients add up to the minibatch gradient. The entropy term is state-independent and
/// is added by the caller (`ppo_entropy_loss`).
template <class Net, class Critic, class DObs, class DAct>
PpoLossTerms ppo_chunk_loss(Net& actor, const Vector<typename Net::Scalar, Net::out_dim>& log_std,
                            Vector<typename Net::Scalar, Net::out_dim>& log_std_grad, Critic& critic,
                            const Eigen::MatrixBase<DObs>& obs, const Eigen::MatrixBase<DAct>& actions,
                            const Eigen::Ref<const Eigen::Matrix<typename Net::Scalar, 1, Eigen::Dynamic>>& logp_old,
                            const Eigen::Ref<const Eigen::Matrix<typename Net::Scalar, 1, Eigen::Dynamic>>& adv,
                            const Eigen::Ref<const Eigen::Matrix<typename Net::Scalar, 1, Eigen::Dynamic>>& ret,
                            const Eigen::Ref<const Eigen::Matrix<typename Net::Scalar, 1, Eigen::Dynamic>>& value_old,
                            const PPOConfig& cfg, Index minibatch,
                            Eigen::Matrix<typename Net::Scalar, Net::out_dim, Eigen::Dynamic>& d_mean,
                            Eigen::Matrix<typename Net::Scalar, 1, Eigen::Dynamic>& d_value) {
  using S = typename Net::Scalar;
  constexpr int A = Net::out_dim;
  const Index m = obs.cols();
  const S inv_m = S(1) / S(minibatch), eps = S(cfg.clip_coef), vf = S(cfg.vf_coef);
  const S half_log_2pi = S(0.9189385332046727418);
  const auto& mu = actor.forward(obs);
  const auto& v = critic.forward(obs);
  const Vector<S, A> inv_std = (-log_std).array().exp().matrix();
  const S log_std_sum = log_std.sum();
  d_mean.resize(A, m);
  d_value.resize(1, m);
  PpoLossTerms terms;
  for (Index i = 0; i < m; ++i) {
    const Vector<S, A> z = ((actions.col(i) - mu.col(i)).array() * inv_std.array()).matrix();  // (a - mu) / std
    const S logp = -(S(0.5) * z.squaredNorm() + log_std_sum + S(A) * half_log_2pi);
    const S logratio = logp - logp_old[i];
    const S ratio = std::exp(logratio);
    const S pg1 = -adv[i] * ratio;
    const S pg2 = -adv[i] * std::clamp(ratio, S(1) - eps, S(1) + eps);
    terms.policy_loss += std::max(pg1, pg2);
    terms.approx_kl += (ratio - 1) - logratio;
    terms.clipped += std::abs(ratio - 1) > eps;
    // dL/dlogp: the unclipped branch is active when it is the max (ties: inside the clip range).
    const S g = pg1 >= pg2 ? -adv[i] * ratio * inv_m : S(0);
    d_mean.col(i) = g * (z.array() * inv_std.array()).matrix();      // dlogp/dmu = (a - mu) / std^2
    log_std_grad += g * (z.array().square() - S(1)).matrix();         // dlogp/dlog_std = z^2 - 1
    const S err = v(0, i) - ret[i];
    if (cfg.clip_vloss) {
      const S dv = v(0, i) - value_old[i];
      const S vc = value_old[i] + std::clamp(dv, -eps, eps);
      const S errc = vc - ret[i];
      if (err * err >= errc * errc) {
        terms.value_loss += S(0.5) * err * err;
        d_value(0, i) = vf * err * inv_m;
      } else {
        terms.value_loss += S(0.5) * errc * errc;
        d_value(0, i) = std::abs(dv) < eps ? vf * errc * inv_m : S(0);
      }
    } else {
      terms.value_loss += S(0.5) * err * err;
      d_value(0, i) = vf * err * inv_m;
    }
  }
  backward_params(actor, d_mean);
  backward_params(critic, d_value);
  return terms;
}

/// The entropy term of the PPO loss, `-ent_coef * H(log_std)` (`H`: the Gaussian's entropy, the
/// same for every state), returned in double; its gradient, `-ent_coef` per entry
/// (`dH/dlog_std_j = 1`), is added to `log_std_grad`.
template <class Scalar, int A>
double ppo_entropy_loss(const Vector<Scalar, A>& log_std, Vector<Scalar, A>& log_std_grad, double ent_coef) {
  log_std_grad.array() -= Scalar(ent_coef);
  return -ent_coef * double(gaussian_entropy<Scalar, A>(log_std));
}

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

BOOST_HANA_ADAPT_STRUCT(armxfer::PPOConfig, total_timesteps, num_envs, n_steps, epochs, minibatch_size, learning_rate,
                        anneal_lr, gamma, gae_lambda, clip_coef, clip_vloss, ent_coef, vf_coef, max_grad_norm,
                        target_kl, norm_adv, normalize_obs, init_log_std, critic_warmup_iterations, threads,
                        grad_chunks, seed);
