#pragma once
/// @file
/// @brief `Mapping<SrcArm, DstArm>`: the learned, cycle-consistent mapping between two arms
/// (report III), fitted on aligned pairs; `MappingConfig`, `MappingReport`, `measure_mapping`.
///
/// Four small tanh networks (two hidden layers of `Hidden` units), in the observation's
/// normalised units (joints `q / pi`, actions in [-1, 1]), with N source and M target joints:
/// | network | input | output |
/// | --- | --- | --- |
/// | `T_s` | M target joints | N source joints |
/// | `T_s^-1` | N source joints | M target joints |
/// | `T_a` | N source action entries, then M target joints (zeros unless `conditioned_action`) | M target action entries |
/// | `T_a^-1` | M target action entries, then N source joints (zeros unless `conditioned_action`) | N source action entries |
///
/// ## Loss (each term a mean over the batch of a squared Euclidean norm)
/// For an aligned pair with source joints `s`, target joints `s'`, actions `a`, `a'`:
/// Joint residuals (pair and cycle terms) are angle differences, wrapped to [-1, 1) in the
/// normalised units (angles modulo 2 pi), and `T_s`, `T_s^-1` outputs are wrapped to [-1, 1):
/// a joint angle near +-pi has two representations and the loss treats them as one.
/// - **pair** (`w_pair`): `|T_s(s') - s|^2 + |T_s^-1(s) - s'|^2 + m |T_a(a, s') - a'|^2 + m |T_a^-1(a', s) - a|^2`;
/// - **cycle** (`w_cycle`), both directions: `|T_s^-1(T_s(s')) - s'|^2 + |T_s(T_s^-1(s)) - s|^2 +
///   |T_a^-1(T_a(a, s'), s) - a|^2 + |T_a(T_a^-1(a', s), s') - a'|^2`;
/// - **kinematic** (`w_kinematic`, 0 = off), in units of the reach:
///   `|FK_s(pi T_s(s')) / R_s - FK_d(pi s') / R_d|^2 + |FK_d(pi T_s^-1(s)) / R_d - FK_s(pi s) / R_s|^2 +
///   m |J_d(pi s') T_a(a, s') / R_d - J_s(pi T_s(s')) a / R_s|^2 +
///   m |J_s(pi s) T_a^-1(a', s) / R_s - J_d(pi T_s^-1(s)) a' / R_d|^2`,
///   through the arms' analytic Jacobians (the gradient of the FK terms is `pi J^T e / R`). The
///   source arm's Jacobian in the `T_a` term is taken where `T_s` puts it, as in a
///   `Transferred` policy, so the gradient also reaches `T_s` (through `d(J a)/dq`).
/// `m` is 1 for pairs where both samples are of running arms (`src_done = dst_done = 0`; a frozen
/// arm's zero action is not a correspondence) and 0 otherwise.
///
/// Pair and cycle terms are means over the batch's aligned pairs, kinematic terms over all its
/// columns. The kinematic terms need no correspondence, so `fit` can add `kinematic_samples`
/// columns per batch drawn uniformly (joints in [-1, 1) for both arms, actions in [-1, 1]) on
/// which only they are evaluated (`Batch::pair_mask` 0): the aligned Reach pairs cover only the
/// states the two Reach policies visit, and a transferred policy on another task goes elsewhere.
///
/// A mapping from a redundant arm to a smaller one (`T_s` for M > N) is many-to-one, so its cycle
/// `T_s^-1(T_s(s'))` cannot be the identity: the cycle errors are reported per direction.
#include <armxfer/core/error.hpp>
#include <armxfer/core/math.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/core/reflect.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/io/binary.hpp>
#include <armxfer/kinematics/planar_arm.hpp>
#include <armxfer/nn/activation.hpp>
#include <armxfer/nn/adam.hpp>
#include <armxfer/nn/mlp.hpp>
#include <armxfer/transfer/aligned.hpp>
#include <armxfer/transfer/alignment.hpp>
#include <armxfer/transfer/arm_mapping.hpp>

#include <boost/hana/adapt_struct.hpp>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace armxfer {

namespace detail {

/// `d(J(q) a) / dq` of a planar arm (2 x K): column k is
/// `sum_{i >= k} l_i A_i [-cos theta_i, -sin theta_i]` with `A_i = a_1 + ... + a_i` and
/// `theta_i = q_1 + ... + q_i`.
template <class Arm>
Eigen::Matrix<typename Arm::scalar_type, 2, Arm::dof> jacobian_action_derivative(
    const Arm& arm, const typename Arm::Configuration& q, const Vector<typename Arm::scalar_type, Arm::dof>& a) {
  using S = typename Arm::scalar_type;
  constexpr int K = Arm::dof;
  Eigen::Matrix<S, 2, K> t;
  S theta = 0, acc = 0;
  for (int i = 0; i < K; ++i) {
    theta += q[i];
    acc += a[i];
    S sn, cs;
    sincos(theta, sn, cs);
    t(0, i) = -arm.length(i) * acc * cs;
    t(1, i) = -arm.length(i) * acc * sn;
  }
  Eigen::Matrix<S, 2, K> D;
  Vector<S, 2> suffix = Vector<S, 2>::Zero();
  for (int k = K - 1; k >= 0; --k) {
    suffix += t.col(k);
    D.col(k) = suffix;
  }
  return D;
}

/// The damped pseudo-inverse `J^T (J J^T + lambda^2 I)^-1` (K x 2) of a planar arm's Jacobian `J`
/// (2 x K) for an arm of reach `R`, with `AnalyticMapping`'s damping rule: `lambda` is 0 while the
/// smallest singular value `w` of `J / R` is at least `threshold`, and `lambda^2 = (1 - (w /
/// threshold)^2) (damping R)^2` below it. Zero when `J J^T + lambda^2 I` is singular (e.g. `J` = 0).
template <class S, int K>
Eigen::Matrix<S, K, 2> damped_pseudo_inverse(const Eigen::Matrix<S, 2, K>& J, S R, S threshold = S(0.05),
                                             S damping = S(0.05)) {
  const Eigen::Matrix<S, 2, 2> A = J * J.transpose();
  const S half_tr = S(0.5) * (A(0, 0) + A(1, 1));
  const S h = S(0.5) * (A(0, 0) - A(1, 1));
  const S w = std::sqrt(std::max(S(0), half_tr - std::sqrt(h * h + A(0, 1) * A(0, 1)))) / R;
  S lambda2 = 0;
  if (w < threshold) {
    const S f = w / threshold;
    lambda2 = (S(1) - f * f) * damping * damping * R * R;
  }
  const S a00 = A(0, 0) + lambda2, a11 = A(1, 1) + lambda2, a01 = A(0, 1);
  const S det = a00 * a11 - a01 * a01;
  if (!(det > std::numeric_limits<S>::min() * S(1e6))) return Eigen::Matrix<S, K, 2>::Zero();
  Eigen::Matrix<S, 2, 2> inv;
  inv << a11 / det, -a01 / det, -a01 / det, a00 / det;
  return J.transpose() * inv;
}

/// `MappingConfig::refine_action` at one state as the affine map it is once its active set (the
/// locked joints, the bounds that fix the null-space step) is known: the refined action (before
/// the box scaling) for the other arm's action `a` (N) and the network output `a0` (K) is
/// `E a0 + F a + c`.
template <class S, int K, int N>
struct ActionRefinementOf {
  Eigen::Matrix<S, K, K> E;  ///< d(refined action) / d a0.
  Eigen::Matrix<S, K, N> F;  ///< d(refined action) / d a.
  Vector<S, K> c;            ///< The constant part (non-zero when the null-space step stops at a box bound).
  /// `E a0 + F a + c`.
  [[nodiscard]] Vector<S, K> apply(const Vector<S, K>& a0, const Vector<S, N>& a) const { return E * a0 + F * a + c; }
};

/// An affine map `x -> G x + c` (K x K, K), composed step by step.
template <class S, int K>
struct AffineMap {
  Eigen::Matrix<S, K, K> G = Eigen::Matrix<S, K, K>::Identity();
  Vector<S, K> c = Vector<S, K>::Zero();
};

/// The step `t` along the unit direction `n` of `z + t n` that `refine_action` takes to fit the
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

/// The null-space step of `refine_action` on the refined action `p` of arm `to` with Jacobian `J`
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

}  // namespace detail

