#pragma once
// The study's configuration, `StudyConfig` (reflected: `--set study.<field>=<value>`).
#include <armxfer/core/error.hpp>
#include <armxfer/core/reflect.hpp>
#include <armxfer/rl/ppo_config.hpp>
#include <armxfer/transfer/mapping/config.hpp>

#include <boost/hana/adapt_struct.hpp>

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

namespace armxfer::study {

/// The target tasks the study transfers to, each with its own stages and report section.
enum class StudyTask : int { reach, push };
/// Every study task, in stage order.
inline constexpr std::array<StudyTask, 2> study_tasks{StudyTask::reach, StudyTask::push};
/// The task's name, as in stage names and files (`Task<Tag>::name`).
constexpr std::string_view task_name(StudyTask t) noexcept { return t == StudyTask::reach ? "reach" : "push"; }

/// The study's configuration (reflected: `--set study.<field>=<value>`).
struct StudyConfig {
  int seeds = 5;                 ///< Seeds; every method runs on each.
  std::uint64_t first_seed = 1;  ///< Seeds are first_seed, first_seed + 1, ...
  int workers = 2;               ///< Stages run in parallel (one thread each).
  // Budgets, in environment steps. The PPO budgets follow the plateau rule
  // (scripts/plateau_budgets.py; docs/experiments.md, "Budgets by the plateau rule").
  std::int64_t reach_steps = 6'000'000;          ///< PPO on source Reach and on target Reach (the Reach scratch baseline).
  std::int64_t record_reach_steps = 2'000'000;   ///< PPO on target Reach for the policy that records the aligned episodes (counted in time to threshold; equal to reach_steps: the Reach baseline records).
  std::int64_t src_push_steps = 40'000'000;      ///< PPO on source Push.
  std::int64_t scratch_push_steps = 18'000'000;  ///< PPO from scratch on target Push: the baseline.
  std::int64_t finetune_push_steps = 2'000'000;  ///< Fine-tuning on target Push, per method.
  std::int64_t finetune_reach_steps = 300'000;   ///< Fine-tuning on target Reach, per method.
  int eval_points = 16;                          ///< Evaluations per learning curve, evenly spaced (plus the one at step 0).
  int eval_episodes = 100;                       ///< Episodes per evaluation.
  std::uint64_t eval_seed = 12345;               ///< Base seed of every evaluation (same episodes for all methods).
  int record_episodes = 200;                     ///< Aligned Reach episodes recorded per seed.
  bool unn = true;                               ///< Train, transfer and report the UNN baseline (off: its stages and rows are left out).
  // The learned mappings; the defaults are those of MappingConfig::kinematic().
  int mapping_epochs = MappingConfig::kinematic().epochs;        ///< Epochs of each mapping fit.
  int mapping_restarts = MappingConfig::kinematic().restarts;    ///< Fits per learned mapping; the one whose T_s fits its held-out pairs best is kept.
  double kinematic_weight = MappingConfig::kinematic().w_kinematic;      ///< mapping.w_kinematic of the kinematic method.
  int kinematic_samples = MappingConfig::kinematic().kinematic_samples;  ///< mapping.kinematic_samples of the kinematic method (drawn joints and actions per batch).
  int refine_iterations = MappingConfig::kinematic().refine_iterations;  ///< mapping.refine_iterations of the kinematic method (IK steps on T_s at inference).
  bool refine_action = MappingConfig::kinematic().refine_action;        ///< mapping.refine_action of the kinematic method (T_a corrected at inference).
  // Fine-tuning through a mapping.
  bool freeze_source = false;              ///< Keep the source policy network fixed.
  double finetune_learning_rate = 1e-4;    ///< Adam step size (ppo.learning_rate is the scratch runs').
  int finetune_critic_warmup = 3;          ///< First PPO iterations that train only the fresh critic.
  bool finetune_freeze_mapping = true;     ///< Keep a learned mapping's networks fixed.

  /// A step budget: its key, its value, and whether its stages fine-tune (their PPO iteration is
  /// the fine-tuning configuration's).
  struct Budget {
    const char* key;
    std::int64_t steps;
    bool finetune;
  };
  [[nodiscard]] std::array<Budget, 6> budgets() const {
    return {{{"study.reach_steps", reach_steps, false},
             {"study.record_reach_steps", record_reach_steps, false},
             {"study.src_push_steps", src_push_steps, false},
             {"study.scratch_push_steps", scratch_push_steps, false},
             {"study.finetune_push_steps", finetune_push_steps, true},
             {"study.finetune_reach_steps", finetune_reach_steps, true}}};
  }

