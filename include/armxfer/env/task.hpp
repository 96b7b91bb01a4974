#pragma once
/// @file
/// @brief Task tags, the batched task state, and the step buffers shared by `Env` and `VecEnv`.
#include <armxfer/core/types.hpp>

#include <Eigen/Core>
#include <cstdint>

namespace armxfer {

/// Tag of the reaching task (report section IV.1).
struct Reach {};
/// Tag of the push-a-ball task (report section IV.3).
struct Push {};

/// A task, specialised for each tag: `Task<Reach>`, `Task<Push>`.
template <class Tag>
struct Task {
  static_assert(sizeof(Tag) == 0, "armxfer::Task<Tag>: Tag must be armxfer::Reach or armxfer::Push");
};

/// A named slice of an observation vector: entries `[offset, offset + size)`.
struct ObsBlock {
  int offset;  ///< First entry.
  int size;    ///< Number of entries.
};

/// State of B environments of one arm, one column per environment (rows contiguous).
///
/// Units: joint angles in rad, points in the world frame in the arm's length unit.
template <class Scalar, int N>
struct TaskState {
  Batch<Scalar, N> q;           ///< Joint angles.
  Batch<Scalar, 2> ee;          ///< End-effector positions.
  Batch<Scalar, 2> target;      ///< Target positions.
  Batch<Scalar, 2> ball;        ///< Ball centres (Push only).
  Eigen::Array<std::int32_t, 1, Eigen::Dynamic> t;  ///< Steps taken in the current episode.

  /// Allocates B columns (the only allocation; stepping never allocates).
  void resize(Index batch) {
    q.setZero(N, batch);
    ee.setZero(2, batch);
    target.setZero(2, batch);
    ball.setZero(2, batch);
    t.setZero(batch);
  }
  /// Number of environments.
  [[nodiscard]] Index size() const noexcept { return q.cols(); }
};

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
