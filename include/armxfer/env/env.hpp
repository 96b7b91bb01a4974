#pragma once
/// @file
/// @brief `Env<Arm, TaskT>`: one environment of a planar arm on a task.
#include <armxfer/core/concepts.hpp>
#include <armxfer/core/error.hpp>
#include <armxfer/env/push.hpp>
#include <armxfer/env/reach.hpp>
#include <armxfer/env/task.hpp>
#include <armxfer/kinematics/planar_arm.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>

namespace armxfer {

namespace detail {
/// Throws `std::invalid_argument` naming the first non-finite action entry (joint, environment).
template <class Derived>
void require_finite_actions(const Eigen::DenseBase<Derived>& a) {
  if (a.allFinite()) return;
  for (Index b = 0; b < a.cols(); ++b)
    for (Index j = 0; j < a.rows(); ++j)
      if (!std::isfinite(a(j, b)))
        throw std::invalid_argument(concat("action for joint ", j, " of environment ", b, " = ", a(j, b),
                                           ": must be finite"));
}
}  // namespace detail

/// The result of one `Env::step`.
template <class Scalar, int ObsDim>
struct StepResult {
  Vector<Scalar, ObsDim> observation;  ///< Observation after the step.
  Scalar reward;                       ///< Reward of the step.
  bool terminated;                     ///< Episode ended by success.
  bool truncated;                      ///< Episode ended by the step limit.
  Scalar distance;                     ///< Task distance in reaches (Reach: ee-target; Push: ball-target).
  bool success;                        ///< The success condition holds after the step.
};

/// One environment: a `PlanarArm` (`Arm`) doing a task (`TaskT`: `Task<Reach>`, `Task<Push>`, or any
/// specialisation of `Task`, see env/task.hpp).
///
/// Models `Environment`. It is the one-lane case of `VecEnv`: both run the same step kernel, so
/// results are bit-identical. `step` never allocates. Stepping after the episode ended throws
/// `std::logic_error`; call `reset(seed)`.
template <class Arm, class TaskT>
class Env {
 public:
  using arm_type = Arm;                           ///< The arm.
  using task_type = TaskT;                        ///< The task.
  using Scalar = typename Arm::scalar_type;       ///< Scalar type.
  static constexpr int dof = Arm::dof;            ///< Joints of the arm.
  static constexpr int obs_dim = dof + TaskT::task_dim;  ///< Observation size.
  static constexpr int act_dim = dof;             ///< Action size.
  using Observation = Vector<Scalar, obs_dim>;    ///< Observation vector.
  using Action = Vector<Scalar, act_dim>;         ///< Action vector, in [-1, 1]^N.
  using Result = StepResult<Scalar, obs_dim>;     ///< Step result.
  using State = task_state_t<TaskT, Scalar, dof>;  ///< Batched task state (`TaskT::State`).
  using Buffers = StepBuffers<Scalar, obs_dim>;   ///< Batched step outputs.

  /// The joint block of an observation: entries [0, dof).
  static constexpr ObsBlock joint_block{0, dof};
  /// The task block (morphology-independent): entries [dof, obs_dim).
  static constexpr ObsBlock task_block{dof, TaskT::task_dim};
  /// Named observation blocks.
  static constexpr auto layout = TaskT::template layout<dof>();

  /// An environment of `arm` on `task` (defaults: equal links of reach 1, default task parameters).
  explicit Env(Arm arm = Arm::uniform(), TaskT task = TaskT{}) : arm_(arm), task_(task) {
    task_.params.validate();
    state_.resize(1);
    out_.resize(1);
    action_.setZero(dof, 1);
  }

  /// Starts an episode whose target, ball and start pose depend on `seed` only.
  Observation reset(std::uint64_t seed) {
    task_.reset(arm_, state_, out_, 0, seed);
    done_ = false;
    return out_.observation.col(0);
  }

  /// Applies `action` (clipped to [-1, 1]) and returns the outcome.
  Result step(const Action& action) {
    if (done_) throw std::logic_error("Env::step: the episode has ended; call reset(seed) first");
    detail::require_finite_actions(action);
    action_.col(0) = action;
    task_.step(arm_, state_, action_, out_, 0, 1);
    done_ = out_.terminated[0] || out_.truncated[0];
    return Result{out_.observation.col(0), out_.reward[0], out_.terminated[0] != 0, out_.truncated[0] != 0,
                  out_.distance[0], out_.success[0] != 0};
  }

  /// The arm.
  [[nodiscard]] const Arm& arm() const noexcept { return arm_; }
  /// The task and its parameters.
  [[nodiscard]] const TaskT& task() const noexcept { return task_; }
  /// Joint angles (rad).
  [[nodiscard]] typename Arm::Configuration q() const { return state_.q.col(0); }
  /// End-effector position.
  [[nodiscard]] Vector<Scalar, 2> end_effector() const { return state_.ee.col(0); }
  /// Target position.
  [[nodiscard]] Vector<Scalar, 2> target() const { return state_.target.col(0); }
  /// Ball centre (tasks with a ball, such as Push).
  [[nodiscard]] Vector<Scalar, 2> ball() const
    requires requires(const State& s) { s.ball; }
  {
    return state_.ball.col(0);
  }
  /// Steps taken in this episode.
  [[nodiscard]] int steps() const noexcept { return state_.t[0]; }
  /// The current observation.
  [[nodiscard]] Observation observation() const { return out_.observation.col(0); }

 private:
  Arm arm_;
  TaskT task_;
  State state_;
  Buffers out_;
  Batch<Scalar, dof> action_;
  bool done_ = true;
};

static_assert(Environment<Env<PlanarArm<2>, Task<Reach>>>);
static_assert(Environment<Env<PlanarArm<3>, Task<Push>>>);

}  // namespace armxfer