  /// Whether the Reach scratch baseline is also the policy that records the aligned episodes.
  [[nodiscard]] bool baseline_records() const noexcept { return record_reach_steps == reach_steps; }

  void validate() const {
    require(seeds >= 1 && seeds <= 64, "study.seeds", seeds, "must be in [1, 64]");
    require(workers >= 1 && workers <= 64, "study.workers", workers, "must be in [1, 64]");
    for (const Budget& b : budgets()) require(b.steps > 0, b.key, b.steps, "must be > 0");
    require(eval_points >= 1, "study.eval_points", eval_points, "must be >= 1");
    require(eval_episodes >= 1, "study.eval_episodes", eval_episodes, "must be >= 1");
    require(record_episodes >= 2, "study.record_episodes", record_episodes, "must be >= 2 (train/validation split)");
    require(mapping_epochs >= 1, "study.mapping_epochs", mapping_epochs, "must be >= 1");
    require(mapping_restarts >= 1 && mapping_restarts <= 64, "study.mapping_restarts", mapping_restarts, "must be in [1, 64]");
    require_non_negative("study.kinematic_weight", kinematic_weight);
    require(kinematic_samples >= 0 && kinematic_samples <= 65536, "study.kinematic_samples", kinematic_samples,
            "must be in [0, 65536]");
    require(refine_iterations >= 0 && refine_iterations <= 100, "study.refine_iterations", refine_iterations,
            "must be in [0, 100]");
    require_positive("study.finetune_learning_rate", finetune_learning_rate);
    require(finetune_critic_warmup >= 0, "study.finetune_critic_warmup", finetune_critic_warmup, "must be >= 0");
  }

  /// The `--quick` configuration: 2 seeds and small budgets (a smoke run, not a result).
  static StudyConfig quick() {
    StudyConfig c;
    c.seeds = 2;
    c.reach_steps = 1'000'000;
    c.record_reach_steps = 1'000'000;  // the Reach baseline records
    c.src_push_steps = 2'000'000;
    c.scratch_push_steps = 2'000'000;
    c.finetune_push_steps = 400'000;
    c.finetune_reach_steps = 200'000;
    c.eval_points = 4;
    c.eval_episodes = 50;
    c.record_episodes = 60;
    c.mapping_epochs = 15;
    c.mapping_restarts = 2;
    c.finetune_critic_warmup = 10;  // 10 x 4096 steps at quick_ppo()'s batch
    return c;
  }

  /// The `--quick` PPO settings: the library defaults (`PPOConfig{}`, which every other run of the
  /// study uses) with 64-step rollouts and 4 epochs, a quarter of the default batch, so the smoke
  /// run stays within 2 minutes.
  static PPOConfig quick_ppo() {
    PPOConfig p;
    p.n_steps = 64;
    p.epochs = 4;
    return p;
  }

  /// Fine-tuning budget (target env steps) of each transfer method on task `t`.
  [[nodiscard]] std::int64_t finetune_steps(StudyTask t) const noexcept {
    return t == StudyTask::reach ? finetune_reach_steps : finetune_push_steps;
  }
  /// Budget of the scratch baseline on task `t` (Reach's is the target Reach policy's).
  [[nodiscard]] std::int64_t scratch_steps(StudyTask t) const noexcept {
    return t == StudyTask::reach ? reach_steps : scratch_push_steps;
  }
};

}  // namespace armxfer::study

BOOST_HANA_ADAPT_STRUCT(armxfer::study::StudyConfig, seeds, first_seed, workers, reach_steps, record_reach_steps,
                        src_push_steps,
                        scratch_push_steps, finetune_push_steps, finetune_reach_steps, eval_points, eval_episodes,
                        eval_seed, record_episodes, unn, mapping_epochs, mapping_restarts, kinematic_weight, kinematic_samples, refine_iterations, refine_action, freeze_source,
                        finetune_learning_rate, finetune_critic_warmup, finetune_freeze_mapping);
