#pragma once
// `armxfer study`: the transfer study of the report, end to end, for a source arm N and a target
// arm M (docs/guide.md, "The transfer study"; docs/architecture.md, "A study, as data"). Every
// stage is cached (stages.hpp); the report is rebuilt from the stages on
// every run.
#include "cli.hpp"
#include "arm_lengths.hpp"
#include "methods.hpp"
#include "stages.hpp"
#include "study_config.hpp"
#include "study_unn.hpp"

#include <armxfer/eval/eval.hpp>
#include <armxfer/transfer/finetune.hpp>
#include <armxfer/transfer/transfer.hpp>

#include <boost/hana/adapt_struct.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <span>
#include <stdexcept>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace armxfer::study {

#ifndef ARMXFER_VERSION
#error "ARMXFER_VERSION (the project's version) is defined by apps/CMakeLists.txt"
#endif
/// The library's version, `project(armxfer VERSION ...)`: in the study's files and stage keys.
inline constexpr std::string_view library_version = ARMXFER_VERSION;
/// The revision of `MappingConfig::refine_action`'s algorithm, in the key of a map stage that
/// refines (and so of its transfer stages), so stages of an earlier revision are not reused:
/// 1 = the damped pseudo-inverse correction, 2 = with the null-space step that fits the box
/// (`kinematics::null_space_box_fit`), 3 = the damping factor squared in double before the
/// rounding to the mapping's scalar, as `AnalyticMapping` does (`kinematics::damped_normal`).
/// Stages that do not refine keep their keys.
inline constexpr int action_refinement_revision = 3;
/// The revision of the gradient through a fixed mapping's `T_a` in fine-tuning
/// (`TransferChainNet`), in the key of the transfer stages of the fixed mappings (naive,
/// analytic): 1 = central differences with step 1e-2, 2 = the mapping's Jacobian
/// (`DifferentiableArmMapping`).
inline constexpr int fixed_mapping_gradient_revision = 2;
/// The revision of the analytic mapping's target action on a tracked 2-joint target
/// (`Transferred::follows_branch`: N >= 3, M = 2), in the key of those pairs' analytic transfer
/// stages: 1 = `T_a`'s Jacobian form, 2 = `AnalyticMapping::map_action_on_branch`. The keys of the
/// other pairs, whose analytic transfer is unchanged, omit it.
inline constexpr int two_joint_target_revision = 2;
/// The revision of the checkpoint layout the stages write and read, in every stage key: 1 = one
/// environment state for every task, 2 = each task's own state (`Task<Tag>::State`), named in the
/// shape tag.
inline constexpr int checkpoint_revision = 2;

/// The `--set` keys whose values the study decides itself, per stage or per method, with what to
/// set instead: an override of one would be overwritten without a word, so it is refused.
inline constexpr std::array<std::pair<std::string_view, std::string_view>, 11> study_owned_keys{{
    {"ppo.total_timesteps", "each stage's budget is a study.*_steps setting"},
    {"ppo.seed", "each stage is seeded from its study seed (study.first_seed, study.seeds)"},
    {"ppo.threads", "each stage runs on one thread, study.workers of them at a time"},
    {"mapping.epochs", "set study.mapping_epochs"},
    {"mapping.restarts", "set study.mapping_restarts"},
    {"mapping.seed", "each fit is seeded from its study seed (study.first_seed, study.seeds)"},
    {"mapping.w_kinematic", "it is 0 for time and dtw; set study.kinematic_weight for kinematic"},
    {"mapping.kinematic_samples", "it is 0 for time and dtw; set study.kinematic_samples for kinematic"},
    {"mapping.conditioned_action", "only the kinematic mapping conditions T_a on the source state"},
    {"mapping.refine_iterations", "it is 0 for time and dtw; set study.refine_iterations for kinematic"},
    {"mapping.refine_action", "it is off for time and dtw; set study.refine_action for kinematic"},
}};

/// Whether the study decides `key` itself (`study_owned_keys`).
inline bool study_owns(std::string_view key) {
  return std::any_of(study_owned_keys.begin(), study_owned_keys.end(), [&](const auto& e) { return e.first == key; });
}

/// Everything the command line gives the study.
struct StudyArgs {
  std::string name = "default";
  std::filesystem::path out = "results";
  bool quick = false;
  bool quiet = false;
  bool plan = false;                   // print the stages and the resolved settings, run nothing
  std::vector<std::string> overrides;  // study.*, ppo.*, mapping.*
};

/// A uniformly random policy in [-1, 1]^A (the zero of the normalised score).
template <class E>
struct RandomPolicy {
  static constexpr int obs_dim = E::obs_dim;  ///< Observation size.
  static constexpr int act_dim = E::act_dim;  ///< Action size.
  mutable Rng rng;                            ///< Its stream.
  typename E::Action act(const typename E::Observation&) const {
    typename E::Action a;
    for (int i = 0; i < act_dim; ++i) a[i] = float(rng.uniform(-1.0, 1.0));
    return a;
  }
};

