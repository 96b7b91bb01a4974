#pragma once
/// @file
/// @brief `VecEnv<E>`: B environments stepped together, one column each, auto-reset.
#include <armxfer/core/random.hpp>
#include <armxfer/env/env.hpp>

#include <cstdint>

namespace armxfer {

/// B copies of environment type `E` (an `Env<Arm, TaskT>`), stepped in one batched pass.
///
/// State is column-wise (column b is environment b) with contiguous rows, so a step is one
/// vectorizable loop over environments; `step` never allocates. When an episode ends the
/// environment is reset at once with the next seed of its own stream,
/// `episode_seed(base_seed, b, k)` for its k-th episode, so results depend on the base seed only.
/// After `step`, `episode_done(b)` tells which environments finished; for those,
/// `final_observation()` holds the last observation of the finished episode (for bootstrapping on
/// truncation) and `last_episode()` its statistics, while `observations()` already holds the
/// first observation of the next episode.
template <class E>
class VecEnv {
 public:
  using env_type = E;                                   ///< The single environment type.
  using Arm = typename E::arm_type;                     ///< The arm.
  using TaskT = typename E::task_type;                  ///< The task.
  using Scalar = typename E::Scalar;                    ///< Scalar type.
  static constexpr int obs_dim = E::obs_dim;            ///< Observation size.
  static constexpr int act_dim = E::act_dim;            ///< Action size.
  using ObsBatch = Batch<Scalar, obs_dim>;              ///< obs_dim x B observations.
  using ActBatch = Batch<Scalar, act_dim>;              ///< act_dim x B actions.

  /// Statistics of the last finished episode of each environment (valid where `episode_done`).
  struct EpisodeStats {
    BatchScalar<Scalar> ret;             ///< Undiscounted return.
    Eigen::Array<std::int32_t, 1, Eigen::Dynamic> length;  ///< Steps.
    BatchScalar<Scalar> final_distance;  ///< Task distance at the last step (reaches).
    Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> success;  ///< 1 if it ended in success.
  };

  /// `batch` environments of `arm` on `task`.
  VecEnv(Index batch, Arm arm = Arm::uniform(), TaskT task = TaskT{}) : arm_(arm), task_(task) {
    require(batch > 0, "VecEnv: batch", batch, "must be > 0");
    task_.params.validate();
    state_.resize(batch);
    out_.resize(batch);
    final_obs_.setZero(obs_dim, batch);
    running_return_.setZero(batch);
    episode_index_.setZero(batch);
    done_.setZero(batch);
    last_.ret.setZero(batch);
    last_.length.setZero(batch);
    last_.final_distance.setZero(batch);
    last_.success.setZero(batch);
  }

  /// The seed of episode `k` of environment `b` under `base_seed`.
  static constexpr std::uint64_t episode_seed(std::uint64_t base_seed, Index b, std::uint64_t k) noexcept {
    return derive_seed(derive_seed(base_seed, static_cast<std::uint64_t>(b)), k);
  }

  /// Resets every environment to its first episode under `base_seed`.
  const ObsBatch& reset(std::uint64_t base_seed) {
    base_seed_ = base_seed;
    for (Index b = 0; b < size(); ++b) {
      episode_index_[b] = 0;
      task_.reset(arm_, state_, out_, b, episode_seed(base_seed_, b, 0));
    }
    running_return_.setZero();
    done_.setZero();
    return out_.observation;
  }

  /// Steps every environment with `actions` (act_dim x B, clipped to [-1, 1]).
  void step(const ActBatch& actions) {
    check_actions(actions);
    step_range(actions, 0, size());
  }

  /// Steps environments `[lo, hi)` only (for splitting a batch across threads; no checks on
  /// overlap, no allocation). Call `check_actions` once first.
  void step_range(const ActBatch& actions, Index lo, Index hi) {
    task_.step(arm_, state_, actions, out_, lo, hi);
    for (Index b = lo; b < hi; ++b) {
      running_return_[b] += out_.reward[b];
      const bool d = out_.terminated[b] || out_.truncated[b];
      done_[b] = d;
      if (d) finish_episode(b);
    }
  }