/// Training settings of `Mapping::fit` (reflected: `to_text`, `to_json`, `set_field`).
struct MappingConfig {
  int epochs = 150;                  ///< Passes over the training pairs.
  int batch_size = 256;              ///< Pairs per Adam step.
  double learning_rate = 2e-3;       ///< Adam step size at the start.
  double final_lr_fraction = 0.05;   ///< The step size decays linearly to this fraction of `learning_rate`.
  double w_pair = 1.0;               ///< Weight of the pairwise regression terms.
  double w_cycle = 0.1;              ///< Weight of the cycle-consistency terms.
  double w_kinematic = 0.0;          ///< Weight of the kinematic-consistency terms (0 = off).
  /// Columns per batch, in addition to `batch_size` pairs, of uniformly drawn joints and actions
  /// on which only the kinematic terms are evaluated (0 = none; needs `w_kinematic` > 0).
  int kinematic_samples = 0;
  bool conditioned_action = true;    ///< `T_a` (`T_a^-1`) also receives the target (source) joints.
  double validation_fraction = 0.2;  ///< Fraction of the episodes held out for validation.
  double max_grad_norm = 1.0;        ///< Per-network gradient-norm clip (0 = off).
  /// Inference only: damped-least-squares iterations (`PlanarArm::inverse_kinematics_from`) that
  /// move the outputs of `T_s` and `T_s^-1` onto the end-effector constraint
  /// `FK_s(pi T_s(s')) / R_s = FK_d(pi s') / R_d`. 0 = the networks' outputs as they are.
  int refine_iterations = 0;
  /// Inference only: corrects the outputs of `T_a` and `T_a^-1` so that the action moves its arm's
  /// end effector as the other arm's action moves the other's (in units of the reach, to first
  /// order): `T_a(a, s') = a0 + J_d^+ (v - J_d a0)` before the box scaling, with `a0` the network
  /// output, `J_d = J_d(pi s')`, `v = (R_d / R_s) J_s(pi T_s(s')) a` and `J_d^+` the damped
  /// pseudo-inverse of `AnalyticMapping` (at its default thresholds); a joint at its limit that
  /// the result would push further out is locked (set to 0, its Jacobian column removed) and the
  /// rest re-solved, as the environment would clamp it. The network's output keeps its part in
  /// the null space of `J_d` (how a redundant arm spreads the motion over its joints) where the
  /// result fits the box [-1, 1]; where it does not, the null-space part moves as little as fits
  /// it, and where nothing fits, to where the largest entry is smallest, so that the box scaling
  /// shortens the displacement least (`detail::null_space_box_fit`; a free joint at a limit
  /// still never moves outwards). `T_a^-1` is the same with the arms swapped. See
  /// `Mapping::action_refinement`. false = the networks' outputs as they are.
  bool refine_action = false;
  /// Independent fits, each from its own seed (train/validation split, initialisation, shuffling
  /// and kinematic samples), of which `fit` keeps the one whose `T_s` has the lowest
  /// `joint_pair_error` on its held-out pairs (`MappingReport::restart_errors`). A fit can land
  /// where `T_s` matches the end effector through another joint configuration than the aligned
  /// pairs' (held-out `joint_pair_error` ~0.9 instead of ~0.2), which a source policy then reads
  /// as states it never visited. 1 = one fit, seeded as before restarts existed.
  int restarts = 1;
  std::uint64_t seed = 0;            ///< Seed of initialisation, split and shuffling.

  /// Throws `std::invalid_argument` naming the first bad field (`mapping.<field>`) and its value.
  void validate() const {
    require(epochs > 0, "mapping.epochs", epochs, "must be > 0");
    require(batch_size > 0, "mapping.batch_size", batch_size, "must be > 0");
    require_positive("mapping.learning_rate", learning_rate);
    require(std::isfinite(final_lr_fraction) && final_lr_fraction > 0 && final_lr_fraction <= 1,
            "mapping.final_lr_fraction", final_lr_fraction, "must be in (0, 1]");
    require_non_negative("mapping.w_pair", w_pair);
    require_non_negative("mapping.w_cycle", w_cycle);
    require_non_negative("mapping.w_kinematic", w_kinematic);
    require(w_pair + w_cycle + w_kinematic > 0, "mapping.w_pair", w_pair,
            "w_pair + w_cycle + w_kinematic must be > 0");
    require(kinematic_samples >= 0 && kinematic_samples <= 65536, "mapping.kinematic_samples", kinematic_samples,
            "must be in [0, 65536]");
    require(kinematic_samples == 0 || w_kinematic > 0, "mapping.kinematic_samples", kinematic_samples,
            "must be 0 when mapping.w_kinematic is 0 (only the kinematic terms are evaluated on them)");
    require(std::isfinite(validation_fraction) && validation_fraction >= 0 && validation_fraction < 1,
            "mapping.validation_fraction", validation_fraction, "must be in [0, 1)");
    require_non_negative("mapping.max_grad_norm", max_grad_norm);
    require(refine_iterations >= 0 && refine_iterations <= 100, "mapping.refine_iterations", refine_iterations,
            "must be in [0, 100]");
    require(restarts >= 1 && restarts <= 64, "mapping.restarts", restarts, "must be in [1, 64]");
  }
};

}  // namespace armxfer

BOOST_HANA_ADAPT_STRUCT(armxfer::MappingConfig, epochs, batch_size, learning_rate, final_lr_fraction, w_pair, w_cycle,
                        w_kinematic, kinematic_samples, conditioned_action, validation_fraction, max_grad_norm, refine_iterations, refine_action, restarts,
                        seed);

