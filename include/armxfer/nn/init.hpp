#pragma once
/// @file
/// @brief Parameter initialization: orthogonal matrices (Saxe et al. 2014), as used by PPO.
#include <armxfer/core/error.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>
#include <cmath>
#include <Eigen/Core>
#include <Eigen/QR>

namespace armxfer {

/// @brief Overwrites `w` (`rows x cols`) with `gain` times a random orthogonal matrix.
///
/// The construction of `torch.nn.init.orthogonal_`: draw a Gaussian matrix `A` (column-major order,
/// `rng.normal<double>()`), transposed to be tall if `w` is wide; take its thin QR decomposition
/// `A = QR` (Householder, in double precision) and flip the sign of each column of `Q` whose
/// diagonal entry of `R` is negative, which makes `Q` Haar-distributed. Then
/// `w = gain * Q` (tall or square `w`: `w^T w = gain^2 I`) or `w = gain * Q^T` (wide `w`:
/// `w w^T = gain^2 I`). Deterministic given the state of `rng`.
/// @param w the matrix to fill (a writable matrix, block or map).
/// @param rng the random stream; advanced by `rows * cols` normal draws.
/// @param gain the scale (`sqrt(2)` for tanh/ReLU hidden layers, `0.01` for a policy head,
///        `1` for a value head); must be finite.
template <class Derived>
void fill_orthogonal(const Eigen::MatrixBase<Derived>& w, Rng& rng, double gain) {
  require(std::isfinite(gain), "gain", gain, "must be finite");
  auto& out = const_cast<Derived&>(w.derived());
  const Index rows = out.rows();
  const Index cols = out.cols();
  if (rows == 0 || cols == 0) return;
  Eigen::MatrixXd a(rows, cols);
  for (Index j = 0; j < cols; ++j) {
    for (Index i = 0; i < rows; ++i) a(i, j) = rng.normal<double>();
  }
  const bool wide = rows < cols;
  if (wide) a.transposeInPlace();
  const Index n = a.cols();  // min(rows, cols)
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(a.rows(), n);
  for (Index j = 0; j < n; ++j) {
    if (qr.matrixQR()(j, j) < 0.0) q.col(j) = -q.col(j);
  }
  q *= gain;
  if (wide) {
    out = q.transpose().template cast<typename Derived::Scalar>();
  } else {
    out = q.template cast<typename Derived::Scalar>();
  }
}

}  // namespace armxfer