inline void save_eval(const std::filesystem::path& p, const EvalStats& s) {
  JsonWriter w(2);
  w.begin_object();
  cli::write_eval_fields(w, s).end_object();
  w.save(p);
}

inline void save_curve(const std::filesystem::path& p, const std::vector<CurvePoint>& pts) {
  CsvWriter c(curve_columns());
  for (const auto& q : pts)
    c.row(double(q.timesteps), 0.0, q.eval.success_rate, q.eval.mean_return, q.eval.mean_final_distance,
          q.eval.mean_length);
  c.save(p);
}

/// One seed's learning curve of one metric (curve.csv column).
inline Curve load_curve(const std::filesystem::path& p, const std::string& column, double step_offset = 0) {
  const CsvTable t = read_csv(p);
  const std::size_t s = t.column_index("timesteps"), v = t.column_index(column);
  Curve c;
  for (const auto& r : t.rows) {
    c.steps.push_back(r[s] + step_offset);
    c.values.push_back(r[v]);
  }
  return c;
}

/// The study for source arm N and target arm M.
template <int N, int M>
class Study {
 public:
  using SrcArm = PlanarArm<N>;
  using DstArm = PlanarArm<M>;
  template <class T>
  using Src = cli::Types<N, T>;
  template <class T>
  using Dst = cli::Types<M, T>;
  using Learned = Mapping<SrcArm, DstArm>;
  using Analytic = AnalyticMapping<SrcArm, DstArm>;
  /// Whether the analytic transfer keeps a 2-joint target to an elbow branch (its stage keys say so).
  static constexpr bool analytic_follows_branch =
      Transferred<typename Src<Task<Reach>>::Policy, Analytic>::follows_branch;
  using Naive = NaiveMapping<SrcArm, DstArm>;
  using Dataset = AlignedDataset<N, M>;

