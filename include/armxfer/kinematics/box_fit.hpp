#pragma once
/// @file
/// @brief The null-space box fit: moving a joint step of a planar arm within the null space of
/// its Jacobian (the end-effector displacement unchanged) so that it fits a box of action bounds.
///
/// A redundant arm (K > 2 joints) can reach the same end-effector displacement with many joint
/// steps. `null_space_box_fit` picks, along the null space, the one that fits the box
/// `lo <= p <= hi` (entrywise; `lo_i` is -1 or 0, `hi_i` 0 or 1, a 0 bound for a joint at its limit)
/// where one does, else the one whose largest entry is smallest, so that scaling it into the box
/// afterwards shortens the displacement least. Both results are affine in the step, and are
/// returned as the affine maps they are, so that a caller can differentiate through them.
#include <armxfer/core/types.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <utility>

namespace armxfer::kinematics {

/// An affine map `x -> G x + c` (K x K, K), composed step by step.
template <class S, int K>
struct AffineMap {
  Eigen::Matrix<S, K, K> G = Eigen::Matrix<S, K, K>::Identity();  ///< The linear part.
  Vector<S, K> c = Vector<S, K>::Zero();                           ///< The constant part.
};

/// The step `t` along the unit direction `n` of `z + t n` that the box fit takes to fit the
/// box `lo <= z + t n <= hi` (entrywise; `lo_i` is -1 or 0, `hi_i` 0 or 1, `z_i <= 0` where
/// `hi_i = 0` and `z_i >= 0` where `lo_i = 0`): where such `t` exist, the one closest to 0; otherwise, among
/// the `t` that keep the zero bounds, the one that minimises `max_i |z_i + t n_i|` (closest to 0
/// on ties). Returned as the affine function `t = w . z + b` of `z` that it is for the bounds
/// (or pair of entries) that determine it.
template <class S, int K>
std::pair<Vector<S, K>, S> box_step(const Vector<S, K>& z, const Vector<S, K>& n, const Vector<S, K>& lo,
                                    const Vector<S, K>& hi) {
  constexpr S tiny = S(1e-6);
  const S inf = std::numeric_limits<S>::infinity();
  Vector<S, K> w = Vector<S, K>::Zero();
  // The interval of t in which entry i stays within [l, u], and which bound limits it on each side.
  S t_lo = -inf, t_hi = inf, limit_lo = -inf, limit_hi = inf;
  int i_lo = -1, i_hi = -1, j_lo = -1, j_hi = -1;
  S b_lo = 0, b_hi = 0;
  bool feasible = true;
  for (int i = 0; i < K; ++i) {
    if (std::abs(n[i]) <= tiny) {
      feasible = feasible && z[i] >= lo[i] && z[i] <= hi[i];
      continue;
    }
    const S a = (lo[i] - z[i]) / n[i], b = (hi[i] - z[i]) / n[i];
    const S first = std::min(a, b), last = std::max(a, b);
    if (first > t_lo) t_lo = first, i_lo = i, b_lo = n[i] > 0 ? lo[i] : hi[i];
    if (last < t_hi) t_hi = last, i_hi = i, b_hi = n[i] > 0 ? hi[i] : lo[i];
    // A zero bound (a joint at its limit) holds in every case.
    if (lo[i] == S(0) || hi[i] == S(0)) {
      const S at = -z[i] / n[i];
      const bool below = (hi[i] == S(0)) == (n[i] > 0);  // z + t n <= 0 needs t <= at (n > 0)
      if (below && at < limit_hi) limit_hi = at, j_hi = i;
      if (!below && at > limit_lo) limit_lo = at, j_lo = i;
    }
  }
  if (feasible && t_lo <= t_hi) {
    if (t_lo > 0) {
      w[i_lo] = -S(1) / n[i_lo];
      return {w, b_lo / n[i_lo]};
    }
    if (t_hi < 0) {
      w[i_hi] = -S(1) / n[i_hi];
      return {w, b_hi / n[i_hi]};
    }
    return {w, S(0)};
  }
  // No t fits the box: minimise the largest entry over the candidates where it can be smallest
  // (an entry crossing 0, two entries of equal magnitude, an end of the zero bounds' interval).
  const auto worst = [&](S t) { return (z + t * n).cwiseAbs().maxCoeff(); };
  S best_t = 0, best = worst(S(0));
  Vector<S, K> best_w = Vector<S, K>::Zero();
  const auto consider = [&](S t, const Vector<S, K>& wt) {
    if (!(t >= limit_lo && t <= limit_hi)) return;
    const S f = worst(t);
    if (f < best - tiny * best || (f <= best && std::abs(t) < std::abs(best_t))) best = f, best_t = t, best_w = wt;
  };
  Vector<S, K> wt;
  for (int i = 0; i < K; ++i) {
    if (std::abs(n[i]) <= tiny) continue;
    wt.setZero();
    wt[i] = -S(1) / n[i];
    consider(-z[i] / n[i], wt);
    for (int j = i + 1; j < K; ++j)
      for (const S sigma : {S(1), S(-1)}) {  // z_i + t n_i = sigma (z_j + t n_j)
        const S den = n[i] - sigma * n[j];
        if (std::abs(den) <= tiny) continue;
        wt.setZero();
        wt[j] = sigma / den;
        wt[i] = -S(1) / den;
        consider((sigma * z[j] - z[i]) / den, wt);
      }
  }
  if (j_lo >= 0) {
    wt.setZero();
    wt[j_lo] = -S(1) / n[j_lo];
    consider(limit_lo, wt);
  }
  if (j_hi >= 0) {
    wt.setZero();
    wt[j_hi] = -S(1) / n[j_hi];
    consider(limit_hi, wt);
  }
  return {best_w, S(0)};
}

/// The null-space step on the refined action `p` of arm `to` with Jacobian `J`
/// (2 x K, the locked joints' columns zero, `keep` 0 for them), bounds `lo`, `hi` as in `box_step`:
/// moves `p` within the null space of `J` (leaving the end-effector displacement and the locked
/// joints as they are) so that it fits the box where it can, else so that its largest entry is
/// smallest, so the box scaling after it shortens the displacement least. Exact for one
/// redundant joint (the null space a line: K = 3 with no joint locked); with more, coordinate
/// steps over an orthonormal basis of the null space, three sweeps. Returns the step as an affine
/// map of `p`.
template <class S, int K>
AffineMap<S, K> null_space_box_fit([[maybe_unused]] const Eigen::Matrix<S, 2, K>& J,
                                   [[maybe_unused]] const Vector<S, K>& keep, [[maybe_unused]] S R,
                                   [[maybe_unused]] const Vector<S, K>& p, [[maybe_unused]] const Vector<S, K>& lo,
                                   [[maybe_unused]] const Vector<S, K>& hi) {
  AffineMap<S, K> m;
  if constexpr (K > 2) {  // else no joint is redundant
    const int d = int(keep.sum()) - 2;  // J's rows are independent off singular poses
    // Nothing to do where p fits (every box_step below would be zero): skip the eigensolver.
    if (d <= 0 || ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all())) return m;
    Eigen::Matrix<S, K, K> A = J.transpose() * J;
    A.diagonal() += (Vector<S, K>::Ones() - keep) * (R * R);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<S, K, K>> eig(A);
    Vector<S, K> z = p;
    for (int sweep = 0; sweep < (d == 1 ? 1 : 3); ++sweep)
      for (int k = 0; k < d; ++k) {
        const Vector<S, K> n = eig.eigenvectors().col(k);  // ascending eigenvalues: the null space first
        const auto [w, b] = box_step<S, K>(z, n, lo, hi);
        if (w.isZero(0) && b == S(0)) continue;
        // z + (w . z + b) n = (I + n w^T) z + b n
        Eigen::Matrix<S, K, K> step = Eigen::Matrix<S, K, K>::Identity();
        step += n * w.transpose();
        m.G = step * m.G;
        m.c = step * m.c + b * n;
        z = step * z + b * n;
      }
  }
  return m;
}

}  // namespace armxfer::kinematics