namespace armxfer {

/// Errors of a mapping on a set of aligned pairs (see `measure_mapping`). Joints in normalised
/// units (`q / pi`; differences wrapped to [-1, 1), i.e. angles modulo 2 pi), actions in action units, end-effector quantities in units of the reach.
/// NaN when there were no pairs (or no running pairs, for the action errors).
struct MappingErrors {
  Index pairs = 0;                    ///< Pairs measured.
  Index action_pairs = 0;             ///< Of which both arms were running (action errors use these).
  double joint_pair_error = std::numeric_limits<double>::quiet_NaN();   ///< Mean |T_s(s') - s|.
  double joint_inverse_pair_error = std::numeric_limits<double>::quiet_NaN();  ///< Mean |T_s^-1(s) - s'|.
  double action_pair_error = std::numeric_limits<double>::quiet_NaN();  ///< Mean |T_a(a, s') - a'|.
  double joint_cycle_error_dst = std::numeric_limits<double>::quiet_NaN();  ///< Mean |T_s^-1(T_s(s')) - s'| (target -> source -> target).
  double joint_cycle_error_src = std::numeric_limits<double>::quiet_NaN();  ///< Mean |T_s(T_s^-1(s)) - s| (source -> target -> source).
  double action_cycle_error_src = std::numeric_limits<double>::quiet_NaN(); ///< Mean |T_a^-1(T_a(a, s'), s) - a|.
  double action_cycle_error_dst = std::numeric_limits<double>::quiet_NaN(); ///< Mean |T_a(T_a^-1(a', s), s') - a'|.
  double ee_error_mean = std::numeric_limits<double>::quiet_NaN();  ///< Mean |FK_s(pi T_s(s'))/R_s - FK_d(pi s')/R_d|.
  double ee_error_max = std::numeric_limits<double>::quiet_NaN();   ///< Largest of the same.
  /// Mean |J_d(pi s') T_a(a, s') / R_d - J_s(pi T_s(s')) a / R_s| (reaches per unit action;
  /// times `dq_max` per step), on running pairs: the end-effector displacement error of `T_a`.
  double ee_displacement_error_mean = std::numeric_limits<double>::quiet_NaN();
};

/// What `Mapping::fit` did and how well the result does on the held-out pairs.
struct MappingReport {
  int epochs = 0;                 ///< Epochs run.
  Index train_pairs = 0;          ///< Training pairs (of the kept restart's split).
  Index validation_pairs = 0;     ///< Held-out pairs (of the kept restart's split).
  Index steps = 0;                ///< Adam steps per network (of the kept restart; each restart runs its own).
  double train_loss = std::numeric_limits<double>::quiet_NaN();  ///< Mean loss over the last epoch's batches (of the kept restart).
  std::vector<double> loss_history;  ///< Mean training loss of every epoch (of the kept restart).
  /// The held-out `joint_pair_error` of every restart (on its training pairs when none are held
  /// out): the selection criterion of `MappingConfig::restarts`.
  std::vector<double> restart_errors;
  int restart = 0;                ///< The restart kept: the index of the smallest `restart_errors` (the first on ties).
  double seconds = 0;             ///< Wall-clock training time, all restarts.
  MappingErrors validation;       ///< Errors on the held-out pairs (NaN when none are held out).
  MappingErrors train;            ///< Errors on the training pairs (at most `Mapping::max_measured_train_pairs` of them).
};

/// A mapping whose inverses can be measured: an `ArmMapping` with `unmap_joints(q_src)` (`T_s^-1`)
/// and `unmap_action(a_dst, q_src)` (`T_a^-1`). Both `Mapping` and `AnalyticMapping` model it.
template <class Map>
concept InvertibleArmMapping =
    ArmMapping<Map> && requires(const Map& m, const Vector<typename Map::Scalar, Map::source_arm::dof>& q_src,
                                const Vector<typename Map::Scalar, Map::target_arm::dof>& a_dst) {
      { m.unmap_joints(q_src) } -> std::convertible_to<Vector<typename Map::Scalar, Map::target_arm::dof>>;
      { m.unmap_action(a_dst, q_src) } -> std::convertible_to<Vector<typename Map::Scalar, Map::source_arm::dof>>;
    };

/// The errors of any invertible mapping `map` on the pairs `pairs` of dataset `d`, with the arms
/// `src` and `dst` for the kinematic errors (see `MappingErrors`). Throws
/// `std::invalid_argument` naming a pair index outside the dataset.
template <InvertibleArmMapping Map, int N, int M, class S>
  requires(Map::source_arm::dof == N && Map::target_arm::dof == M)
MappingErrors measure_mapping(const Map& map, const AlignedDataset<N, M, S>& d, const IndexPairs& pairs,
                              const typename Map::source_arm& src, const typename Map::target_arm& dst) {
  using Scalar = typename Map::Scalar;
  MappingErrors e;
  e.pairs = static_cast<Index>(pairs.size());
  if (pairs.empty()) return e;
  double jp = 0, jip = 0, ap = 0, jcd = 0, jcs = 0, acs = 0, acd = 0, ee = 0, ee_max = 0, disp = 0;
  Index na = 0;
  const Scalar pi = pi_v<Scalar>, inv_rs = Scalar(1) / src.reach(), inv_rd = Scalar(1) / dst.reach();
  for (const IndexPair& p : pairs) {
    require(p.src >= 0 && p.src < d.size() && p.dst >= 0 && p.dst < d.size(), "measure_mapping: pair", concat(p.src, ",", p.dst),
            concat("indices must be in [0, ", d.size(), ")"));
    const Vector<Scalar, N> s = d.src_joints(p.src).template cast<Scalar>();
    const Vector<Scalar, M> sd = d.dst_joints(p.dst).template cast<Scalar>();
    const Vector<Scalar, N> ts = map.map_joints(sd);
    const Vector<Scalar, M> tsi = map.unmap_joints(s);
    jp += wrap_joints(Vector<Scalar, N>(ts - s)).norm();
    jip += wrap_joints(Vector<Scalar, M>(tsi - sd)).norm();
    jcd += wrap_joints(Vector<Scalar, M>(map.unmap_joints(ts) - sd)).norm();
    jcs += wrap_joints(Vector<Scalar, N>(map.map_joints(tsi) - s)).norm();
    const double err = (src.end_effector(ts * pi) * inv_rs - dst.end_effector(sd * pi) * inv_rd).norm();
    ee += err;
    ee_max = std::max(ee_max, err);
    if (!d.src_done[p.src] && !d.dst_done[p.dst]) {
      ++na;
      const Vector<Scalar, N> a = d.src_act.col(p.src).template cast<Scalar>();
      const Vector<Scalar, M> ad = d.dst_act.col(p.dst).template cast<Scalar>();
      const Vector<Scalar, M> ta = map.map_action(a, sd);
      ap += (ta - ad).norm();
      acs += (map.unmap_action(ta, s) - a).norm();
      acd += (map.map_action(map.unmap_action(ad, s), sd) - ad).norm();
      disp += (dst.jacobian(sd * pi) * ta * inv_rd - src.jacobian(ts * pi) * a * inv_rs).norm();
    }
  }
  const double n = double(pairs.size());
  e.action_pairs = na;
  e.joint_pair_error = jp / n;
  e.joint_inverse_pair_error = jip / n;
  e.joint_cycle_error_dst = jcd / n;
  e.joint_cycle_error_src = jcs / n;
  e.ee_error_mean = ee / n;
  e.ee_error_max = ee_max;
  if (na > 0) {
    e.action_pair_error = ap / double(na);
    e.action_cycle_error_src = acs / double(na);
    e.action_cycle_error_dst = acd / double(na);
    e.ee_displacement_error_mean = disp / double(na);
  }
  return e;
}

/// The learned mapping between a source arm (`SrcArm`, N joints) and a target arm (`DstArm`, M
/// joints); models `ArmMapping` and `InvertibleArmMapping`. See this file's description for the
/// networks and the loss. `Hidden` is the width of both hidden layers of every network.
///
/// Use: construct with the two arms, `fit(dataset, pairs, config)`, then use it in a
/// `Transferred` policy; `save` / `load` for files. The scalar type is the arms' (use
/// `PlanarArm<N, double>` arms for a double-precision mapping, e.g. to check gradients).
template <class SrcArm, class DstArm, int Hidden = 64>
class Mapping {
  static_assert(std::is_same_v<typename SrcArm::scalar_type, typename DstArm::scalar_type>,
                "Mapping<SrcArm, DstArm>: both arms must use the same scalar type");
  static_assert(Hidden > 0, "Mapping<SrcArm, DstArm, Hidden>: Hidden must be > 0");

 public:
  using source_arm = SrcArm;                         ///< The arm the policy was trained on.
  using target_arm = DstArm;                         ///< The arm the policy is transferred to.
  using Scalar = typename DstArm::scalar_type;       ///< Scalar type.
  static constexpr int src_dof = SrcArm::dof;        ///< N.
  static constexpr int dst_dof = DstArm::dof;        ///< M.
  static constexpr int hidden = Hidden;              ///< Hidden width.
  using Config = MappingConfig;                      ///< Training settings.
  using Dataset = AlignedDataset<src_dof, dst_dof, Scalar>;  ///< Datasets it is fitted on.
  using JointNet = BasicMlp<Scalar, Tanh, dst_dof, Hidden, Hidden, src_dof>;               ///< `T_s`.
  using JointInverseNet = BasicMlp<Scalar, Tanh, src_dof, Hidden, Hidden, dst_dof>;        ///< `T_s^-1`.
  using ActionNet = BasicMlp<Scalar, Tanh, src_dof + dst_dof, Hidden, Hidden, dst_dof>;    ///< `T_a`.
  using ActionInverseNet = BasicMlp<Scalar, Tanh, dst_dof + src_dof, Hidden, Hidden, src_dof>;  ///< `T_a^-1`.
  using SrcJoints = Vector<Scalar, src_dof>;         ///< Normalised source joints.
  using DstJoints = Vector<Scalar, dst_dof>;         ///< Normalised target joints.
  using SrcAction = Vector<Scalar, src_dof>;         ///< Source action.
  using DstAction = Vector<Scalar, dst_dof>;         ///< Target action.
  using ParamVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;  ///< All parameters, flat.
  /// Total number of parameters of the four networks.
  static constexpr Index num_params =
      Index(JointNet::num_params) + JointInverseNet::num_params + ActionNet::num_params + ActionInverseNet::num_params;

  /// A batch of aligned pairs, one column each, and optionally of unpaired samples for the
  /// kinematic terms (`pair_mask` 0): what the loss is computed on.
  struct Batch {
    Eigen::Matrix<Scalar, src_dof, Eigen::Dynamic> src_joints;   ///< s (normalised).
    Eigen::Matrix<Scalar, dst_dof, Eigen::Dynamic> dst_joints;   ///< s' (normalised).
    Eigen::Matrix<Scalar, src_dof, Eigen::Dynamic> src_actions;  ///< a.
    Eigen::Matrix<Scalar, dst_dof, Eigen::Dynamic> dst_actions;  ///< a'.
    Eigen::Array<Scalar, 1, Eigen::Dynamic> action_mask;         ///< m: 1 when both arms were running.
    /// 1 for an aligned pair, 0 for a column on which only the kinematic terms are evaluated.
    Eigen::Array<Scalar, 1, Eigen::Dynamic> pair_mask;

