#pragma once
/// @file
/// @brief Generalised advantage estimation (Schulman et al. 2016) over a T x B rollout.
#include <armxfer/core/types.hpp>

#include <Eigen/Core>
#include <cstdint>

namespace armxfer {

/// GAE over a rollout stored step-major (entry `t * B + b` is step t of environment b).
///
/// `rewards` must already include `gamma * V(final observation)` on truncated steps (so a
/// truncated episode bootstraps from its last observation), and `done[t*B+b]` is 1 when the
/// episode ended at step t (terminated or truncated): no bootstrapping across it.
/// `last_values` are V(s_T) of the observations after the last step. Writes advantages and
/// returns (= advantages + values).
template <class Scalar>
void compute_gae(Index T, Index B, const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& rewards,
                 const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& values,
                 const Eigen::Ref<const Eigen::Array<std::uint8_t, Eigen::Dynamic, 1>>& done,
                 const Eigen::Ref<const Eigen::Matrix<Scalar, Eigen::Dynamic, 1>>& last_values, Scalar gamma,
                 Scalar lambda, Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> advantages,
                 Eigen::Ref<Eigen::Matrix<Scalar, Eigen::Dynamic, 1>> returns) {
  for (Index b = 0; b < B; ++b) {
    Scalar last_gae = 0;
    for (Index t = T - 1; t >= 0; --t) {
      const Index i = t * B + b;
      const Scalar next_value = t == T - 1 ? last_values[b] : values[i + B];
      const Scalar not_done = done[i] ? Scalar(0) : Scalar(1);
      const Scalar delta = rewards[i] + gamma * next_value * not_done - values[i];
      last_gae = delta + gamma * lambda * not_done * last_gae;
      advantages[i] = last_gae;
      returns[i] = last_gae + values[i];
    }
  }
}

}  // namespace armxfer
