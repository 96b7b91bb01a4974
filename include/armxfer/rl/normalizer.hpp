#pragma once
/// @file
/// @brief Running observation normaliser (Welford / Chan et al. parallel update).
#include <armxfer/core/types.hpp>

#include <Eigen/Core>
#include <cmath>

namespace armxfer {

/// Running mean and variance of `Dim`-vectors; `normalize(x) = clip((x - mean) / sqrt(var + eps), +-clip)`.
///
/// Updated from batches during training (Chan et al.'s parallel combination of Welford moments,
/// in double precision) and frozen at evaluation: `normalize` never updates. Saved with the policy.
template <int Dim, class Scalar = float>
class RunningNormalizer {
 public:
  static constexpr int dim = Dim;  ///< Vector size.

  /// Statistics of no data: mean 0, variance 1.
  RunningNormalizer() { reset(); }

  /// Forgets all data.
  void reset() {
    mean_.setZero();
    m2_.setZero();
    count_ = 0;
    refresh();
  }

  /// Adds the columns of `batch` (Dim x B, any storage order).
  template <class Derived>
  void update(const Eigen::MatrixBase<Derived>& batch) {
    const Index n = batch.cols();
    if (n == 0) return;
    Eigen::Matrix<double, Dim, 1> bmean = Eigen::Matrix<double, Dim, 1>::Zero();
    for (Index c = 0; c < n; ++c) bmean += batch.col(c).template cast<double>();
    bmean /= double(n);
    Eigen::Matrix<double, Dim, 1> bm2 = Eigen::Matrix<double, Dim, 1>::Zero();
    for (Index c = 0; c < n; ++c) bm2 += (batch.col(c).template cast<double>() - bmean).cwiseAbs2();
    const double na = count_, nb = double(n), tot = na + nb;
    const Eigen::Matrix<double, Dim, 1> delta = bmean - mean_;
    mean_ += delta * (nb / tot);
    m2_ += bm2 + delta.cwiseAbs2() * (na * nb / tot);
    count_ = tot;
    refresh();
  }

  /// Normalises one vector or a batch (columns), with the current (frozen) statistics.
  template <class Derived>
  [[nodiscard]] auto normalize(const Eigen::MatrixBase<Derived>& x) const {
    return ((x.colwise() - shift_).array().colwise() * scale_.array())
        .cwiseMax(-clip_)
        .cwiseMin(clip_)
        .matrix();
  }

  /// Running mean.
  [[nodiscard]] const Eigen::Matrix<double, Dim, 1>& mean() const noexcept { return mean_; }
  /// Running (population) variance.
  [[nodiscard]] Eigen::Matrix<double, Dim, 1> variance() const {
    return count_ > 1 ? Eigen::Matrix<double, Dim, 1>(m2_ / count_) : Eigen::Matrix<double, Dim, 1>::Ones();
  }
  /// Number of vectors seen.
  [[nodiscard]] double count() const noexcept { return count_; }
  /// Raw moments, for checkpoints.
  [[nodiscard]] const Eigen::Matrix<double, Dim, 1>& m2() const noexcept { return m2_; }
  /// Restores the raw moments (from a checkpoint).
  void set_moments(const Eigen::Matrix<double, Dim, 1>& mean, const Eigen::Matrix<double, Dim, 1>& m2, double count) {
    mean_ = mean;
    m2_ = m2;
    count_ = count;
    refresh();
  }
  /// Per-entry shift (the mean, in Scalar).
  [[nodiscard]] const Vector<Scalar, Dim>& shift() const noexcept { return shift_; }
  /// Per-entry scale 1 / sqrt(var + eps).
  [[nodiscard]] const Vector<Scalar, Dim>& scale() const noexcept { return scale_; }
  /// The normalised values are clipped to [-clip, clip].
  [[nodiscard]] Scalar clip() const noexcept { return clip_; }

 private:
  void refresh() {
    shift_ = mean_.template cast<Scalar>();
    scale_ = (variance().array() + 1e-8).rsqrt().matrix().template cast<Scalar>();
  }
  Eigen::Matrix<double, Dim, 1> mean_, m2_;
  double count_ = 0;
  Vector<Scalar, Dim> shift_, scale_;
  Scalar clip_ = Scalar(10);
};

}  // namespace armxfer