  /// Validates shape and finiteness of `actions` (throws `std::invalid_argument`).
  void check_actions(const ActBatch& actions) const {
    if (actions.cols() != size())
      throw std::invalid_argument(concat("VecEnv::step: actions.cols() = ", actions.cols(),
                                         ": must equal the batch size ", size()));
    detail::require_finite_actions(actions);
  }

  /// Number of environments.
  [[nodiscard]] Index size() const noexcept { return state_.size(); }
  /// Current observations (obs_dim x B).
  [[nodiscard]] const ObsBatch& observations() const noexcept { return out_.observation; }
  /// Rewards of the last step.
  [[nodiscard]] const BatchScalar<Scalar>& rewards() const noexcept { return out_.reward; }
  /// Task distances after the last step (before any auto-reset).
  [[nodiscard]] const BatchScalar<Scalar>& distances() const noexcept { return out_.distance; }
  /// Terminated flags of the last step.
  [[nodiscard]] const auto& terminated() const noexcept { return out_.terminated; }
  /// Truncated flags of the last step.
  [[nodiscard]] const auto& truncated() const noexcept { return out_.truncated; }
  /// Success flags of the last step.
  [[nodiscard]] const auto& success() const noexcept { return out_.success; }
  /// Whether environment `b`'s episode ended on the last step.
  [[nodiscard]] bool episode_done(Index b) const noexcept { return done_[b] != 0; }
  /// Last observation of the episodes that ended on the last step (valid where `episode_done`).
  [[nodiscard]] const ObsBatch& final_observation() const noexcept { return final_obs_; }
  /// Statistics of each environment's last finished episode.
  [[nodiscard]] const EpisodeStats& last_episode() const noexcept { return last_; }
  /// Episodes finished so far by environment `b`.
  [[nodiscard]] std::uint64_t episodes_finished(Index b) const noexcept { return episode_index_[b]; }
  /// The batched state (read-only), e.g. for rendering.
  [[nodiscard]] const typename E::State& state() const noexcept { return state_; }
  /// The arm.
  [[nodiscard]] const Arm& arm() const noexcept { return arm_; }
  /// The task.
  [[nodiscard]] const TaskT& task() const noexcept { return task_; }
  /// The base seed of the last `reset`.
  [[nodiscard]] std::uint64_t base_seed() const noexcept { return base_seed_; }

  /// Writes the complete state (for a bit-identical resume) to a `ByteWriter`-like `w`.
  template <class Writer>
  void save_state(Writer& w) const {
    state_.save(w);
    w.write_matrix(state_.t).write_matrix(out_.observation).write_matrix(running_return_);
    w.write_matrix(episode_index_).write(base_seed_);
  }
  /// Restores a state written by `save_state` for the same batch size and arm.
  template <class Reader>
  void load_state(Reader& r) {
    state_.load(r);
    r.read_matrix(state_.t, "env step counters");
    r.read_matrix(out_.observation, "env observations");
    r.read_matrix(running_return_, "env running returns");
    r.read_matrix(episode_index_, "env episode counters");
    base_seed_ = r.template read<std::uint64_t>("env base seed");
    if (state_.q.cols() != size() || out_.observation.cols() != size())
      throw std::invalid_argument("VecEnv::load_state: batch size differs");
    done_.setZero();
  }

 private:
  void finish_episode(Index b) {
    final_obs_.col(b) = out_.observation.col(b);
    last_.ret[b] = running_return_[b];
    last_.length[b] = state_.t[b];
    last_.final_distance[b] = out_.distance[b];
    last_.success[b] = out_.success[b];
    running_return_[b] = 0;
    const std::uint64_t k = ++episode_index_[b];
    // Keep the step's reward/flags; only the observation and the state move to the new episode.
    task_.reset(arm_, state_, out_, b, episode_seed(base_seed_, b, k));
  }

  Arm arm_;
  TaskT task_;
  typename E::State state_;
  typename E::Buffers out_;
  ObsBatch final_obs_;
  BatchScalar<Scalar> running_return_;
  Eigen::Array<std::uint64_t, 1, Eigen::Dynamic> episode_index_;
  Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> done_;
  EpisodeStats last_;
  std::uint64_t base_seed_ = 0;
};

}  // namespace armxfer
