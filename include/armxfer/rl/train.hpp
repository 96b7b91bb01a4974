#pragma once
/// @file
/// @brief `train_ppo`: the PPO training loop with periodic evaluation, CSV logs, checkpoints and
/// a progress line.
#include <armxfer/io/csv.hpp>
#include <armxfer/rl/checkpoint.hpp>
#include <armxfer/rl/evaluate.hpp>
#include <armxfer/rl/ppo.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

namespace armxfer {

/// Options of `train_ppo`.
struct TrainOptions {
  std::int64_t eval_every = 100'000;  ///< Evaluate every this many environment steps (and at the end).
  int eval_episodes = 200;            ///< Episodes per evaluation (deterministic policy).
  std::uint64_t eval_seed = 12345;    ///< Base seed of the evaluation episodes (same for every run).
  std::filesystem::path out_dir;      ///< If set: progress.csv, curve.csv and checkpoint.bin go here.
  bool progress = true;               ///< Print a progress line on stderr.
  double stop_at_success = 2.0;       ///< Stop early once an evaluation reaches this success rate (> 1: never).
};

/// One evaluation point of a learning curve.
struct CurvePoint {
  std::int64_t timesteps;  ///< Environment steps of training so far.
  double wall_seconds;     ///< Wall time of training so far (evaluation excluded).
  EvalStats eval;          ///< Evaluation at that point.
};

/// Column names of the per-iteration log (SB3's keys).
inline std::vector<std::string> progress_columns() {
  return {"time/iterations",     "time/total_timesteps", "time/fps",
          "rollout/ep_rew_mean", "rollout/ep_len_mean",  "rollout/success_rate",
          "train/approx_kl",     "train/clip_fraction",  "train/entropy_loss",
          "train/value_loss",    "train/policy_gradient_loss", "train/explained_variance",
          "train/std",           "train/learning_rate"};
}

/// Column names of the learning-curve CSV.
inline std::vector<std::string> curve_columns() {
  return {"timesteps", "wall_seconds", "eval/success_rate", "eval/mean_return", "eval/mean_final_distance",
          "eval/mean_length"};
}

/// Trains `ppo` on `env` to `ppo.config().total_timesteps`, evaluating on copies of `eval_env`.
/// Returns the learning curve. On a NaN the `NumericalError` propagates and the last checkpoint
/// written (at the previous evaluation) stays intact on disk.
template <class Policy, class Critic, class E>
std::vector<CurvePoint> train_ppo(PPO<Policy, Critic>& ppo, VecEnv<E>& env, const TrainOptions& opt,
                                  const std::function<void(const IterationLog&)>& on_iteration = {}) {
  require(opt.eval_every > 0, "train.eval_every", opt.eval_every, "must be > 0");
  require(opt.eval_episodes > 0, "train.eval_episodes", opt.eval_episodes, "must be > 0");
  const E eval_env(env.arm(), env.task());
  CsvWriter progress(progress_columns());
  CsvWriter curve(curve_columns());
  std::vector<CurvePoint> points;
  const auto start = std::chrono::steady_clock::now();
  double eval_time = 0;
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  auto evaluate_now = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    CurvePoint p{ppo.total_steps(), elapsed() - eval_time, evaluate(ppo.policy(), eval_env, opt.eval_episodes, opt.eval_seed)};
    curve.row(double(p.timesteps), p.wall_seconds, p.eval.success_rate, p.eval.mean_return, p.eval.mean_final_distance,
              p.eval.mean_length);
    points.push_back(p);
    if (!opt.out_dir.empty()) {
      curve.save(opt.out_dir / "curve.csv");
      progress.save(opt.out_dir / "progress.csv");
      save_checkpoint(opt.out_dir / "checkpoint.bin", ppo, env);
    }
    eval_time += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return p.eval.success_rate;
  };
  if (ppo.iteration() == 0) evaluate_now();
  std::int64_t next_eval = (ppo.total_steps() / opt.eval_every + 1) * opt.eval_every;
  const std::int64_t total = ppo.config().num_iterations() * ppo.config().batch_size();
  double last_success = points.empty() ? NAN : points.back().eval.success_rate;
  ppo.learn(env, [&](const IterationLog& l) {
    progress.row(double(l.iteration), double(l.total_timesteps), l.fps, l.ep_rew_mean, l.ep_len_mean, l.success_rate,
                 l.approx_kl, l.clip_fraction, l.entropy_loss, l.value_loss, l.policy_gradient_loss,
                 l.explained_variance, l.std, l.learning_rate);
    if (on_iteration) on_iteration(l);
    const bool last = l.total_timesteps >= total;
    if (l.total_timesteps >= next_eval || last) {
      last_success = evaluate_now();
      next_eval += opt.eval_every;
    }
    if (opt.progress) {
      const double t = elapsed() - eval_time, rate = double(l.total_timesteps) / std::max(t, 1e-9);
      std::fprintf(stderr, "\r[ppo] %9lld / %lld steps  %7.0f steps/s  eval success %5.3f  rollout success %5.3f  left %5.0f s ",
                   static_cast<long long>(l.total_timesteps), static_cast<long long>(total), rate, last_success,
                   l.success_rate, double(total - l.total_timesteps) / std::max(rate, 1.0));
      if (last) std::fprintf(stderr, "\n");
    }
    return last_success < opt.stop_at_success;
  });
  if (!opt.out_dir.empty()) progress.save(opt.out_dir / "progress.csv");
  return points;
}

}  // namespace armxfer
