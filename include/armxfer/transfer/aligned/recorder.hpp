#pragma once
/// @file
/// @brief Aligned trajectory recording (report IV.4): a source and a target arm run their policies
/// on the same episode seeds, step by step, and every step of both is stored side by side.
///
/// ## The recording rule
/// Episode k uses seed `VecEnv<E>::episode_seed(base_seed, k, 0)` for **both** arms (the seed
/// `evaluate` gives its episode k), so both see the same target and start with the end effector at
/// the same task-space point (for arms of the same reach; in units of the reach otherwise). Both
/// environments are stepped in lockstep. Sample t of an episode holds, for each arm, the
/// observation *before* step t, the action taken on it (clipped to [-1, 1], as the environment
/// applies it), and the end-effector position.
///
/// **When one arm finishes first, it is kept frozen at its final state**: its later samples repeat
/// its final observation and end effector with a zero action and its `*_done` flag set, while the
/// other arm keeps going. The episode ends when both have finished (success or step limit), with
/// one last sample holding both final observations (both flags set, zero actions). So every
/// episode has `max(src steps, dst steps) + 1` samples, and the samples where *both* arms were
/// still running are exactly those with `src_done == dst_done == 0` (a prefix of the episode).
#include <armxfer/core/concepts.hpp>
#include <armxfer/env/env.hpp>
#include <armxfer/env/vec_env.hpp>
#include <armxfer/kinematics/planar_arm.hpp>
#include <armxfer/transfer/aligned/dataset.hpp>

#include <cstdint>
#include <type_traits>

namespace armxfer {

/// Records aligned episodes of a source arm and a target arm on `Task<Reach>` (see this file's
/// description for the rule). Holds copies of both environments; the policies are passed to
/// each call (any `PolicyFor` the environment: a PPO `GaussianPolicy`, `ScriptedReach`, a
/// `Transferred` policy). A policy with a `reset()` member is reset at every episode start.
template <class SrcArm, class DstArm>
class AlignedRecorder {
  static_assert(std::is_same_v<typename SrcArm::scalar_type, typename DstArm::scalar_type>,
                "AlignedRecorder<SrcArm, DstArm>: both arms must use the same scalar type");

 public:
  using Scalar = typename SrcArm::scalar_type;        ///< Scalar type.
  using SrcEnv = Env<SrcArm, Task<Reach>>;            ///< Source environment.
  using DstEnv = Env<DstArm, Task<Reach>>;            ///< Target environment.
  using Dataset = AlignedDataset<SrcArm::dof, DstArm::dof, Scalar>;  ///< What is recorded.

  /// A recorder running copies of `src_env` and `dst_env` (arms and task parameters).
  AlignedRecorder(const SrcEnv& src_env, const DstEnv& dst_env) : src_(src_env), dst_(dst_env) {}

  /// The seed both arms get in episode `k` of a recording with `base_seed` (the one `evaluate`
  /// uses for its episode k).
  [[nodiscard]] static constexpr std::uint64_t episode_seed(std::uint64_t base_seed, Index k) noexcept {
    return VecEnv<SrcEnv>::episode_seed(base_seed, k, 0);
  }

