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

/// An environment of the arm with `lengths` (`Dof` of them, from a `UnnStageJob`).
template <int Dof, class TaskT>
E<Dof, TaskT> env_of(const std::vector<float>& lengths) {
  std::array<float, Dof> l{};
  require(lengths.size() == std::size_t(Dof), "UnnStageJob: arm lengths", lengths.size(), concat("must be ", Dof));
  std::copy(lengths.begin(), lengths.end(), l.begin());
  return E<Dof, TaskT>(PlanarArm<Dof>(l));
}

/// The trained policy of a UNN PPO stage (`dir/checkpoint.bin`).
template <int Dof, class TaskT>
Policy<Dof, TaskT> load(const std::filesystem::path& file) {
  using T = Trainer<Dof, TaskT>;
  return load_checkpoint<Policy<Dof, TaskT>, typename T::critic_type, E<Dof, TaskT>>(file).ppo.policy();
}

/// A training run's final evaluation into the stage's eval.json; its curve too when `with_curve`.
template <class R>
void save_run(const UnnStageJob& job, const R& r, bool with_curve) {
  save_eval(job.dir / "eval.json", r.curve.back().eval);
  if (with_curve) save_curve(job.dir / "curve.csv", r.curve);
}

/// Options of a source stage: its checkpoint, curve and progress go to the stage folder.
inline TrainOptions keep_in(const UnnStageJob& job) {
  TrainOptions o = job.train;
  o.out_dir = job.dir;
  return o;
}

/// The transfer stage's files: the zero-shot evaluation of `p` on the target task, then PPO with
/// the task module frozen.
template <int Dof, class TaskT>
void zero_shot_and_train(const UnnStageJob& job, Policy<Dof, TaskT> p) {
  const auto env = env_of<Dof, TaskT>(job.target_lengths);
  save_eval(job.dir / "zeroshot.json", evaluate(p, env, job.train.eval_episodes, job.train.eval_seed));
  save_run(job, train_unn_target(env, std::move(p), job.ppo, job.train, true, job.on_iteration), true);
}

}  // namespace unn_detail

template <int N, int M>
void unn_source_reach_stage(const UnnStageJob& job) {
  using namespace unn_detail;
  save_run(job, train_unn_source<Net<N, Task<Reach>>>(env_of<N, Task<Reach>>(job.source_lengths), job.ppo, keep_in(job), job.on_iteration), false);
}

template <int N, int M>
void unn_source_push_stage(const UnnStageJob& job) {
  using namespace unn_detail;
  const auto reach = load<N, Task<Reach>>(job.reach_source / "checkpoint.bin");
  Policy<N, Task<Push>> p = Trainer<N, Task<Push>>::fresh_policy(job.ppo);
  p.net = compose_unn(reach.net, p.net);  // the Reach UNN's robot modules, the fresh Push task module
  p.net.freeze_encoder(true);
  p.net.freeze_decoder(true);
  save_run(job, train_unn_target(env_of<N, Task<Push>>(job.source_lengths), std::move(p), job.ppo, keep_in(job), false, job.on_iteration), false);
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
  const Trainer<M, Task<Reach>> holder(job.ppo, target);
  save_checkpoint(job.dir / "policy.bin", holder, VecEnv<E<M, Task<Reach>>>(job.ppo.num_envs, env_of<M, Task<Reach>>(job.target_lengths).arm()));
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
void unn_transfer_stage(const UnnStageJob& job, StudyTask task) {
  using namespace unn_detail;
  auto aligned = load<M, Task<Reach>>(job.aligned / "policy.bin");
  if (task == StudyTask::reach) return zero_shot_and_train<M, Task<Reach>>(job, std::move(aligned));
  const auto push = load<N, Task<Push>>(job.push_source / "checkpoint.bin");
  Policy<M, Task<Push>> p;
  p.net = compose_unn(aligned.net, push.net);  // the source's Push task module (train_unn_target freezes it)
  p.log_std.setConstant(push.log_std.mean());
  p.normalize_input = false;
  zero_shot_and_train<M, Task<Push>>(job, std::move(p));
}

}  // namespace armxfer::study
