#pragma once
/// @file
/// @brief The settings and the results of fitting a learned `Mapping`: `MappingConfig` (reflected),
/// `MappingErrors` (the errors of a mapping on aligned pairs) and `MappingReport` (what a fit did).
#include <armxfer/core/error.hpp>
#include <armxfer/core/reflect.hpp>
#include <armxfer/core/types.hpp>

#include <boost/hana/adapt_struct.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <vector>

namespace armxfer {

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
  /// shortens the displacement least (`kinematics::null_space_box_fit`; a free joint at a limit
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

  /// The preset `pair-cycle`, the source report's method (the study's `time` and `dtw`): pair and
  /// cycle terms only, `T_a` from the source action alone, no inference-time correction; the best
  /// of 8 fits of 40 epochs.
  [[nodiscard]] static constexpr MappingConfig pair_cycle() noexcept {
    MappingConfig c;
    c.epochs = 40;
    c.restarts = 8;
    c.conditioned_action = false;
    return c;
  }
  /// The preset `kinematic`, the best configuration the study has measured (its `kinematic`
  /// method): `pair_cycle()` plus the kinematic-consistency terms (weight 100, 1024 drawn joints
  /// and actions per batch), `T_a` conditioned on the target joints, and at inference 2 IK
  /// refinement iterations of `T_s` and the refined `T_a`.
  [[nodiscard]] static constexpr MappingConfig kinematic() noexcept {
    MappingConfig c = pair_cycle();
    c.w_kinematic = 100.0;
    c.kinematic_samples = 1024;
    c.conditioned_action = true;
    c.refine_iterations = 2;
    c.refine_action = true;
    return c;
  }
  /// The names `preset` accepts.
  static constexpr std::array<std::string_view, 2> preset_names{"kinematic", "pair-cycle"};
  /// The preset called `name` (`preset_names`); throws `std::invalid_argument` naming it and the
  /// presets there are.
  [[nodiscard]] static MappingConfig preset(std::string_view name) {
    if (name == "kinematic") return kinematic();
    if (name == "pair-cycle") return pair_cycle();
    throw std::invalid_argument(concat("mapping preset \"", name, "\": must be kinematic or pair-cycle"));
  }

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

}  // namespace armxfer
