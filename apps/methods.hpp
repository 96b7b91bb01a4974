#pragma once
// The methods the study compares, as one table (`method_table`): a method is one entry, with its
// name, its label, how it transfers (which mapping, built how) and whether it uses the recorded
// aligned pairs. A new learned mapping is one more entry; `Study` takes the table as an argument.
#include "study_config.hpp"

#include <armxfer/transfer/alignment.hpp>
#include <armxfer/transfer/mapping/config.hpp>

#include <array>
#include <string>
#include <cstdint>
#include <string_view>

namespace armxfer::study {

/// A method's number. It is part of the method's fine-tuning seed (`derive_seed(seed, 500 + id)`),
/// so a method keeps its number; the named ones are the table's.
enum class Method : int { scratch, random, naive, time, dtw, kinematic, analytic, unn };

/// How a method acts on the target arm.
enum class MappingKind {
  none,      ///< No transfer: a baseline (PPO from scratch, the random policy).
  naive,     ///< The source policy through `NaiveMapping`.
  analytic,  ///< The source policy through `AnalyticMapping`.
  learned,   ///< The source policy through a `Mapping` fitted on the aligned Reach pairs.
  unn,       ///< The UNN baseline's own pipeline (study_unn.hpp).
};

/// One method of the study.
struct MethodSpec {
  Method id;                ///< Its number (see `Method`).
  std::string_view name;    ///< In stage names (`map-<name>`, `xfer-push-<name>`) and in summary.json.
  std::string_view label;   ///< In the report.
  MappingKind mapping;      ///< How it acts on the target arm.
  Alignment alignment = Alignment::time;  ///< Learned: how the aligned pairs it is fitted on are paired.
  /// Learned: its settings over the study's shared `MappingConfig`, in which the variant fields
  /// (`conditioned_action`, `w_kinematic`, `kinematic_samples`, `refine_iterations`,
  /// `refine_action`) start as in `MappingConfig::pair_cycle()`.
  void (*configure)(MappingConfig&, const StudyConfig&) = nullptr;

  /// A mapping fitted on the aligned pairs (a `map-<name>` stage of its own).
  [[nodiscard]] constexpr bool learned() const noexcept { return mapping == MappingKind::learned; }
  /// Evaluated zero-shot and fine-tuned on the target through a mapping.
  [[nodiscard]] constexpr bool transfers() const noexcept {
    return mapping == MappingKind::naive || mapping == MappingKind::analytic || mapping == MappingKind::learned;
  }
  /// In the report's transfer tables: the mappings, then UNN.
  [[nodiscard]] constexpr bool reported() const noexcept { return transfers() || mapping == MappingKind::unn; }
  /// Uses the recorded aligned Reach pairs (their target steps count in its time to threshold).
  [[nodiscard]] constexpr bool uses_alignment_data() const noexcept {
    return mapping == MappingKind::learned || mapping == MappingKind::unn;
  }
};

/// The kinematic variant: the kinematic-consistency loss, `T_a` conditioned on the target joints,
/// and the two inference-time corrections, as `StudyConfig` sets them (by default as the preset
/// `MappingConfig::kinematic()`).
inline void kinematic_variant_settings(MappingConfig& c, const StudyConfig& s) {
  c.conditioned_action = true;
  c.w_kinematic = s.kinematic_weight;
  c.kinematic_samples = s.kinematic_weight > 0 ? s.kinematic_samples : 0;
  c.refine_iterations = s.refine_iterations;
  c.refine_action = s.refine_action;
}

/// The fit settings of learned method `ms`: `shared` (the study's epochs, restarts and the user's
/// `--set mapping.*`), the variant fields of `MappingConfig::pair_cycle()`, then the method's own
/// (`MethodSpec::configure`), with `seed`.
[[nodiscard]] inline MappingConfig method_mapping_config(const MethodSpec& ms, MappingConfig shared,
                                                         const StudyConfig& s, std::uint64_t seed) {
  constexpr MappingConfig base = MappingConfig::pair_cycle();
  shared.seed = seed;
  shared.conditioned_action = base.conditioned_action;
  shared.w_kinematic = base.w_kinematic;
  shared.kinematic_samples = base.kinematic_samples;
  shared.refine_iterations = base.refine_iterations;
  shared.refine_action = base.refine_action;
  if (ms.configure) ms.configure(shared, s);
  return shared;
}

/// The study's methods, in report order.
inline constexpr std::array<MethodSpec, 8> method_table{{
    {Method::scratch, "scratch", "PPO from scratch", MappingKind::none},
    {Method::random, "random", "random policy", MappingKind::none},
    {Method::naive, "naive", "naive (copy joints)", MappingKind::naive},
    {Method::time, "time", "time-aligned, pair + cycle (report)", MappingKind::learned, Alignment::time},
    {Method::dtw, "dtw", "DTW-aligned, pair + cycle", MappingKind::learned, Alignment::dtw},
    {Method::kinematic, "kinematic", "time-aligned + kinematic + conditioned T_a", MappingKind::learned,
     Alignment::time, kinematic_variant_settings},
    {Method::analytic, "analytic", "analytic oracle", MappingKind::analytic},
    {Method::unn, "unn", "UNN: aligned target modules + frozen source task module", MappingKind::unn},
}};

/// The entry of `method_table` for `m`.
[[nodiscard]] constexpr const MethodSpec& method_spec(Method m) {
  for (const MethodSpec& s : method_table)
    if (s.id == m) return s;
  throw std::invalid_argument("method_spec: not a method of method_table");
}

/// The name of a method of `method_table`.
[[nodiscard]] inline std::string method_name(Method m) { return std::string(method_spec(m).name); }
/// The label of a method of `method_table`.
[[nodiscard]] inline std::string method_label(Method m) { return std::string(method_spec(m).label); }

}  // namespace armxfer::study