    /// Allocates `b` columns (`pair_mask` 1: all aligned pairs).
    void resize(Index b) {
      src_joints.resize(src_dof, b);
      dst_joints.resize(dst_dof, b);
      src_actions.resize(src_dof, b);
      dst_actions.resize(dst_dof, b);
      action_mask.resize(b);
      pair_mask.setOnes(b);
    }
    /// Number of pairs.
    [[nodiscard]] Index size() const noexcept { return src_joints.cols(); }
  };

  /// An untrained mapping between `src` and `dst` (defaults: equal links of reach 1), networks
  /// initialised from `config.seed`.
  explicit Mapping(SrcArm src = SrcArm::uniform(), DstArm dst = DstArm::uniform(), const Config& config = {})
      : src_(src), dst_(dst), config_(config) {
    config_.validate();
    initialize(config_.seed);
  }

  /// Orthogonal initialisation of the four networks from `seed` (one derived stream each).
  void initialize(std::uint64_t seed);

  // ---- inference (ArmMapping) ----------------------------------------------------------------

  /// `T_s`: source joints (normalised, wrapped to [-1, 1)) for target joints `q_dst` (normalised).
  [[nodiscard]] SrcJoints map_joints(const DstJoints& q_dst) const {
    return refine(dst_, src_, q_dst, wrap_joints(ts_.forward(q_dst)));
  }
  /// The inference-time refinement of `T_s`: `guess` (normalised source joints) after
  /// `config().refine_iterations` damped-least-squares steps towards the target arm's end effector
  /// at `q_dst`, in units of the reach (`guess` itself when that is 0). `map_joints(q)` is this
  /// applied to the wrapped `joint_net()` output.
  [[nodiscard]] SrcJoints refine_source_joints(const DstJoints& q_dst, const SrcJoints& guess) const {
    return refine(dst_, src_, q_dst, guess);
  }
  /// `T_s^-1`: target joints (normalised, wrapped to [-1, 1)) for source joints `q_src` (normalised).
  [[nodiscard]] DstJoints unmap_joints(const SrcJoints& q_src) const {
    return refine(src_, dst_, q_src, wrap_joints(tsi_.forward(q_src)));
  }
  /// `T_a`: target action for source action `a_src` at target joints `q_dst`, scaled into [-1, 1]
  /// keeping its direction (with `refine_action`, refined at the source joints `map_joints(q_dst)`).
  [[nodiscard]] DstAction map_action(const SrcAction& a_src, const DstJoints& q_dst) const {
    if (config_.refine_action) return map_action(a_src, q_dst, map_joints(q_dst));
    return clip_to_unit_box<Scalar, dst_dof>(action_output(a_src, q_dst));
  }
  /// `T_a` with the source joints `q_src = map_joints(q_dst)` already known (saves the `T_s` that
  /// `refine_action` needs; `q_src` is not read without it).
  [[nodiscard]] DstAction map_action(const SrcAction& a_src, const DstJoints& q_dst, const SrcJoints& q_src) const {
    const DstAction a0 = action_output(a_src, q_dst);
    if (!config_.refine_action) return clip_to_unit_box<Scalar, dst_dof>(a0);
    return clip_to_unit_box<Scalar, dst_dof>(action_refinement(a_src, q_dst, q_src, a0).apply(a0, a_src));
  }
  /// `T_a^-1`: source action for target action `a_dst` at source joints `q_src`, scaled into [-1, 1]
  /// (with `refine_action`, refined at the target joints `unmap_joints(q_src)`).
  [[nodiscard]] SrcAction unmap_action(const DstAction& a_dst, const SrcJoints& q_src) const {
    Vector<Scalar, dst_dof + src_dof> x;
    x << a_dst, (config_.conditioned_action ? q_src : SrcJoints(SrcJoints::Zero()));
    const SrcAction a0 = tai_.forward(x);
    if (!config_.refine_action) return clip_to_unit_box<Scalar, src_dof>(a0);
    return clip_to_unit_box<Scalar, src_dof>(refinement(dst_, src_, a_dst, unmap_joints(q_src), q_src, a0).apply(a0, a_dst));
  }

  /// `MappingConfig::refine_action` at one state, as the affine map it is once its active set is
  /// known: the refined `T_a` output (before the box scaling) for source action `a_src` is
  /// `E a0 + F a_src + c` (`apply(a0, a_src)`), where `a0` is the `T_a` network's output at target
  /// joints `q_dst` and `q_src` the source joints (normalised) at which the source action is read.
  /// With `D` the identity without the locked joints' rows, `J` the target Jacobian without their
  /// columns, `J^+` its damped pseudo-inverse and `(G, c)` the null-space step that fits the box
  /// (`detail::null_space_box_fit`): `E = G (D - J^+ J)`, `F = (R_d / R_s) G J^+ J_s(pi q_src)`.
  /// The locked joints and the step's bounds depend on `a0` and `a_src`; the result holds for
  /// them (a fine-tuning chain differentiates through it with them fixed). Computed whatever
  /// `config().refine_action` says.
  using ActionRefinement = detail::ActionRefinementOf<Scalar, dst_dof, src_dof>;
  /// The `ActionRefinement` at target joints `q_dst`, source joints `q_src`, for source action
  /// `a_src` and `T_a` network output `a0`.
  [[nodiscard]] ActionRefinement action_refinement(const SrcAction& a_src, const DstJoints& q_dst, const SrcJoints& q_src,
                                                   const DstAction& a0) const {
    return refinement(src_, dst_, a_src, q_src, q_dst, a0);
  }

  /// `T_s` on a batch (M x B -> N x B), one matrix product per layer; the result is valid until
  /// the next batched call.
  template <class Derived>
  const Eigen::Matrix<Scalar, src_dof, Eigen::Dynamic>& map_joints_batch(const Eigen::MatrixBase<Derived>& q_dst) {
    joints_out_ = wrapped(ts_.forward(q_dst));
    if (config_.refine_iterations > 0)
      for (Index b = 0; b < joints_out_.cols(); ++b)
        joints_out_.col(b) = refine(dst_, src_, DstJoints(q_dst.col(b)), SrcJoints(joints_out_.col(b)));
    return joints_out_;
  }
  /// `T_a` on a batch: actions N x B at target joints M x B -> M x B, each column scaled into [-1, 1].
  template <class DerivedA, class DerivedQ>
  Eigen::Matrix<Scalar, dst_dof, Eigen::Dynamic> map_action_batch(const Eigen::MatrixBase<DerivedA>& a_src,
                                                                   const Eigen::MatrixBase<DerivedQ>& q_dst) {
    require(a_src.cols() == q_dst.cols(), "Mapping::map_action_batch: q_dst.cols()", q_dst.cols(),
            concat("must equal a_src.cols() = ", a_src.cols()));
    input_a_.resize(src_dof + dst_dof, a_src.cols());
    input_a_.topRows(src_dof) = a_src;
    if (config_.conditioned_action) input_a_.bottomRows(dst_dof) = q_dst;
    else input_a_.bottomRows(dst_dof).setZero();
    Eigen::Matrix<Scalar, dst_dof, Eigen::Dynamic> out = ta_.forward(input_a_);
    for (Index b = 0; b < out.cols(); ++b) {
      if (config_.refine_action) {
        const DstAction a0 = out.col(b);
        const DstJoints q = q_dst.col(b);
        const SrcAction a = a_src.col(b);
        out.col(b) = action_refinement(a, q, map_joints(q), a0).apply(a0, a);
      }
      const Scalar m = out.col(b).cwiseAbs().maxCoeff();
      if (m > Scalar(1)) out.col(b) /= m;
    }
    return out;
  }

  // ---- training ---------------------------------------------------------------------------------

