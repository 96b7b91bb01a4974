#pragma once
// Definitions of the study's UNN stages (see study_unn.hpp); included only by the generated
// unn_N_M.cpp translation units, which instantiate them for one arm pair.
#include "study.hpp"
#include "study_unn.hpp"

#include <armxfer/rl/checkpoint.hpp>
#include <armxfer/transfer/unn_train.hpp>

namespace armxfer::study {

namespace unn_detail {

template <int Dof, class TaskT>
using Net = StandardUnn<Dof, TaskT::task_dim>;
template <int Dof, class TaskT>
using Policy = GaussianPolicy<Net<Dof, TaskT>>;
template <int Dof, class TaskT>
using Trainer = PPO<Policy<Dof, TaskT>>;
template <int Dof, class TaskT>
using E = Env<PlanarArm<Dof>, TaskT>;

/// PPO settings of every UNN stage: the job's, without the observation normaliser.
inline PPOConfig raw_obs(PPOConfig c) {
  c.normalize_obs = false;
  return c;
}

/// The trained policy of a UNN PPO stage (`dir/checkpoint.bin`).
template <int Dof, class TaskT>
Policy<Dof, TaskT> load(const std::filesystem::path& file) {
  using T = Trainer<Dof, TaskT>;
  return load_checkpoint<Policy<Dof, TaskT>, typename T::critic_type, E<Dof, TaskT>>(file).ppo.policy();
}

/// PPO from `initial` on the `Dof`-joint arm (frozen modules stay frozen); with `keep`, the
/// checkpoint, curve and progress go to the stage folder.
template <int Dof, class TaskT>
std::vector<CurvePoint> train(const UnnStageJob& job, Policy<Dof, TaskT> initial, bool keep) {
  const PPOConfig c = raw_obs(job.ppo);
  Trainer<Dof, TaskT> ppo(c, std::move(initial));
  VecEnv<E<Dof, TaskT>> env(c.num_envs);
  TrainOptions o = job.train;
  o.out_dir = keep ? job.dir : std::filesystem::path{};
  auto curve = train_ppo(ppo, env, o, job.on_iteration);
  save_eval(job.dir / "eval.json", curve.back().eval);
  return curve;
}

/// The transfer stage's files: the zero-shot evaluation of `p` on the target task, then PPO.
template <int Dof, class TaskT>
void zero_shot_and_train(const UnnStageJob& job, Policy<Dof, TaskT> p) {
  save_eval(job.dir / "zeroshot.json", evaluate(p, E<Dof, TaskT>(), job.train.eval_episodes, job.train.eval_seed));
  save_curve(job.dir / "curve.csv", train<Dof, TaskT>(job, std::move(p), false));
}

}  // namespace unn_detail

template <int N, int M>
void unn_source_reach_stage(const UnnStageJob& job) {
  using namespace unn_detail;
  (void)train<N, Task<Reach>>(job, Trainer<N, Task<Reach>>::fresh_policy(raw_obs(job.ppo)), true);
}

template <int N, int M>
void unn_source_push_stage(const UnnStageJob& job) {
  using namespace unn_detail;
  const auto reach = load<N, Task<Reach>>(job.reach_source / "checkpoint.bin");
  Policy<N, Task<Push>> p = Trainer<N, Task<Push>>::fresh_policy(raw_obs(job.ppo));
  p.net = compose_unn(reach.net, p.net);  // the Reach UNN's robot modules, the fresh Push task module
  p.net.freeze_encoder(true);
  p.net.freeze_decoder(true);
  p.net.freeze_task_module(false);
  (void)train<N, Task<Push>>(job, std::move(p), true);
}

template <int N, int M>
void unn_align_stage(const UnnStageJob& job) {
  using namespace unn_detail;
  const auto source = load<N, Task<Reach>>(job.reach_source / "checkpoint.bin");
  const AlignedDataset<N, M> d = load_dataset<N, M>(job.dataset);
  auto target = make_unn_target_policy<Net<M, Task<Reach>>>(source, job.seed);
  target.log_std.setConstant(source.log_std.mean());
  const UnnAlignReport rep = align_unn(target, source, d, align_by_time(d), job.align);
  // Kept as a PPO checkpoint (the one policy file format): its critic and optimiser are unused.
  const PPOConfig c = raw_obs(job.ppo);
  const Trainer<M, Task<Reach>> holder(c, target);
  save_checkpoint(job.dir / "policy.bin", holder, VecEnv<E<M, Task<Reach>>>(c.num_envs));
  auto losses = [](JsonWriter& w, const char* key, const UnnAlignLosses& l) {
    w.key(key).begin_object().field("pairs", double(l.pairs)).field("latent", l.latent).field("action", l.action)
        .field("total", l.total).end_object();
  };
  JsonWriter w(2);
  w.begin_object().field("train_pairs", double(rep.train_pairs)).field("validation_pairs", double(rep.validation_pairs))
      .field("steps", double(rep.steps));
  losses(w, "initial_validation", rep.initial_validation);
  losses(w, "validation", rep.validation);
  losses(w, "train", rep.train);
  w.end_object();
  w.save(job.dir / "align.json");
}

template <int N, int M>
void unn_transfer_stage(const UnnStageJob& job, int task) {
  using namespace unn_detail;
  auto aligned = load<M, Task<Reach>>(job.aligned / "policy.bin");
  aligned.net.freeze_task_module(true);  // freeze flags are not in checkpoints
  if (task == 0) return zero_shot_and_train<M, Task<Reach>>(job, std::move(aligned));
  const auto push = load<N, Task<Push>>(job.push_source / "checkpoint.bin");
  Policy<M, Task<Push>> p;
  p.net = compose_unn(aligned.net, push.net);  // the source's Push task module, frozen
  p.log_std.setConstant(push.log_std.mean());
  p.normalize_input = false;
  zero_shot_and_train<M, Task<Push>>(job, std::move(p));
}

}  // namespace armxfer::study