  /// The study of `a`, comparing the methods of `methods` (default: `method_table`). Throws
  /// `std::invalid_argument` for a bad override or a table with two entries of one name or number.
  explicit Study(const StudyArgs& a, std::span<const MethodSpec> methods = method_table)
      : args_(a), cfg_(a.quick ? StudyConfig::quick() : StudyConfig{}),
        ppo_(a.quick ? StudyConfig::quick_ppo() : PPOConfig{}), methods_(methods.begin(), methods.end()) {
    for (std::size_t i = 0; i < methods_.size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        require(methods_[i].name != methods_[j].name && methods_[i].id != methods_[j].id, "Study: method",
                methods_[i].name, concat("repeats the name or the number of method ", methods_[j].name));
    for (const auto& o : a.overrides) {
      const auto [key, value] = split_override(o);
      if (key == "arm.source.lengths" || key == "arm.target.lengths") continue;
      if (key.rfind("study.", 0) != 0 && key.rfind("ppo.", 0) != 0 && key.rfind("mapping.", 0) != 0)
        throw std::invalid_argument(concat("--set ", o, ": key must start with study., ppo., mapping. or be "
                                           "arm.source.lengths or arm.target.lengths"));
      for (const auto& [owned, instead] : study_owned_keys)
        if (key == owned)
          throw std::invalid_argument(concat("--set ", o, ": the study sets ", key, " itself: ", instead));
    }
    src_arm_ = cli::arm_from_overrides<N>("arm.source.lengths", a.overrides);
    dst_arm_ = cli::arm_from_overrides<M>("arm.target.lengths", a.overrides);
    apply_overrides(cfg_, "study", a.overrides);
    apply_overrides(ppo_, "ppo", a.overrides);
    apply_overrides(mapping_, "mapping", a.overrides);
    if (!cfg_.unn)
      std::erase_if(methods_, [](const MethodSpec& ms) { return ms.mapping == MappingKind::unn; });
    ppo_.threads = 1;  // one thread per stage; stages run in parallel
    cfg_.validate();
    ppo_.validate();
    // Every budget holds at least one PPO iteration of its stages' configuration.
    for (const auto& b : cfg_.budgets()) {
      const std::int64_t batch = ppo_config(b.steps, cfg_.first_seed, b.finetune).batch_size();
      require(b.steps >= batch, b.key, b.steps, concat("must be >= one PPO iteration (", batch, " steps)"));
    }
    mapping_.epochs = cfg_.mapping_epochs;
    mapping_.restarts = cfg_.mapping_restarts;
    mapping_.validate();
    dir_ = a.out / a.name;
    stages_ = dir_ / "stages";
  }

  int run() {
    namespace fs = std::filesystem;
    if (args_.plan) return print_plan();
    fs::create_directories(stages_);
    write_config();
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<StageTask> tasks;
    Progress prog;
    plan(tasks, prog);
    if (!args_.quiet)
      std::fprintf(stderr, "[study] %s: %d -> %d DoF, %d seeds, %zu stages (%d cached), %.1fM env steps to run, %d workers\n",
                   dir_.string().c_str(), N, M, cfg_.seeds, tasks.size(), cached_, double(prog.planned) / 1e6,
                   cfg_.workers);
    run_tasks(tasks, cfg_.workers, prog, args_.quiet);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report();
    JsonWriter w(2);
    w.begin_object().field("wall_seconds", wall).field("stages", int(tasks.size())).field("cached_stages", cached_)
        .field("env_steps_run", double(prog.steps.load())).end_object();
    w.save(dir_ / "timing.json");
    std::printf("study %s: %d -> %d DoF, %d seeds, %.0f s (%d of %zu stages cached) -> %s\n", args_.name.c_str(), N, M,
                cfg_.seeds, wall, cached_, tasks.size(), (dir_ / "report.html").string().c_str());
    return 0;
  }

  /// One stage of the plan.
  struct PlannedStage {
    std::string name;                ///< Its name, `stages/<name>-<key>/`.
    std::string key;                 ///< The hash of its configuration and its inputs' keys.
    bool cached = false;             ///< Whether it is already built.
    std::vector<std::string> after;  ///< The stages it waits for.
  };

  /// The stages of this run, in scheduling order, without running or writing anything;
  /// `planned_steps` (optional) receives the environment steps left to run.
  std::vector<PlannedStage> planned_stages(std::int64_t* planned_steps = nullptr) {
    std::vector<StageTask> tasks;
    Progress prog;
    plan(tasks, prog);
    std::vector<PlannedStage> out;
    for (const StageTask& t : tasks) {
      PlannedStage p{t.name, t.key, t.cached, {}};
      for (std::size_t d : t.deps) p.after.push_back(tasks[d].name);
      out.push_back(std::move(p));
    }
    if (planned_steps) *planned_steps = prog.planned;
    return out;
  }

 private:
  // ---- stage descriptions (keys) ------------------------------------------------------------

  /// The PPO configuration of a training stage (`finetune`: of a fine-tuning one).
  PPOConfig ppo_config(std::int64_t steps, std::uint64_t seed, bool finetune = false) const {
    PPOConfig c = ppo_;
    c.total_timesteps = steps;
    c.seed = seed;
    if (finetune) {
      c.learning_rate = cfg_.finetune_learning_rate;
      c.critic_warmup_iterations = cfg_.finetune_critic_warmup;
    }
    return c;
  }
  std::string ppo_text(std::int64_t steps, std::uint64_t seed, bool finetune = false) const {
    return ppo_text(ppo_config(steps, seed, finetune));
  }
  std::string ppo_text(const PPOConfig& c) const {
    return concat(to_text(c, "ppo"), "\neval_points=", cfg_.eval_points, " eval_episodes=", cfg_.eval_episodes,
                  " eval_seed=", cfg_.eval_seed);
  }
  /// A UNN stage's PPO configuration: as the others', without the observation normaliser (study_unn.hpp).
  PPOConfig unn_ppo_config(std::int64_t steps, std::uint64_t seed, bool finetune = false) const {
    PPOConfig c = ppo_config(steps, seed, finetune);
    c.normalize_obs = false;
    return c;
  }
  UnnAlignConfig unn_align_config(std::uint64_t seed) const {
    UnnAlignConfig c;
    c.seed = derive_seed(seed, 600);
    return c;
  }
  std::string seed_name(const char* what, int s) const { return concat(what, "-s", s); }

  struct SeedStages {
    Stage reach_src, reach_dst, record, push_src, push_scratch;
    Stage reach_rec;  // the target Reach policy that records: reach_dst when the budgets are equal
    Stage unn_reach_src, unn_push_src, unn_align;  // the UNN baseline (study_unn.hpp)
    std::map<Method, Stage> maps;                       // learned methods
    std::map<std::pair<StudyTask, Method>, Stage> transfers;  // (task, method)
  };

  /// A stage named `name` whose key hashes `text` after the versions; `one_arm`: the stage trains
  /// and evaluates on one arm only, which `text` names with `arm_text`, so its key omits the
  /// pair's sizes and studies of other pairs with that arm share it.
  Stage stage(const std::string& name, const std::string& text, bool one_arm = false) {
    const std::string description =
        concat("armxfer ", library_version, " dense_kernel_revision=", dense_kernel_revision,
               " checkpoint_revision=", checkpoint_revision, one_arm ? std::string() : concat(" N=", N, " M=", M), "\n", text);
    Stage st = make_stage(stages_, name, description);
    descriptions_[st.dir.string()] = description;
    return st;
  }

  /// The link lengths of the source arm (`source`) or of the target arm, in the key of every stage
  /// that trains or evaluates on that arm (the others carry them in their inputs' keys).
  std::string arm_text(bool source) const {
    return source ? concat("\nsource_lengths=", cli::arm_lengths_text(src_arm_))
                  : concat("\ntarget_lengths=", cli::arm_lengths_text(dst_arm_));
  }

  /// The entry of this study's table for `m`.
  const MethodSpec& spec(Method m) const {
    for (const MethodSpec& s : methods_)
      if (s.id == m) return s;
    throw std::invalid_argument(concat("Study: method ", int(m), " is not in the study's table"));
  }
  std::string name_of(Method m) const { return std::string(spec(m).name); }
  std::string label_of(Method m) const { return std::string(spec(m).label); }

  /// The fit settings of learned method `m` (`method_mapping_config`).
  MappingConfig mapping_config(Method m, std::uint64_t seed) const {
    return method_mapping_config(spec(m), mapping_, cfg_, seed);
  }

  // ---- planning -------------------------------------------------------------------------------

  void plan(std::vector<StageTask>& tasks, Progress& prog) {
    seeds_.clear();
    for (int k = 0; k < cfg_.seeds; ++k) {
      const int s = int(cfg_.first_seed) + k;
      SeedStages ss;
      ss.reach_src = stage(seed_name("reach-src", s), ppo_text(cfg_.reach_steps, std::uint64_t(s)) + arm_text(true), true);
      ss.reach_dst = stage(seed_name("reach-dst", s), ppo_text(cfg_.reach_steps, std::uint64_t(s)) + arm_text(false), true);
      ss.reach_rec = cfg_.baseline_records()
                         ? ss.reach_dst
                         : stage(seed_name("reach-rec", s),
                                 ppo_text(cfg_.record_reach_steps, std::uint64_t(s)) + arm_text(false), true);
      ss.record = stage(seed_name("record", s), concat("episodes=", cfg_.record_episodes, " seed=", s, "\n", ss.reach_src.key,
                                                       " ", ss.reach_rec.key));
      for (const MethodSpec& ms : methods_) {
        if (!ms.learned()) continue;
        const Method m = ms.id;
        const MappingConfig mc = mapping_config(m, std::uint64_t(s));
        ss.maps[m] = stage(seed_name(concat("map-", ms.name).c_str(), s),
                           concat(to_text(mc, "mapping"), "\nalign=", int(ms.alignment), "\n",
                                  mc.refine_action ? concat("action_refinement_revision=", action_refinement_revision, "\n")
                                                   : std::string(),
                                  ss.record.key));
      }
      ss.push_src = stage(seed_name("push-src", s), ppo_text(cfg_.src_push_steps, std::uint64_t(s)) + arm_text(true), true);
      ss.push_scratch =
          stage(seed_name("push-scratch", s), ppo_text(cfg_.scratch_push_steps, std::uint64_t(s)) + arm_text(false), true);
      for (const StudyTask task : study_tasks)
        for (const MethodSpec& ms : methods_) {
          if (!ms.transfers()) continue;
          const Method m = ms.id;
          const Stage& pol = task == StudyTask::reach ? ss.reach_src : ss.push_src;
          const bool learned = ms.learned();
          const std::string mk = learned ? ss.maps[m].key : std::string(ms.name);
          const std::int64_t steps = cfg_.finetune_steps(task);
          ss.transfers[{task, m}] =
              stage(seed_name(concat("xfer-", task_name(task), "-", ms.name).c_str(), s),
                    concat(ppo_text(steps, derive_seed(std::uint64_t(s), 500 + std::uint64_t(m)), true), "\nfreeze=",
                           cfg_.freeze_source,
                           // A fixed mapping (naive, analytic) has no networks to freeze.
                           learned ? concat(" freeze_mapping=", cfg_.finetune_freeze_mapping)
                                   : concat(" fixed_mapping_gradient_revision=", fixed_mapping_gradient_revision),
                           m == Method::analytic && analytic_follows_branch
                               ? concat(" two_joint_target_revision=", two_joint_target_revision)
                               : std::string(),
                           "\npolicy=", pol.key, " mapping=", mk, arm_text(false)));
        }
      if (cfg_.unn) {
        const auto seed = std::uint64_t(s);
        ss.unn_reach_src = stage(seed_name("unn-reach-src", s),
                                 concat("unn=StandardUnn\n", ppo_text(unn_ppo_config(cfg_.reach_steps, seed)), arm_text(true)));
        ss.unn_push_src = stage(seed_name("unn-push-src", s),
                                concat("unn=StandardUnn frozen=encoder,decoder\n",
                                       ppo_text(unn_ppo_config(cfg_.src_push_steps, seed)), "\nbases=", ss.unn_reach_src.key,
                                       arm_text(true)));
        ss.unn_align = stage(seed_name("unn-align", s), concat(to_text(unn_align_config(seed), "unn_align"), "\nsource=",
                                                               ss.unn_reach_src.key, " record=", ss.record.key));
        for (const StudyTask task : study_tasks) {
          const std::int64_t steps = cfg_.finetune_steps(task);
          ss.transfers[{task, Method::unn}] = stage(
              seed_name(concat("xfer-", task_name(task), "-unn").c_str(), s),
              concat(ppo_text(unn_ppo_config(steps, derive_seed(seed, 500 + std::uint64_t(Method::unn)), true)),
                     "\nfrozen=task_module\naligned=", ss.unn_align.key,
                     task == StudyTask::push ? " push=" + ss.unn_push_src.key : ""));
        }
      }
      seeds_.push_back(ss);
    }
    // Tasks, longest first within what is ready: scratch and source Push, then the Reach chain.
    cached_ = 0;
    auto add = [&](const Stage& st, std::vector<std::size_t> deps, std::int64_t steps, std::function<void()> fn) {
      const bool done = st.done();
      cached_ += done;
      if (!done) prog.planned += steps;
      tasks.push_back({st.name, std::move(deps), done ? std::function<void()>([] {}) : std::move(fn), done ? 0 : steps,
                       st.key, done});
      return tasks.size() - 1;
    };
    std::vector<std::size_t> push_src_idx, scratch_idx, unn_reach_idx, unn_push_idx;
    for (int k = 0; k < cfg_.seeds; ++k) {
      const SeedStages& ss = seeds_[std::size_t(k)];
      const auto seed = cfg_.first_seed + std::uint64_t(k);
      scratch_idx.push_back(add(ss.push_scratch, {}, cfg_.scratch_push_steps, [this, &ss, seed, &prog] {
        train_stage<Dst<Task<Push>>>(ss.push_scratch, dst_arm_, cfg_.scratch_push_steps, seed, prog);
      }));
      push_src_idx.push_back(add(ss.push_src, {}, cfg_.src_push_steps, [this, &ss, seed, &prog] {
        train_stage<Src<Task<Push>>>(ss.push_src, src_arm_, cfg_.src_push_steps, seed, prog);
      }));
    }
    for (int k = 0; k < cfg_.seeds && cfg_.unn; ++k) {
      const SeedStages& ss = seeds_[std::size_t(k)];
      const auto seed = cfg_.first_seed + std::uint64_t(k);
      unn_reach_idx.push_back(add(ss.unn_reach_src, {}, cfg_.reach_steps, [this, &ss, seed, &prog] {
        unn_stage(ss.unn_reach_src, unn_job(unn_ppo_config(cfg_.reach_steps, seed), ss, seed, prog),
                  [](const UnnStageJob& j) { unn_source_reach_stage<N, M>(j); });
      }));
      unn_push_idx.push_back(add(ss.unn_push_src, {unn_reach_idx.back()}, cfg_.src_push_steps, [this, &ss, seed, &prog] {
        unn_stage(ss.unn_push_src, unn_job(unn_ppo_config(cfg_.src_push_steps, seed), ss, seed, prog),
                  [](const UnnStageJob& j) { unn_source_push_stage<N, M>(j); });
      }));
    }
    for (int k = 0; k < cfg_.seeds; ++k) {
      const SeedStages& ss = seeds_[std::size_t(k)];
      const auto seed = cfg_.first_seed + std::uint64_t(k);
      const auto rs = add(ss.reach_src, {}, cfg_.reach_steps, [this, &ss, seed, &prog] {
        train_stage<Src<Task<Reach>>>(ss.reach_src, src_arm_, cfg_.reach_steps, seed, prog);
      });
      const auto rd = add(ss.reach_dst, {}, cfg_.reach_steps, [this, &ss, seed, &prog] {
        train_stage<Dst<Task<Reach>>>(ss.reach_dst, dst_arm_, cfg_.reach_steps, seed, prog);
      });
      const auto rr = cfg_.baseline_records()
                          ? rd
                          : add(ss.reach_rec, {}, cfg_.record_reach_steps, [this, &ss, seed, &prog] {
                              train_stage<Dst<Task<Reach>>>(ss.reach_rec, dst_arm_, cfg_.record_reach_steps, seed,
                                                            prog);
                            });
      const auto rec = add(ss.record, {rs, rr}, 0, [this, &ss, seed] { record_stage(ss, seed); });
      std::map<Method, std::size_t> map_idx;
      for (const MethodSpec& ms : methods_) {
        if (!ms.learned()) continue;
        const Method m = ms.id;
        map_idx[m] = add(ss.maps.at(m), {rec}, 0, [this, &ss, m, seed] { fit_stage(ss, m, seed); });
      }
      if (cfg_.unn) {
        const auto ua = add(ss.unn_align, {unn_reach_idx[std::size_t(k)], rec}, 0, [this, &ss, seed, &prog] {
          unn_stage(ss.unn_align, unn_job(unn_ppo_config(cfg_.finetune_reach_steps, seed), ss, seed, prog),
                    [](const UnnStageJob& j) { unn_align_stage<N, M>(j); });
        });
        for (const StudyTask task : study_tasks) {
          const std::int64_t steps = cfg_.finetune_steps(task);
          std::vector<std::size_t> deps{ua};
          if (task == StudyTask::push) deps.push_back(unn_push_idx[std::size_t(k)]);
          add(ss.transfers.at({task, Method::unn}), deps, steps, [this, &ss, task, steps, seed, &prog] {
            const PPOConfig c = unn_ppo_config(steps, derive_seed(seed, 500 + std::uint64_t(Method::unn)), true);
            unn_stage(ss.transfers.at({task, Method::unn}), unn_job(c, ss, seed, prog),
                      [task](const UnnStageJob& j) { unn_transfer_stage<N, M>(j, task); });
          });
        }
      }
      for (const StudyTask task : study_tasks)
        for (const MethodSpec& ms : methods_) {
          if (!ms.transfers()) continue;
          const Method m = ms.id;
          std::vector<std::size_t> deps{task == StudyTask::reach ? rs : push_src_idx[std::size_t(k)]};
          if (map_idx.count(m)) deps.push_back(map_idx[m]);
          const std::int64_t steps = cfg_.finetune_steps(task);
          add(ss.transfers.at({task, m}), deps, steps, [this, &ss, task, m, seed, &prog] {
            if (task == StudyTask::reach) transfer_stage<Task<Reach>>(ss, ss.reach_src, m, seed, prog);
            else transfer_stage<Task<Push>>(ss, ss.push_src, m, seed, prog);
          });
        }
    }
  }

  /// `--plan`: the plan of this run on stdout, nothing run and nothing written (not even the
  /// results directory). A `#` summary line; `stage NAME KEY cached|run AFTER` per stage in
  /// scheduling order (AFTER: the stages it waits for, comma-separated, `-` for none); then
  /// `set KEY=VALUE` for every key `--set` accepts, with the value the study uses.
  int print_plan() {
    std::int64_t planned_steps = 0;
    const std::vector<PlannedStage> stages = planned_stages(&planned_steps);
    std::printf("# study %s: %d -> %d DoF, %d seeds, %zu stages (%d cached), %.1fM env steps to run\n",
                dir_.string().c_str(), N, M, cfg_.seeds, stages.size(), cached_, double(planned_steps) / 1e6);
    for (const PlannedStage& t : stages) {
      std::string after;
      for (const std::string& d : t.after) after += (after.empty() ? "" : ",") + d;
      std::printf("stage %s %s %s %s\n", t.name.c_str(), t.key.c_str(), t.cached ? "cached" : "run",
                  after.empty() ? "-" : after.c_str());
    }
    KeyValues settings = to_key_values(cfg_, "study");
    for (auto& kv : to_key_values(ppo_, "ppo")) settings.push_back(std::move(kv));
    for (auto& kv : to_key_values(mapping_, "mapping")) settings.push_back(std::move(kv));
    settings.emplace_back("arm.source.lengths", cli::arm_lengths_text(src_arm_));
    settings.emplace_back("arm.target.lengths", cli::arm_lengths_text(dst_arm_));
    for (const auto& [k, v] : settings)
      if (!study_owns(k)) std::printf("set %s=%s\n", k.c_str(), v.c_str());
    std::fflush(stdout);
    return 0;
  }

  // ---- stages ---------------------------------------------------------------------------------

  TrainOptions train_options(std::int64_t steps) const {
    TrainOptions o;
    o.eval_every = std::max<std::int64_t>(1, steps / cfg_.eval_points);
    o.eval_episodes = cfg_.eval_episodes;
    o.eval_seed = cfg_.eval_seed;
    o.progress = false;
    return o;
  }

  template <class T, class Arm>
  void train_stage(const Stage& st, const Arm& arm, std::int64_t steps, std::uint64_t seed, Progress& prog) {
    build_stage(st, describe(st), [&](const std::filesystem::path& dir) {
      const PPOConfig c = ppo_config(steps, seed);
      PPO<typename T::Policy, typename T::Critic> ppo(c);
      VecEnv<typename T::E> env(c.num_envs, arm, typename T::E::task_type());
      TrainOptions o = train_options(steps);
      o.out_dir = dir;
      const auto curve = train_ppo(ppo, env, o, [&](const IterationLog&) { prog.steps += c.batch_size(); });
      save_eval(dir / "eval.json", curve.back().eval);
    });
  }

  /// The inputs and settings of a UNN stage of seed `seed` (the stage folder is set by unn_stage).
  UnnStageJob unn_job(const PPOConfig& c, const SeedStages& ss, std::uint64_t seed, Progress& prog) const {
    UnnStageJob j;
    j.ppo = c;
    j.train = train_options(c.total_timesteps);
    j.on_iteration = [&prog, b = c.batch_size()](const IterationLog&) { prog.steps += b; };
    j.reach_source = ss.unn_reach_src.dir;
    j.push_source = ss.unn_push_src.dir;
    j.dataset = ss.record / "dataset.bin";
    j.aligned = ss.unn_align.dir;
    j.align = unn_align_config(seed);
    j.seed = seed;
    j.source_lengths.assign(src_arm_.lengths().begin(), src_arm_.lengths().end());
    j.target_lengths.assign(dst_arm_.lengths().begin(), dst_arm_.lengths().end());
    return j;
  }
  template <class F>
  void unn_stage(const Stage& st, UnnStageJob job, F run) {
    build_stage(st, describe(st), [&](const std::filesystem::path& dir) {
      job.dir = dir;
      run(job);
    });
  }

  /// The trained policy in a PPO stage `st` of training kind `T` (`Src<...>` or `Dst<...>`).
  template <class T>
  static typename T::Policy load_policy(const Stage& st) {
    auto ck = load_checkpoint<typename T::Policy, typename T::Critic, typename T::E>(st / "checkpoint.bin");
    return ck.ppo.policy();
  }

  void record_stage(const SeedStages& ss, std::uint64_t seed) {
    build_stage(ss.record, describe(ss.record), [&](const std::filesystem::path& dir) {
      auto ps = load_policy<Src<Task<Reach>>>(ss.reach_src);
      auto pd = load_policy<Dst<Task<Reach>>>(ss.reach_rec);
      const Env<SrcArm, Task<Reach>> es(src_arm_);
      const Env<DstArm, Task<Reach>> ed(dst_arm_);
      const Dataset d = record_aligned<SrcArm, DstArm>(ps, pd, es, ed, cfg_.record_episodes, derive_seed(seed, 77));
      save_dataset(d, dir / "dataset.bin");
      double dst_steps = 0, src_succ = 0, dst_succ = 0;
      for (Index e = 0; e < d.episodes(); ++e) {
        dst_steps += d.dst_steps[e];
        src_succ += d.src_success[e];
        dst_succ += d.dst_success[e];
      }
      JsonWriter w(2);
      w.begin_object().field("episodes", int(d.episodes())).field("samples", double(d.size()))
          .field("target_env_steps", dst_steps).field("source_success", src_succ / double(d.episodes()))
          .field("target_success", dst_succ / double(d.episodes())).end_object();
      w.save(dir / "record.json");
    });
  }

  void fit_stage(const SeedStages& ss, Method m, std::uint64_t seed) {
    const Stage& st = ss.maps.at(m);
    build_stage(st, describe(st), [&](const std::filesystem::path& dir) {
      const Dataset d = load_dataset<N, M>(ss.record / "dataset.bin");
      const MappingConfig mc = mapping_config(m, seed);
      Learned map(src_arm_, dst_arm_, mc);
      const IndexPairs pairs = align(d, spec(m).alignment);
      const MappingReport rep = map.fit(d, pairs, mc);
      map.save(dir / "mapping.bin");
      JsonWriter w(2);
      const MappingErrors& v = rep.validation;
      w.begin_object().field("pairs", double(pairs.size())).field("train_pairs", double(rep.train_pairs))
          .field("validation_pairs", double(rep.validation_pairs)).field("train_loss", rep.train_loss)
          .field("joint_pair_error", v.joint_pair_error).field("action_pair_error", v.action_pair_error)
          .field("joint_cycle_error_dst", v.joint_cycle_error_dst).field("joint_cycle_error_src", v.joint_cycle_error_src)
          .field("action_cycle_error_src", v.action_cycle_error_src).field("action_cycle_error_dst", v.action_cycle_error_dst)
          .field("ee_error_mean", v.ee_error_mean).field("ee_error_max", v.ee_error_max)
          .field("ee_displacement_error_mean", v.ee_displacement_error_mean).field("restart", rep.restart)
          .field("restart_errors", rep.restart_errors).end_object();
      w.save(dir / "mapping.json");
    });
  }

  template <class TaskT, class Policy, class Map>
  void zero_shot_and_finetune(const std::filesystem::path& dir, const Policy& policy, const Map& map, std::int64_t steps,
                              std::uint64_t seed, Progress& prog) {
    using E = Env<DstArm, TaskT>;
    const E eval_env(dst_arm_);
    const Transferred<Policy, Map> zero_shot(policy, map);
    save_eval(dir / "zeroshot.json", evaluate(zero_shot, eval_env, cfg_.eval_episodes, cfg_.eval_seed));
    const PPOConfig c = ppo_config(steps, seed, true);
    auto ft = make_finetune_policy(policy, map, cfg_.freeze_source, cfg_.finetune_freeze_mapping);
    PPO<decltype(ft), typename Dst<TaskT>::Critic> ppo(c, ft);
    VecEnv<E> env(c.num_envs, dst_arm_);
    const auto curve = train_ppo(ppo, env, train_options(steps), [&](const IterationLog&) { prog.steps += c.batch_size(); });
    save_curve(dir / "curve.csv", curve);
    save_eval(dir / "eval.json", curve.back().eval);
  }

  template <class TaskT>
  void transfer_stage(const SeedStages& ss, const Stage& policy_stage, Method m, std::uint64_t seed, Progress& prog) {
    const StudyTask task = std::is_same_v<TaskT, Task<Reach>> ? StudyTask::reach : StudyTask::push;
    const Stage& st = ss.transfers.at({task, m});
    build_stage(st, describe(st), [&](const std::filesystem::path& dir) {
      const auto policy = load_policy<Src<TaskT>>(policy_stage);
      const std::int64_t steps = cfg_.finetune_steps(task);
      const std::uint64_t ft_seed = derive_seed(seed, 500 + std::uint64_t(m));
      switch (spec(m).mapping) {
        case MappingKind::naive: zero_shot_and_finetune<TaskT>(dir, policy, Naive{}, steps, ft_seed, prog); break;
        case MappingKind::analytic: zero_shot_and_finetune<TaskT>(dir, policy, Analytic(src_arm_, dst_arm_), steps, ft_seed, prog); break;
        case MappingKind::learned:
          zero_shot_and_finetune<TaskT>(dir, policy, Learned::load(ss.maps.at(m) / "mapping.bin"), steps, ft_seed, prog);
          break;
        case MappingKind::none:
        case MappingKind::unn: throw std::logic_error(concat("Study: ", name_of(m), " has no mapping to transfer through"));
      }
    });
  }

  std::string describe(const Stage& st) const { return descriptions_.at(st.dir.string()); }

  void write_config() const {
    JsonWriter w(2);
    w.begin_object()
        .field("library", "armxfer")
        .field("version", std::string(library_version))
        .field("name", args_.name)
        .field("quick", args_.quick)
        .field("source_dof", N)
        .field("target_dof", M)
        .field("source_lengths", cli::arm_lengths_text(src_arm_))
        .field("target_lengths", cli::arm_lengths_text(dst_arm_))
        .key("study").value(cfg_)
        .key("ppo").value(ppo_)
        .key("mapping").value(mapping_)
        .key("reach").value(Task<Reach>::Params{})
        .key("push").value(Task<Push>::Params{})
        .key("overrides").value(args_.overrides)
        .end_object();
    w.save(dir_ / "config.json");
  }

  // ---- the report -----------------------------------------------------------------------------

  struct MethodResult {
    std::vector<EvalStats> zero_shot, final_eval;
    std::vector<Curve> success, ret;
    std::vector<TransferMetrics> metrics;        // on success-rate curves
    std::vector<TransferMetrics> return_metrics; // on return curves
    std::vector<double> normalized_zero_shot;
    std::vector<double> ttt_with_reach;          // time to threshold + recording + target Reach training
  };

  static EvalStats read_eval(const std::filesystem::path& p) {
    const JsonValue v = parse_json(read_text_file(p), p.string());
    EvalStats s;
    s.episodes = v.at("episodes").as_integer<int>();
    s.success_rate = v.at("success_rate").as_double();
    s.mean_return = v.at("mean_return").as_double();
    s.mean_final_distance = v.at("mean_final_distance").as_double();
    s.mean_length = v.at("mean_length").as_double();
    return s;
  }

  /// 95% percentile-bootstrap interval of the finite values of `xs` (empty when there are none).
  static Interval ci(const std::vector<double>& xs) {
    std::vector<double> f;
    for (double x : xs)
      if (std::isfinite(x)) f.push_back(x);
    if (f.empty()) return Interval{};
    return bootstrap_ci(f, 0.95, 10000, 7);
  }

  void report();

  StudyArgs args_;
  StudyConfig cfg_;
  PPOConfig ppo_;
  MappingConfig mapping_;
  SrcArm src_arm_ = SrcArm::uniform();  // arm.source.lengths
  DstArm dst_arm_ = DstArm::uniform();  // arm.target.lengths
  std::vector<MethodSpec> methods_;
  std::filesystem::path dir_, stages_;
  std::vector<SeedStages> seeds_;
  std::map<std::string, std::string> descriptions_;
  int cached_ = 0;
};

}  // namespace armxfer::study

#include "study_report.hpp"