  /// Fits the four networks on `pairs` of `d` with `config` (which also becomes this mapping's
  /// configuration; the networks are re-initialised from `config.seed`).
  ///
  /// Split: with two or more episodes, a seeded random `validation_fraction` of the *episodes*
  /// (at least one) is held out, so validation pairs come from unseen episodes; with one
  /// episode, a random fraction of the pairs. Then `epochs` passes of shuffled mini-batches of
  /// `batch_size` pairs (the last partial batch of an epoch is dropped when there is a full
  /// one), Adam per network with a linearly decaying step size and per-network gradient-norm
  /// clipping. Each batch also gets `kinematic_samples` uniformly drawn columns (see this file's
  /// description), from their own seeded stream. With `restarts` > 1 all of this is repeated
  /// from seeds derived from `seed` (split included), and the restart whose `T_s` does best on
  /// its held-out pairs is kept (`MappingReport::restart`).
  /// Throws `std::invalid_argument` for a bad config, no pairs, a pair index outside
  /// `d`, or a dataset recorded with other link lengths than this mapping's arms; `NumericalError`
  /// when a loss becomes non-finite.
  MappingReport fit(const Dataset& d, const IndexPairs& pairs, const Config& config);

  /// `fit` measures `MappingReport::train` on at most this many training pairs (every k-th).
  static constexpr std::size_t max_measured_train_pairs = 5000;

  /// The pairs `pairs` of `d` as a loss batch (joints from the observations' joint blocks).
  static void gather(const Dataset& d, const IndexPairs& pairs, Batch& out) {
    out.resize(static_cast<Index>(pairs.size()));
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const Index c = Index(k), i = pairs[k].src, j = pairs[k].dst;
      out.src_joints.col(c) = d.src_obs.col(i).template head<src_dof>();
      out.dst_joints.col(c) = d.dst_obs.col(j).template head<dst_dof>();
      out.src_actions.col(c) = d.src_act.col(i);
      out.dst_actions.col(c) = d.dst_act.col(j);
      out.action_mask[c] = (d.src_done[i] || d.dst_done[j]) ? Scalar(0) : Scalar(1);
    }
  }

  /// The loss of this file's description on `batch` with this mapping's configuration (weights
  /// and conditioning); zeroes the gradients, then leaves the loss gradient in `gradient()`.
  double loss_and_gradient(const Batch& batch) { return evaluate_loss(batch, true); }
  /// The loss on `batch`, without gradients (the gradients are left unspecified).
  double loss(const Batch& batch) { return evaluate_loss(batch, false); }

  /// All parameters: `T_s`, `T_s^-1`, `T_a`, `T_a^-1`, one after the other.
  [[nodiscard]] ParamVector parameters() const {
    ParamVector p(num_params);
    p << ts_.params(), tsi_.params(), ta_.params(), tai_.params();
    return p;
  }
  /// The gradient of the last `loss_and_gradient`, laid out as `parameters()`.
  [[nodiscard]] ParamVector gradient() const {
    ParamVector g(num_params);
    g << ts_.grads(), tsi_.grads(), ta_.grads(), tai_.grads();
    return g;
  }
  /// Replaces every parameter (layout of `parameters()`); throws `std::invalid_argument` on a
  /// wrong length.
  void set_parameters(const ParamVector& p) {
    require(p.size() == num_params, "Mapping::set_parameters: size", p.size(), concat("must be ", num_params));
    Index o = 0;
    ts_.params() = p.segment(o, JointNet::num_params);
    o += JointNet::num_params;
    tsi_.params() = p.segment(o, JointInverseNet::num_params);
    o += JointInverseNet::num_params;
    ta_.params() = p.segment(o, ActionNet::num_params);
    o += ActionNet::num_params;
    tai_.params() = p.segment(o, ActionInverseNet::num_params);
  }

  // ---- files ------------------------------------------------------------------------------------

  /// The container kind of a mapping file.
  static constexpr std::string_view file_kind = "mapping";
  /// The shape tag of this mapping type's files, e.g. `src_dof=2 dst_dof=3 hidden=64 scalar=float32`.
  [[nodiscard]] static std::string shape_tag() {
    return concat("src_dof=", src_dof, " dst_dof=", dst_dof, " hidden=", Hidden, " scalar=", detail::scalar_tag<Scalar>());
  }

  /// Writes the mapping (configuration, both arms' link lengths, all parameters) to `path`
  /// atomically, as a container of kind `mapping` with `shape_tag()`.
  void save(const std::filesystem::path& path) const;

  /// Reads a mapping written by `save` for the same arm sizes, hidden width and scalar type.
  /// Throws `IoError` when the file cannot be read and `FormatError` when it is refused (bad
  /// magic, version, truncated, checksum, another kind, a mapping between other arms, naming each
  /// size that differs, or an inconsistent payload).
  [[nodiscard]] static Mapping load(const std::filesystem::path& path);

  // ---- accessors --------------------------------------------------------------------------------

  /// The configuration (of the last `fit`, or the constructor's).
  [[nodiscard]] const Config& config() const noexcept { return config_; }
  /// Changes `config().refine_iterations` (inference only; see `MappingConfig`), validated.
  void set_refine_iterations(int iterations) {
    Config c = config_;
    c.refine_iterations = iterations;
    c.validate();
    config_ = c;
  }
  /// Changes `config().refine_action` (inference only; see `MappingConfig`).
  void set_refine_action(bool refine) noexcept { config_.refine_action = refine; }
  /// The source arm.
  [[nodiscard]] const SrcArm& source() const noexcept { return src_; }
  /// The target arm.
  [[nodiscard]] const DstArm& target() const noexcept { return dst_; }
  /// `T_s`.
  [[nodiscard]] const JointNet& joint_net() const noexcept { return ts_; }
  /// `T_s^-1`.
  [[nodiscard]] const JointInverseNet& joint_inverse_net() const noexcept { return tsi_; }
  /// `T_a`.
  [[nodiscard]] const ActionNet& action_net() const noexcept { return ta_; }
  /// `T_a^-1`.
  [[nodiscard]] const ActionInverseNet& action_inverse_net() const noexcept { return tai_; }

 private:
  // `guess` (normalised joints of arm `to`) refined by `refine_iterations` damped-least-squares
  // iterations towards the end effector of arm `from` at `q_from` (normalised), in reaches.
  template <class From, class To>
  Vector<Scalar, To::dof> refine(const From& from, const To& to, const Vector<Scalar, From::dof>& q_from,
                                 const Vector<Scalar, To::dof>& guess) const {
    if (config_.refine_iterations <= 0) return guess;
    const typename To::Point p = from.end_effector(q_from * pi_v<Scalar>) * (to.reach() / from.reach());
    IkOptions opt;
    opt.max_iterations = config_.refine_iterations;
    opt.tolerance = 1e-7;
    return wrap_joints(Vector<Scalar, To::dof>(to.inverse_kinematics_from(p, guess * pi_v<Scalar>, opt).q / pi_v<Scalar>));
  }

  // The `T_a` network's output (before the box scaling).
  DstAction action_output(const SrcAction& a_src, const DstJoints& q_dst) const {
    Vector<Scalar, src_dof + dst_dof> x;
    x << a_src, (config_.conditioned_action ? q_dst : DstJoints(DstJoints::Zero()));
    return ta_.forward(x);
  }

