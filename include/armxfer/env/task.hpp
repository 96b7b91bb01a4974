#pragma once
/// @file
/// @brief Task tags, the batched task state, and the step buffers shared by `Env` and `VecEnv`.
#include <armxfer/core/types.hpp>

#include <Eigen/Core>
#include <cstdint>
#include <string_view>

namespace armxfer {

/// Tag of the reaching task (report section IV.1).
struct Reach {};
/// Tag of the push-a-ball task (report section IV.3).
struct Push {};

/// A task, specialised for each tag: `Task<Reach>`, `Task<Push>`, or a user's own.
///
/// A specialisation is a small value type that provides, for an arm `Arm` of `N` joints and scalar `S`:
/// - `tag`, `Params` (with `validate()`) and `params` (from the base `TaskParams<Params>`), `task_dim` (observation entries after the joint block),
///   `name` (a `std::string_view` used in files) and `layout<N>()` (named observation blocks);
/// - `template <class S, int N> using State`: its batched state, an `ArmState<S, N>` or a struct
///   that extends one with the task's own fields;
/// - `reset(arm, state, out, b, seed)` and `step(arm, state, actions, out, lo, hi)`, which write
///   the observation, reward, distance and flags of lanes into `StepBuffers`.
/// `Env` and `VecEnv` need nothing else; no file of the library names the tasks it steps.
template <class Tag>
struct Task {
  static_assert(sizeof(Tag) == 0,
                "armxfer::Task<Tag> has no specialisation for this Tag: use armxfer::Reach or armxfer::Push, "
                "or specialise armxfer::Task<Tag> (see env/task.hpp for what it provides)");
};

/// The validated parameters every task holds: a base of each `Task<Tag>`, which inherits its
/// constructors (`using TaskParams<P>::TaskParams;`).
template <class P>
struct TaskParams {
  using Params = P;  ///< Parameter struct.
  Params params;     ///< Validated parameters.

  /// Default parameters.
  TaskParams() = default;
  /// Validates and stores `p`; throws `std::invalid_argument` naming the first bad field.
  explicit TaskParams(const Params& p) : params(p) { params.validate(); }
};

/// A named slice of an observation vector: entries `[offset, offset + size)`.
struct ObsBlock {
  int offset;  ///< First entry.
  int size;    ///< Number of entries.
};

/// The state every task has: B environments of one N-joint arm, one column per environment (rows
/// contiguous).
///
/// Units: joint angles in rad, points in the world frame in the arm's length unit. A task with more
/// state derives from it and extends `resize`, `save` and `load` with its own fields.
template <class Scalar, int N>
struct ArmState {
  Batch<Scalar, N> q;           ///< Joint angles.
  Batch<Scalar, 2> ee;          ///< End-effector positions.
  Batch<Scalar, 2> target;      ///< Target positions.
  Eigen::Array<std::int32_t, 1, Eigen::Dynamic> t;  ///< Steps taken in the current episode.

  /// Allocates B columns (the only allocation; stepping never allocates).
  void resize(Index batch) {
    q.setZero(N, batch);
    ee.setZero(2, batch);
    target.setZero(2, batch);
    t.setZero(batch);
  }
  /// Number of environments.
  [[nodiscard]] Index size() const noexcept { return q.cols(); }

  /// The fields `save` writes, in order (part of a checkpoint's shape tag).
  static constexpr std::string_view fields = "q,ee,target";
  /// Writes the fields to a `ByteWriter`-like `w`: joints, end effectors, targets.
  template <class Writer>
  void save(Writer& w) const {
    w.write_matrix(q).write_matrix(ee).write_matrix(target);
  }
  /// Reads the fields written by `save`.
  template <class Reader>
  void load(Reader& r) {
    r.read_matrix(q, "env joints");
    r.read_matrix(ee, "env end effectors");
    r.read_matrix(target, "env targets");
  }
};

/// The batched state of `TaskT` for an arm of `N` joints and scalar `Scalar`.
template <class TaskT, class Scalar, int N>
using task_state_t = typename TaskT::template State<Scalar, N>;

/// Per-step outputs of B environments, one entry per environment.
template <class Scalar, int ObsDim>
struct StepBuffers {
  Batch<Scalar, ObsDim> observation;                    ///< Observation after the step.
  BatchScalar<Scalar> reward;                           ///< Reward of the step.
  BatchScalar<Scalar> distance;                         ///< Task distance (Reach: ee-target; Push: ball-target), in reaches.
  Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> success;     ///< 1 when the success condition holds.
  Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> terminated;  ///< 1 when the episode ended by success.
  Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> truncated;   ///< 1 when the episode hit max_steps.

  /// Allocates B entries.
  void resize(Index batch) {
    observation.setZero(ObsDim, batch);
    reward.setZero(batch);
    distance.setZero(batch);
    success.setZero(batch);
    terminated.setZero(batch);
    truncated.setZero(batch);
  }
};

/// Target points uniform in *area* over the annulus r in [r_min, r_max] (absolute radii).
template <class Scalar, class Rng>
Vector<Scalar, 2> sample_annulus(Rng& rng, double r_min, double r_max) {
  const double u = rng.template uniform<double>();
  const double phi = 6.283185307179586476925 * rng.template uniform<double>();
  const double r = std::sqrt(r_min * r_min + u * (r_max * r_max - r_min * r_min));
  return Vector<Scalar, 2>(static_cast<Scalar>(r * std::cos(phi)), static_cast<Scalar>(r * std::sin(phi)));
}

}  // namespace armxfer