  /// Records one episode with `seed` for both arms and returns it as a one-episode dataset.
  template <class SrcPolicy, class DstPolicy>
    requires PolicyFor<SrcPolicy, SrcEnv> && PolicyFor<DstPolicy, DstEnv>
  Dataset record_episode(SrcPolicy& src_policy, DstPolicy& dst_policy, std::uint64_t seed) {
    constexpr int N = SrcArm::dof, K = DstArm::dof;
    const Index cap = Index(std::max(src_.task().params.max_steps, dst_.task().params.max_steps)) + 1;
    Dataset d;
    d.resize(cap, 1);
    d.seeds[0] = seed;
    for (int j = 0; j < N; ++j) d.src_links[j] = src_.arm().length(j);
    for (int j = 0; j < K; ++j) d.dst_links[j] = dst_.arm().length(j);
    typename SrcEnv::Observation os = src_.reset(seed);
    typename DstEnv::Observation od = dst_.reset(seed);
    if constexpr (requires { src_policy.reset(); }) src_policy.reset();
    if constexpr (requires { dst_policy.reset(); }) dst_policy.reset();
    d.targets.col(0) = src_.target() / src_.arm().reach();
    const Scalar inv_rs = Scalar(1) / src_.arm().reach(), inv_rd = Scalar(1) / dst_.arm().reach();
    bool sdone = false, ddone = false, ssucc = false, dsucc = false;
    Index t = 0;
    for (;; ++t) {
      typename SrcEnv::Action as = SrcEnv::Action::Zero();
      typename DstEnv::Action ad = DstEnv::Action::Zero();
      if (!sdone) as = typename SrcEnv::Action(src_policy.act(os)).cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
      if (!ddone) ad = typename DstEnv::Action(dst_policy.act(od)).cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
      require(t < cap, "AlignedRecorder: steps", t, "exceed the step limits of both environments");
      d.src_obs.col(t) = os;
      d.src_act.col(t) = as;
      d.dst_obs.col(t) = od;
      d.dst_act.col(t) = ad;
      d.src_ee.col(t) = src_.end_effector() * inv_rs;
      d.dst_ee.col(t) = dst_.end_effector() * inv_rd;
      d.step[t] = static_cast<std::int32_t>(t);
      d.episode[t] = 0;
      d.src_done[t] = sdone;
      d.dst_done[t] = ddone;
      if (sdone && ddone) break;
      if (!sdone) {
        const auto r = src_.step(as);
        os = r.observation;
        sdone = r.terminated || r.truncated;
        ssucc = r.terminated;
      }
      if (!ddone) {
        const auto r = dst_.step(ad);
        od = r.observation;
        ddone = r.terminated || r.truncated;
        dsucc = r.terminated;
      }
    }
    const Index n = t + 1;
    d.src_obs.conservativeResize(Eigen::NoChange, n);
    d.src_act.conservativeResize(Eigen::NoChange, n);
    d.dst_obs.conservativeResize(Eigen::NoChange, n);
    d.dst_act.conservativeResize(Eigen::NoChange, n);
    d.src_ee.conservativeResize(Eigen::NoChange, n);
    d.dst_ee.conservativeResize(Eigen::NoChange, n);
    d.step.conservativeResize(n);
    d.episode.conservativeResize(n);
    d.src_done.conservativeResize(n);
    d.dst_done.conservativeResize(n);
    d.offsets = {0, static_cast<std::int64_t>(n)};
    d.src_steps[0] = src_.steps();
    d.dst_steps[0] = dst_.steps();
    d.src_success[0] = ssucc;
    d.dst_success[0] = dsucc;
    return d;
  }

  /// Records `episodes` episodes, episode k with seed `episode_seed(base_seed, k)`.
  template <class SrcPolicy, class DstPolicy>
    requires PolicyFor<SrcPolicy, SrcEnv> && PolicyFor<DstPolicy, DstEnv>
  Dataset record(SrcPolicy& src_policy, DstPolicy& dst_policy, int episodes, std::uint64_t base_seed) {
    require(episodes > 0, "record_aligned: episodes", episodes, "must be > 0");
    std::vector<Dataset> parts;
    parts.reserve(std::size_t(episodes));
    for (int k = 0; k < episodes; ++k) parts.push_back(record_episode(src_policy, dst_policy, episode_seed(base_seed, k)));
    return Dataset::concatenate(parts);
  }

  /// The source environment (its state is that of the last recorded step).
  [[nodiscard]] const SrcEnv& source_env() const noexcept { return src_; }
  /// The target environment (its state is that of the last recorded step).
  [[nodiscard]] const DstEnv& target_env() const noexcept { return dst_; }

 private:
  SrcEnv src_;
  DstEnv dst_;
};

/// Records `episodes` aligned episodes of `src_policy` on copies of `src_env` and `dst_policy` on
/// copies of `dst_env`, both with seed `AlignedRecorder::episode_seed(base_seed, k)` in episode k
/// (see this file's description for what is stored and the rule when one arm finishes first).
template <class SrcArm, class DstArm, class SrcPolicy, class DstPolicy>
  requires PolicyFor<SrcPolicy, Env<SrcArm, Task<Reach>>> && PolicyFor<DstPolicy, Env<DstArm, Task<Reach>>>
AlignedDataset<SrcArm::dof, DstArm::dof, typename SrcArm::scalar_type> record_aligned(
    SrcPolicy& src_policy, DstPolicy& dst_policy, const Env<SrcArm, Task<Reach>>& src_env,
    const Env<DstArm, Task<Reach>>& dst_env, int episodes, std::uint64_t base_seed) {
  AlignedRecorder<SrcArm, DstArm> rec(src_env, dst_env);
  return rec.record(src_policy, dst_policy, episodes, base_seed);
}

}  // namespace armxfer