  // `refine_action` from arm `from` (action `a` at normalised joints `q_from_n`) to arm `to`
  // (network output `a0` at `q_to_n`): the refined action E a0 + F a + c, joints at a limit that
  // it pushes further out locked one pass at a time (at most K passes), then the null-space step
  // that fits the box, a joint at a limit kept from moving outwards.
  template <class From, class To>
  detail::ActionRefinementOf<Scalar, To::dof, From::dof> refinement(const From& from, const To& to,
                                                                    const Vector<Scalar, From::dof>& a,
                                                                    const Vector<Scalar, From::dof>& q_from_n,
                                                                    const Vector<Scalar, To::dof>& q_to_n,
                                                                    const Vector<Scalar, To::dof>& a0) const {
    constexpr int K = To::dof;
    constexpr Scalar limit_margin = Scalar(1e-4);  // rad, as AnalyticMapping's
    const typename To::Configuration q_to = q_to_n * pi_v<Scalar>;
    const Eigen::Matrix<Scalar, 2, From::dof> Jf = from.jacobian(q_from_n * pi_v<Scalar>) * (to.reach() / from.reach());
    typename To::Jacobian J = to.jacobian(q_to);
    Vector<Scalar, K> keep = Vector<Scalar, K>::Ones();
    detail::ActionRefinementOf<Scalar, To::dof, From::dof> r;
    Vector<Scalar, K> out;
    for (int pass = 0; pass <= K; ++pass) {
      const Eigen::Matrix<Scalar, K, 2> P = detail::damped_pseudo_inverse<Scalar, K>(J, to.reach());
      r.E = keep.asDiagonal();
      r.E -= P * J;
      r.F = P * Jf;
      out = r.E * a0 + r.F * a;
      bool locked = false;
      for (int i = 0; i < K; ++i) {
        if (keep[i] == Scalar(0)) continue;
        if ((q_to[i] >= To::q_max - limit_margin && out[i] > Scalar(0)) ||
            (q_to[i] <= To::q_min + limit_margin && out[i] < Scalar(0))) {
          keep[i] = 0;
          J.col(i).setZero();
          locked = true;
        }
      }
      if (!locked) break;
    }
    Vector<Scalar, K> lo = -Vector<Scalar, K>::Ones(), hi = Vector<Scalar, K>::Ones();
    for (int i = 0; i < K; ++i) {
      if (keep[i] == Scalar(0)) continue;
      if (q_to[i] >= To::q_max - limit_margin) hi[i] = 0;
      if (q_to[i] <= To::q_min + limit_margin) lo[i] = 0;
    }
    const detail::AffineMap<Scalar, K> step = detail::null_space_box_fit<Scalar, K>(J, keep, to.reach(), out, lo, hi);
    r.E = step.G * r.E;
    r.F = step.G * r.F;
    r.c = step.c;
    return r;
  }

  // `x` with every entry wrapped to [-1, 1): an angle difference in normalised units.
  template <class Derived>
  static typename Derived::PlainObject wrapped(const Eigen::MatrixBase<Derived>& x) {
    return x.unaryExpr([](Scalar v) { return v - Scalar(2) * std::floor((v + Scalar(1)) / Scalar(2)); });
  }

  template <class Net>
  static void read_params(ByteReader& r, Net& net, std::string_view what) {
    const auto p = r.read_matrix<typename Net::ParamVector>(what);
    if (p.size() != Net::num_params)
      throw FormatError(concat("corrupt data: ", what, " has ", p.size(), " entries, expected ", Net::num_params));
    if (!p.allFinite()) throw FormatError(concat("corrupt data: ", what, " are not finite"));
    net.params() = p;
  }

  template <class Net>
  void apply(Adam<Scalar>& opt, Net& net, Scalar lr) {
    if (config_.max_grad_norm > 0) clip_grad_norm(net.grads(), config_.max_grad_norm);
    opt.step(net.params(), net.grads(), lr);
  }

  // One fit from networks initialised from `seed`: `epochs` passes of shuffled mini-batches of
  // `all` (plus the kinematic samples), Adam per network; returns the mean loss of every epoch
  // and sets `steps` to the Adam steps taken per network.
  std::vector<double> train_from(std::uint64_t seed, const Batch& all, Index& steps);

  void check_links(const Dataset& d) const {
    for (int i = 0; i < src_dof; ++i)
      require(std::abs(d.src_links[i] - src_.length(i)) <= Scalar(1e-5) * src_.reach(),
              concat("Mapping::fit: dataset source link ", i), d.src_links[i],
              concat("differs from the mapping's source arm link ", src_.length(i)));
    for (int i = 0; i < dst_dof; ++i)
      require(std::abs(d.dst_links[i] - dst_.length(i)) <= Scalar(1e-5) * dst_.reach(),
              concat("Mapping::fit: dataset target link ", i), d.dst_links[i],
              concat("differs from the mapping's target arm link ", dst_.length(i)));
  }

  // The loss of this file's description; gradients into the networks' grads() when `grad`.
  double evaluate_loss(const Batch& b, bool grad);

  SrcArm src_;
  DstArm dst_;
  Config config_;
  JointNet ts_;
  JointInverseNet tsi_;
  ActionNet ta_;
  ActionInverseNet tai_;
  JointNet pre_ts_;  // copies for the first pass of the loss (see evaluate_loss)
  JointInverseNet pre_tsi_;
  ActionNet pre_ta_;
  ActionInverseNet pre_tai_;
  // Workspaces of the loss (resized only when the batch size changes).
  Eigen::Matrix<Scalar, src_dof, Eigen::Dynamic> y1_, g_s_, u2_, g_ai_, tmp_ai_;
  Eigen::Matrix<Scalar, dst_dof, Eigen::Dynamic> y2_, g_si_, tmp_si_, in_s_, u1_, g_a_;
  Eigen::Matrix<Scalar, src_dof, Eigen::Dynamic> in_si_;
  Eigen::Matrix<Scalar, src_dof + dst_dof, Eigen::Dynamic> in_a_, in_ai_, input_a_;
  Eigen::Matrix<Scalar, src_dof, Eigen::Dynamic> joints_out_;
};

// The heavy members, defined outside the class: an inline (in-class) member is instantiated even
// under an `extern template` declaration, and these ones <armxfer/instances.txx> keeps out.

template <class SrcArm, class DstArm, int Hidden>
void Mapping<SrcArm, DstArm, Hidden>::initialize(std::uint64_t seed) {
  Rng r0(derive_seed(seed, 10)), r1(derive_seed(seed, 11)), r2(derive_seed(seed, 12)), r3(derive_seed(seed, 13));
  ts_.init_orthogonal(r0);
  tsi_.init_orthogonal(r1);
  ta_.init_orthogonal(r2);
  tai_.init_orthogonal(r3);
}

template <class SrcArm, class DstArm, int Hidden>
MappingReport Mapping<SrcArm, DstArm, Hidden>::fit(const Dataset& d, const IndexPairs& pairs, const Config& config) {
  config.validate();
  require(!pairs.empty(), "Mapping::fit: pairs.size()", pairs.size(), "must be > 0");
  check_links(d);
  for (const IndexPair& p : pairs)
    require(p.src >= 0 && p.src < d.size() && p.dst >= 0 && p.dst < d.size(), "Mapping::fit: pair",
            concat(p.src, ",", p.dst), concat("indices must be in [0, ", d.size(), ")"));
  config_ = config;
  const auto t0 = std::chrono::steady_clock::now();
  MappingReport rep;
  IndexPairs train, valid;
  ParamVector best;
  for (int r = 0; r < config_.restarts; ++r) {
    // Restart 0 draws from `seed` itself, so that one restart is the fit as it was before.
    const std::uint64_t seed = r == 0 ? config_.seed : derive_seed(config_.seed, 100 + std::uint64_t(r));
    IndexPairs tr, va;
    split_train_validation(d, pairs, config_.validation_fraction, seed, tr, va);
    Batch all;
    gather(d, tr, all);
    Index steps = 0;
    std::vector<double> history = train_from(seed, all, steps);
    const MappingErrors held = measure_mapping(*this, d, va.empty() ? tr : va, src_, dst_);
    const double error = held.joint_pair_error;
    if (!std::isfinite(error))
      throw NumericalError(concat("Mapping::fit: non-finite held-out joint pair error ", error, " after restart ", r));
    rep.restart_errors.push_back(error);
    if (r == 0 || error < rep.restart_errors[std::size_t(rep.restart)]) {
      rep.restart = r;
      rep.loss_history = std::move(history);
      rep.steps = steps;
      // Without held-out pairs the criterion was measured on the training pairs; the report's
      // validation errors stay NaN then.
      rep.validation = va.empty() ? MappingErrors{} : held;
      train = std::move(tr);
      valid = std::move(va);
      best = parameters();
    }
  }
  set_parameters(best);
  rep.epochs = config_.epochs;
  rep.train_pairs = static_cast<Index>(train.size());
  rep.validation_pairs = static_cast<Index>(valid.size());
  rep.train_loss = rep.loss_history.back();
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Training errors on at most `max_measured_train_pairs` pairs (every k-th), to bound the cost.
  const std::size_t stride = (train.size() + max_measured_train_pairs - 1) / max_measured_train_pairs;
  IndexPairs sub;
  for (std::size_t k = 0; k < train.size(); k += std::max<std::size_t>(1, stride)) sub.push_back(train[k]);
  rep.train = measure_mapping(*this, d, sub, src_, dst_);
  return rep;
}

