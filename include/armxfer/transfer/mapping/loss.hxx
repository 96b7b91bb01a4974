#pragma once
/// @file
/// @brief The loss of a learned `Mapping` and its gradient: `Mapping::evaluate_loss`, the
/// definition behind `loss` and `loss_and_gradient`, with its hand-written backward pass.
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
#include <armxfer/transfer/mapping/model.hpp>

#include <algorithm>
#include <cmath>

namespace armxfer {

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
  y1_ = kinematics::wrap_normalized(pre_ts_.forward(b.dst_joints));   // T_s(s'), wrapped as map_joints does
  y2_ = kinematics::wrap_normalized(pre_tsi_.forward(b.src_joints));  // T_s^-1(s)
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
    const auto r1 = (kinematics::wrap_normalized(out_s.leftCols(B) - b.src_joints).array().rowwise() * pm).matrix().eval();
    const auto r2 = (kinematics::wrap_normalized(out_si.leftCols(B) - b.dst_joints).array().rowwise() * pm).matrix().eval();
    const auto c2 = (kinematics::wrap_normalized(out_s.rightCols(B) - b.src_joints).array().rowwise() * pm).matrix().eval();
    const auto c1 = (kinematics::wrap_normalized(out_si.rightCols(B) - b.dst_joints).array().rowwise() * pm).matrix().eval();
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
        g_s_.col(c) -= Scalar(wk) * sc * (pi * inv_rs) * (src_.jacobian_action_derivative(qs_map, a).transpose() * e);
        g_si_.col(c) -= Scalar(wk) * sc * (pi * inv_rd) * (dst_.jacobian_action_derivative(qd_map, ad).transpose() * e2);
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

}  // namespace armxfer
