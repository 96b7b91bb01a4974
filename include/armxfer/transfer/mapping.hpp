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
#include <armxfer/transfer/mapping/config.hpp>
#include <armxfer/transfer/mapping/measure.hpp>
#include <armxfer/transfer/mapping/model.hpp>
#include <armxfer/transfer/mapping/fit.hxx>
#include <armxfer/transfer/mapping/file.hxx>
#include <armxfer/transfer/mapping/loss.hxx>

namespace armxfer {

static_assert(InvertibleArmMapping<Mapping<PlanarArm<2>, PlanarArm<3>>>);
static_assert(DifferentiableArmMapping<Mapping<PlanarArm<2>, PlanarArm<3>>>);

}  // namespace armxfer