template <class SrcArm, class DstArm, int Hidden>
void Mapping<SrcArm, DstArm, Hidden>::save(const std::filesystem::path& path) const {
  ByteWriter w;
  const KeyValues kv = to_key_values(config_);
  w.write(static_cast<std::uint64_t>(kv.size()));
  for (const auto& [k, v] : kv) w.write_string(k).write_string(v);
  Vector<Scalar, src_dof> ls;
  Vector<Scalar, dst_dof> ld;
  for (int i = 0; i < src_dof; ++i) ls[i] = src_.length(i);
  for (int i = 0; i < dst_dof; ++i) ld[i] = dst_.length(i);
  w.write_matrix(ls).write_matrix(ld);
  w.write_matrix(ts_.params()).write_matrix(tsi_.params()).write_matrix(ta_.params()).write_matrix(tai_.params());
  save_container(path, file_kind, shape_tag(), w.bytes());
}

template <class SrcArm, class DstArm, int Hidden>
Mapping<SrcArm, DstArm, Hidden> Mapping<SrcArm, DstArm, Hidden>::load(const std::filesystem::path& path) {
  const Bytes payload = detail::load_checked_container(path, file_kind, shape_tag(), "mapping written");
  try {
    ByteReader r(payload);
    const auto count = r.read<std::uint64_t>("config entry count");
    if (count > 1024) throw FormatError(concat("corrupt data: ", count, " config entries"));
    KeyValues kv;
    for (std::uint64_t i = 0; i < count; ++i) {
      std::string k = r.read_string("config key");
      std::string v = r.read_string("config value");
      kv.emplace_back(std::move(k), std::move(v));
    }
    Config cfg;
    try {
      from_key_values(cfg, kv);
      cfg.validate();
    } catch (const std::invalid_argument& e) {
      throw FormatError(concat("corrupt data: config: ", e.what()));
    }
    const auto ls = r.read_matrix<Vector<Scalar, src_dof>>("source link lengths");
    const auto ld = r.read_matrix<Vector<Scalar, dst_dof>>("target link lengths");
    if (!ls.allFinite() || !ld.allFinite() || (ls.array() <= Scalar(0)).any() || (ld.array() <= Scalar(0)).any())
      throw FormatError("corrupt data: link lengths must be finite and > 0");
    std::array<Scalar, src_dof> as;
    std::array<Scalar, dst_dof> ad;
    for (int i = 0; i < src_dof; ++i) as[std::size_t(i)] = ls[i];
    for (int i = 0; i < dst_dof; ++i) ad[std::size_t(i)] = ld[i];
    Mapping m(SrcArm(as), DstArm(ad), cfg);
    read_params(r, m.ts_, "T_s parameters");
    read_params(r, m.tsi_, "T_s^-1 parameters");
    read_params(r, m.ta_, "T_a parameters");
    read_params(r, m.tai_, "T_a^-1 parameters");
    r.expect_end("the mapping");
    return m;
  } catch (const FormatError& e) {
    throw FormatError(concat(path.string(), ": ", e.what()));
  }
}

template <class SrcArm, class DstArm, int Hidden>
std::vector<double> Mapping<SrcArm, DstArm, Hidden>::train_from(std::uint64_t seed, const Batch& all, Index& steps) {
  initialize(seed);
  const Index n = all.size();
  const Index bs = std::min<Index>(config_.batch_size, n);
  const Index per_epoch = std::max<Index>(1, n / bs);
  const Index total = per_epoch * config_.epochs;
  typename Adam<Scalar>::Config ac;
  ac.lr = Scalar(config_.learning_rate);
  Adam<Scalar> o0(JointNet::num_params, ac), o1(JointInverseNet::num_params, ac), o2(ActionNet::num_params, ac),
      o3(ActionInverseNet::num_params, ac);
  std::vector<Index> order(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) order[std::size_t(i)] = i;
  Rng shuffle_rng(derive_seed(seed, 2)), sample_rng(derive_seed(seed, 3));
  const Index ks = config_.kinematic_samples;
  Batch batch;
  batch.resize(bs + ks);
  batch.pair_mask.tail(ks).setZero();
  batch.action_mask.tail(ks).setOnes();
  std::vector<double> history;
  Index step = 0;
  for (int epoch = 0; epoch < config_.epochs; ++epoch) {
    for (Index i = n - 1; i > 0; --i) std::swap(order[std::size_t(i)], order[shuffle_rng.below(std::uint64_t(i + 1))]);
    double sum = 0;
    for (Index k = 0; k < per_epoch; ++k, ++step) {
      for (Index c = 0; c < bs; ++c) {
        const Index j = order[std::size_t(k * bs + c)];
        batch.src_joints.col(c) = all.src_joints.col(j);
        batch.dst_joints.col(c) = all.dst_joints.col(j);
        batch.src_actions.col(c) = all.src_actions.col(j);
        batch.dst_actions.col(c) = all.dst_actions.col(j);
        batch.action_mask[c] = all.action_mask[j];
      }
      for (Index c = bs; c < bs + ks; ++c) {
        for (int i = 0; i < src_dof; ++i) batch.src_joints(i, c) = sample_rng.uniform(Scalar(-1), Scalar(1));
        for (int i = 0; i < dst_dof; ++i) batch.dst_joints(i, c) = sample_rng.uniform(Scalar(-1), Scalar(1));
        for (int i = 0; i < src_dof; ++i) batch.src_actions(i, c) = sample_rng.uniform(Scalar(-1), Scalar(1));
        for (int i = 0; i < dst_dof; ++i) batch.dst_actions(i, c) = sample_rng.uniform(Scalar(-1), Scalar(1));
      }
      const double loss = loss_and_gradient(batch);
      if (!std::isfinite(loss))
        throw NumericalError(concat("Mapping::fit: non-finite loss ", loss, " at epoch ", epoch, ", step ", step));
      sum += loss;
      const double frac = total > 1 ? double(step) / double(total - 1) : 0.0;
      const Scalar lr = Scalar(config_.learning_rate * (1.0 - (1.0 - config_.final_lr_fraction) * frac));
      apply(o0, ts_, lr);
      apply(o1, tsi_, lr);
      apply(o2, ta_, lr);
      apply(o3, tai_, lr);
    }
    history.push_back(sum / double(per_epoch));
  }
  steps = step;
  return history;
}

template <class SrcArm, class DstArm, int Hidden>
double Mapping<SrcArm, DstArm, Hidden>::evaluate_loss(const Batch& b, bool grad) {
  constexpr int N = src_dof, M = dst_dof;
  const Index B = b.size();
  require(B > 0, "Mapping::loss: batch size", B, "must be > 0");
  require(b.action_mask.size() == B && b.pair_mask.size() == B, "Mapping::loss: mask sizes",
          concat(b.action_mask.size(), ",", b.pair_mask.size()), concat("must equal the batch size ", B));
  const Scalar pi = pi_v<Scalar>, inv_rs = Scalar(1) / src_.reach(), inv_rd = Scalar(1) / dst_.reach();
  const double wp = config_.w_pair, wc = config_.w_cycle, wk = config_.w_kinematic;
  // Pair and cycle terms: means over the P aligned pairs; kinematic terms: over all B columns.
  const Scalar P = std::max(Scalar(1), b.pair_mask.sum());
  const Scalar sp = Scalar(2) / P;          // d/dr of (1/P) |r|^2 is (2/P) r
  const Scalar sc = Scalar(2) / Scalar(B);
  if (grad) {
    ts_.zero_grad();
    tsi_.zero_grad();
    ta_.zero_grad();
    tai_.zero_grad();
  }
  double L = 0;

  // ---- joints: [T_s(s') | T_s(T_s^-1(s))] and [T_s^-1(s) | T_s^-1(T_s(s'))] -------------------
  // The first outputs come from copies of the networks, so that each network's own batched
  // pass always has 2B columns (its workspace is then never resized).
  pre_ts_.params() = ts_.params();
  pre_tsi_.params() = tsi_.params();
  pre_ta_.params() = ta_.params();
  pre_tai_.params() = tai_.params();
  y1_ = wrapped(pre_ts_.forward(b.dst_joints));   // T_s(s'), wrapped as map_joints does
  y2_ = wrapped(pre_tsi_.forward(b.src_joints));  // T_s^-1(s)
  in_s_.resize(M, 2 * B);
  in_s_ << b.dst_joints, y2_;
  in_si_.resize(N, 2 * B);
  in_si_ << b.src_joints, y1_;
  const auto& out_s = ts_.forward(in_s_);     // [y1 | z2]
  const auto& out_si = tsi_.forward(in_si_);  // [y2 | z1]
  g_s_.setZero(N, 2 * B);
  g_si_.setZero(M, 2 * B);
  {
    // Joint residuals are angle differences: wrapped to [-1, 1) (normalised units).
    // Masked by pair_mask (0 or 1, so r * p * p = r * p in the gradients).
    const auto& pm = b.pair_mask;
    const auto r1 = (wrapped(out_s.leftCols(B) - b.src_joints).array().rowwise() * pm).matrix().eval();
    const auto r2 = (wrapped(out_si.leftCols(B) - b.dst_joints).array().rowwise() * pm).matrix().eval();
    const auto c2 = (wrapped(out_s.rightCols(B) - b.src_joints).array().rowwise() * pm).matrix().eval();
    const auto c1 = (wrapped(out_si.rightCols(B) - b.dst_joints).array().rowwise() * pm).matrix().eval();
    L += wp * double(r1.squaredNorm() + r2.squaredNorm()) / double(P) +
         wc * double(c1.squaredNorm() + c2.squaredNorm()) / double(P);
    g_s_.leftCols(B) = Scalar(wp) * sp * r1;
    g_si_.leftCols(B) = Scalar(wp) * sp * r2;
    g_s_.rightCols(B) = Scalar(wc) * sp * c2;
    g_si_.rightCols(B) = Scalar(wc) * sp * c1;
    if (wk > 0) {
      for (Index c = 0; c < B; ++c) {
        const typename SrcArm::Configuration qs = y1_.col(c) * pi;
        const typename DstArm::Configuration qd = b.dst_joints.col(c) * pi;
        const Vector<Scalar, 2> e = src_.end_effector(qs) * inv_rs - dst_.end_effector(qd) * inv_rd;
        L += wk * e.squaredNorm() / double(B);
        g_s_.col(c) += Scalar(wk) * sc * (pi * inv_rs) * (src_.jacobian(qs).transpose() * e);
        const typename DstArm::Configuration qd2 = y2_.col(c) * pi;
        const typename SrcArm::Configuration qs2 = b.src_joints.col(c) * pi;
        const Vector<Scalar, 2> e2 = dst_.end_effector(qd2) * inv_rd - src_.end_effector(qs2) * inv_rs;
        L += wk * e2.squaredNorm() / double(B);
        g_si_.col(c) += Scalar(wk) * sc * (pi * inv_rd) * (dst_.jacobian(qd2).transpose() * e2);
      }
    }
  }

  // ---- actions --------------------------------------------------------------------------------
  const bool cond = config_.conditioned_action;
  in_a_.resize(N + M, 2 * B);
  in_ai_.resize(M + N, 2 * B);
  in_a_.topLeftCorner(N, B) = b.src_actions;
  in_ai_.topLeftCorner(M, B) = b.dst_actions;
  if (cond) {
    in_a_.bottomLeftCorner(M, B) = b.dst_joints;
    in_a_.bottomRightCorner(M, B) = b.dst_joints;
    in_ai_.bottomLeftCorner(N, B) = b.src_joints;
    in_ai_.bottomRightCorner(N, B) = b.src_joints;
  } else {
    in_a_.bottomRows(M).setZero();
    in_ai_.bottomRows(N).setZero();
  }
  u1_ = pre_ta_.forward(in_a_.leftCols(B));    // T_a(a, s')
  u2_ = pre_tai_.forward(in_ai_.leftCols(B));  // T_a^-1(a', s)
  in_a_.topRightCorner(N, B) = u2_;
  in_ai_.topRightCorner(M, B) = u1_;
  const auto& out_a = ta_.forward(in_a_);    // [u1 | v2]
  const auto& out_ai = tai_.forward(in_ai_); // [u2 | v1]
  g_a_.setZero(M, 2 * B);
  g_ai_.setZero(N, 2 * B);
  {
    const auto pam = (b.action_mask * b.pair_mask).eval();
    const auto r1 = ((out_a.leftCols(B) - b.dst_actions).array().rowwise() * pam).matrix().eval();
    const auto r2 = ((out_ai.leftCols(B) - b.src_actions).array().rowwise() * pam).matrix().eval();
    const auto c1 = ((out_ai.rightCols(B) - b.src_actions).array().rowwise() * b.pair_mask).matrix().eval();
    const auto c2 = ((out_a.rightCols(B) - b.dst_actions).array().rowwise() * b.pair_mask).matrix().eval();
    L += wp * double(r1.squaredNorm() + r2.squaredNorm()) / double(P) +
         wc * double(c1.squaredNorm() + c2.squaredNorm()) / double(P);
    g_a_.leftCols(B) = Scalar(wp) * sp * r1;  // the masks are 0 or 1: r * m * m = r * m
    g_ai_.leftCols(B) = Scalar(wp) * sp * r2;
    g_a_.rightCols(B) = Scalar(wc) * sp * c2;
    g_ai_.rightCols(B) = Scalar(wc) * sp * c1;
    if (wk > 0) {
      // T_a at target joints s' meets the source arm at T_s(s') (as in a Transferred policy),
      // T_a^-1 at source joints s meets the target arm at T_s^-1(s); the gradient also flows
      // through those Jacobians' arguments into T_s and T_s^-1.
      for (Index c = 0; c < B; ++c) {
        if (b.action_mask[c] == Scalar(0)) continue;
        const typename SrcArm::Configuration qs = b.src_joints.col(c) * pi, qs_map = y1_.col(c) * pi;
        const typename DstArm::Configuration qd = b.dst_joints.col(c) * pi, qd_map = y2_.col(c) * pi;
        const Vector<Scalar, src_dof> a = b.src_actions.col(c);
        const Vector<Scalar, dst_dof> ad = b.dst_actions.col(c);
        const typename DstArm::Jacobian Jd = dst_.jacobian(qd);
        const typename SrcArm::Jacobian Js = src_.jacobian(qs);
        const Vector<Scalar, 2> e = Jd * u1_.col(c) * inv_rd - src_.jacobian(qs_map) * a * inv_rs;
        const Vector<Scalar, 2> e2 = Js * u2_.col(c) * inv_rs - dst_.jacobian(qd_map) * ad * inv_rd;
        L += wk * (e.squaredNorm() + e2.squaredNorm()) / double(B);
        g_a_.col(c) += Scalar(wk) * sc * inv_rd * (Jd.transpose() * e);
        g_ai_.col(c) += Scalar(wk) * sc * inv_rs * (Js.transpose() * e2);
        g_s_.col(c) -= Scalar(wk) * sc * (pi * inv_rs) * (detail::jacobian_action_derivative(src_, qs_map, a).transpose() * e);
        g_si_.col(c) -= Scalar(wk) * sc * (pi * inv_rd) * (detail::jacobian_action_derivative(dst_, qd_map, ad).transpose() * e2);
      }
    }
  }
  if (grad) {  // joints (after the action terms, which add to the T_s and T_s^-1 output gradients)
    // T_s^-1 on its cycle half first: its input gradient there flows into T_s's first half.
    tmp_si_.setZero(M, 2 * B);
    tmp_si_.rightCols(B) = g_si_.rightCols(B);
    const auto& dsi = tsi_.backward(tmp_si_);
    g_s_.leftCols(B) += dsi.rightCols(B);
    const auto& ds = ts_.backward(g_s_);
    tmp_si_.leftCols(B) = g_si_.leftCols(B) + ds.rightCols(B);
    tmp_si_.rightCols(B).setZero();
    tsi_.backward(tmp_si_);
  }
  if (grad) {
    tmp_ai_.setZero(N, 2 * B);
    tmp_ai_.rightCols(B) = g_ai_.rightCols(B);
    const auto& dai = tai_.backward(tmp_ai_);
    g_a_.leftCols(B) += dai.topRightCorner(M, B);
    const auto& da = ta_.backward(g_a_);
    tmp_ai_.leftCols(B) = g_ai_.leftCols(B) + da.topRightCorner(N, B);
    tmp_ai_.rightCols(B).setZero();
    tai_.backward(tmp_ai_);
  }
  return L;
}

static_assert(InvertibleArmMapping<Mapping<PlanarArm<2>, PlanarArm<3>>>);

}  // namespace armxfer
