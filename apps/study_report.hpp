#pragma once
// The study's report: metrics with bootstrap confidence intervals over seeds, summary.json,
// figures (SVG), REPORT.md and report.html. Rebuilt from the finished stages on every run.
#include "study.hpp"

#include <armxfer/env/render.hpp>

namespace armxfer::study {

namespace detail {

inline std::string fmt(double v, int precision = 3) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", precision, v);
  return b;
}
inline std::string fmt_steps(const Interval& i) {
  if (!std::isfinite(i.mean)) return "never";
  auto m = [](double v) { return fmt(v / 1e6, 2); };
  std::string s = m(i.mean) + "M";
  if (std::isfinite(i.lo)) s += " [" + m(i.lo) + ", " + m(i.hi) + "]";
  if (i.n > 0) s += " (n=" + std::to_string(i.n) + ")";
  return s;
}
inline void write_interval(JsonWriter& w, const Interval& i) {
  w.begin_object().field("mean", i.mean).field("lo", i.lo).field("hi", i.hi).field("n", i.n).end_object();
}

}  // namespace detail

template <int N, int M>
void Study<N, M>::report() {
  using detail::fmt;
  namespace fs = std::filesystem;
  const int S = cfg_.seeds;
  JsonWriter js(2);
  js.begin_object().field("library", "armxfer").field("version", std::string(library_version)).field("name", args_.name)
      .field("source_dof", N).field("target_dof", M).field("seeds", S);

  ReportDoc doc;
  doc.title = concat("armxfer transfer study: ", N, "-DoF to ", M, "-DoF (", args_.name, ")");
  doc.intro.push_back(concat("Source arm ", N, " joints, target arm ", M, " joints, equal links, reach 1. ", S,
                             " seeds (", cfg_.first_seed, " to ", cfg_.first_seed + std::uint64_t(S) - 1,
                             "); every method runs on every seed; each evaluation is ", cfg_.eval_episodes,
                             " seeded episodes (base seed ", cfg_.eval_seed,
                             ") with the deterministic policy. Intervals are 95% percentile-bootstrap intervals of "
                             "the mean over seeds."));
  doc.intro.push_back(concat("Budgets (target env steps unless said): source Reach and target Reach PPO ", cfg_.reach_steps,
                             " each; target Reach PPO for the recording policy ", cfg_.record_reach_steps,
                             cfg_.baseline_records() ? " (the Reach baseline itself)" : "",
                             "; source Push PPO ", cfg_.src_push_steps, " (source steps); target Push from scratch ",
                             cfg_.scratch_push_steps, "; fine-tuning ", cfg_.finetune_push_steps, " (Push) and ",
                             cfg_.finetune_reach_steps, " (Reach) per method; ", cfg_.record_episodes,
                             " aligned Reach episodes per seed for the mappings and the UNN alignment. The UNN "
                             "baseline trains its own source Reach (", cfg_.reach_steps, ") and source Push (",
                             cfg_.src_push_steps, ") policies and the same target budgets as fine-tuning."));
  if (args_.quick) doc.intro.push_back("This is a --quick run: budgets are far below convergence; the numbers check the pipeline, not the method.");

  // Mapping quality.
  js.key("mappings").begin_object();
  ReportSection maps_sec;
  maps_sec.heading = "Mapping quality (validation episodes)";
  Table mt;
  mt.title = "Learned mappings: errors on held-out aligned episodes (joints in q/pi, end effector in reaches)";
  mt.header = {"variant", "joint pair err", "cycle err (tgt->src->tgt)", "cycle err (src->tgt->src)",
               "action cycle err (src)", "T_s end-effector err", "T_a end-effector displacement err"};
  const std::array<std::string, 7> map_keys{"joint_pair_error", "joint_cycle_error_dst", "joint_cycle_error_src",
                                            "action_cycle_error_src", "ee_error_mean", "ee_displacement_error_mean",
                                            "ee_error_max"};
  double record_steps_mean = 0;
  std::vector<double> record_steps(static_cast<std::size_t>(S), 0.0);
  for (int k = 0; k < S; ++k) {
    const JsonValue r = parse_json(read_text_file(seeds_[std::size_t(k)].record / "record.json"));
    record_steps[std::size_t(k)] = r.at("target_env_steps").as_double();
    record_steps_mean += record_steps[std::size_t(k)] / S;
  }
  for (const MethodSpec& ms : methods_) {
    if (!ms.learned()) continue;
    const Method m = ms.id;
    js.key(name_of(m)).begin_object();
    std::vector<std::string> row{label_of(m)};
    for (const auto& key : map_keys) {
      std::vector<double> xs;
      for (int k = 0; k < S; ++k) {
        const JsonValue v = parse_json(read_text_file(seeds_[std::size_t(k)].maps.at(m) / "mapping.json"));
        const auto f = v.find(key);
        xs.push_back(f && f->is_number() ? f->as_double() : NAN);
      }
      const Interval iv = ci(xs);
      js.key(key);
      detail::write_interval(js, iv);
      if (key != "ee_error_max") row.push_back(format_interval(iv, 4));
    }
    js.end_object();
    mt.rows.push_back(row);
  }
  js.end_object();
  mt.note = concat("The report's T_s from the ", M, "-joint to the ", N,
                   "-joint arm is many-to-one when M > N, so the target->source->target cycle cannot be the identity; "
                   "both directions are reported. Kinematic variant: w_kinematic = ", cfg_.kinematic_weight, ", ",
                   cfg_.kinematic_samples, " uniformly drawn joint and action samples per batch for the kinematic terms",
                   ", T_a conditioned on the target joints, ", cfg_.refine_iterations, " IK refinement iterations at inference",
                   cfg_.refine_action ? ", T_a refined to the source action's end-effector displacement at inference." : ".");
  maps_sec.tables.push_back(mt);
  if (cfg_.unn) {
    Table ut;
    ut.title = "UNN (LS-UNN) alignment of the target encoder and decoder: losses on held-out aligned pairs, before -> after";
    ut.header = {"term", "before", "after"};
    js.key("unn_alignment").begin_object();
    std::vector<JsonValue> aligns;
    for (int k = 0; k < S; ++k) aligns.push_back(parse_json(read_text_file(seeds_[std::size_t(k)].unn_align / "align.json")));
    for (const char* term : {"latent", "action", "total"}) {
      std::vector<double> before, after;
      for (const JsonValue& v : aligns) {
        const auto b = v.at("initial_validation").find(term);
        const auto a = v.at("validation").find(term);
        before.push_back(b && b->is_number() ? b->as_double() : NAN);
        after.push_back(a && a->is_number() ? a->as_double() : NAN);
      }
      const Interval bi = ci(before), ai = ci(after);
      js.key(term).begin_object().key("before");
      detail::write_interval(js, bi);
      js.key("after");
      detail::write_interval(js, ai);
      js.end_object();
      ut.rows.push_back({term, format_interval(bi, 4), format_interval(ai, 4)});
    }
    js.end_object();
    ut.note = "Latent: |enc_target(q_target) - enc_source(q_source)|^2 over time-aligned pairs; action: |mu_target - "
              "a_target|^2, the target UNN's action mean against the recorded target Reach policy's action. Mean over "
              "the held-out episodes' pairs.";
    maps_sec.tables.push_back(ut);
  }

  // Mapping end-effector error over the workspace (first seed), one heatmap per variant.
  for (const MethodSpec& ms : methods_) {
    if (!ms.learned()) continue;
    const Method m = ms.id;
    const Learned map = Learned::load(seeds_[0].maps.at(m) / "mapping.bin");
    const int G = 41;
    Eigen::MatrixXd err(G, G);
    const DstArm& dst = dst_arm_;
    const SrcArm& src = src_arm_;
    for (int r = 0; r < G; ++r)
      for (int c = 0; c < G; ++c) {
        const double x = -1 + 2.0 * c / (G - 1), y = 1 - 2.0 * r / (G - 1);
        const double rad = std::hypot(x, y);
        if (rad < 0.2 || rad > 0.95) {
          err(r, c) = NAN;
          continue;
        }
        const typename DstArm::Point p(float(x) * dst.reach(), float(y) * dst.reach());
        const auto q = dst.inverse_kinematics(p, Elbow::positive).q;
        const Vector<float, N> qs = map.map_joints(Vector<float, M>(q / pi_v<float>));
        err(r, c) = double((src.end_effector(qs * pi_v<float>) / src.reach() - dst.end_effector(q) / dst.reach()).norm());
      }
    ChartOptions o;
    o.title = concat("|FK_src(T_s(q)) - FK_dst(q)| over the target annulus: ", name_of(m), " (seed ", cfg_.first_seed, ")");
    o.x_label = "x / reach";
    o.y_label = "y / reach";
    o.value_min = 0;
    maps_sec.figures.push_back({concat("Mapping end-effector error: ", label_of(m)),
                                concat("mapping_error_", name_of(m), ".svg"),
                                heatmap_svg(err, -1, 1, -1, 1, o, "error / reach"),
                                "Target configurations from closed-form/DLS IK (positive elbow) on a grid of the target annulus."});
  }

  // Per task.
  js.key("tasks").begin_object();
  std::vector<ReportSection> task_secs;
  for (const StudyTask task : {StudyTask::push, StudyTask::reach}) {  // the report's transfer task first
    const bool reach = task == StudyTask::reach;
    const std::string tname(task_name(task));
    const std::int64_t ft_steps = cfg_.finetune_steps(task);
    // Scratch and random.
    std::vector<Curve> scratch_succ, scratch_ret;
    std::vector<EvalStats> scratch_final, random_eval, source_eval, unn_source_eval;
    for (int k = 0; k < S; ++k) {
      const SeedStages& ss = seeds_[std::size_t(k)];
      const Stage& st = reach ? ss.reach_dst : ss.push_scratch;
      scratch_succ.push_back(load_curve(st / "curve.csv", "eval/success_rate"));
      scratch_ret.push_back(load_curve(st / "curve.csv", "eval/mean_return"));
      scratch_final.push_back(read_eval(st / "eval.json"));
      source_eval.push_back(read_eval((reach ? ss.reach_src : ss.push_src) / "eval.json"));
      if (cfg_.unn) unn_source_eval.push_back(read_eval((reach ? ss.unn_reach_src : ss.unn_push_src) / "eval.json"));
      RandomPolicy<Env<DstArm, Task<Reach>>> rr{Rng(derive_seed(cfg_.first_seed + std::uint64_t(k), 999))};
      RandomPolicy<Env<DstArm, Task<Push>>> rp{Rng(derive_seed(cfg_.first_seed + std::uint64_t(k), 999))};
      random_eval.push_back(reach ? evaluate(rr, Env<DstArm, Task<Reach>>(dst_arm_), cfg_.eval_episodes, cfg_.eval_seed)
                                      : evaluate(rp, Env<DstArm, Task<Push>>(dst_arm_), cfg_.eval_episodes, cfg_.eval_seed));
    }
    auto col = [](const std::vector<EvalStats>& v, auto f) {
      std::vector<double> out;
      for (const auto& e : v) out.push_back(f(e));
      return out;
    };
    auto succ = [](const EvalStats& e) { return e.success_rate; };
    auto retf = [](const EvalStats& e) { return e.mean_return; };
    auto dist = [](const EvalStats& e) { return e.mean_final_distance; };
    const Interval scratch_s = ci(col(scratch_final, succ));
    const double threshold = 0.9 * scratch_s.mean;
    std::vector<double> scratch_ttt;
    for (const auto& c : scratch_succ) scratch_ttt.push_back(time_to_threshold(c, threshold));
    const Interval scratch_ttt_ci = ci(scratch_ttt);
    // Plateau check: the scratch curve's last two evaluations.
    std::vector<double> plateau_gain;
    for (const auto& c : scratch_succ)
      plateau_gain.push_back(c.values.size() >= 2 ? c.values.back() - c.values[c.values.size() - 2] : NAN);
    const Interval plateau = ci(plateau_gain);

    js.key(tname).begin_object();
    js.field("threshold_success", threshold);
    js.key("scratch").begin_object();
    js.key("success");
    detail::write_interval(js, scratch_s);
    js.key("return");
    detail::write_interval(js, ci(col(scratch_final, retf)));
    js.key("final_distance");
    detail::write_interval(js, ci(col(scratch_final, dist)));
    js.key("time_to_threshold");
    detail::write_interval(js, scratch_ttt_ci);
    js.key("last_eval_gain");
    detail::write_interval(js, plateau);
    js.field("steps", double(cfg_.scratch_steps(task)));
    js.end_object();
    auto put_stats = [&](const char* key, const std::vector<EvalStats>& v, bool with_distance) {
      js.key(key).begin_object();
      js.key("success");
      detail::write_interval(js, ci(col(v, succ)));
      js.key("return");
      detail::write_interval(js, ci(col(v, retf)));
      if (with_distance) {
        js.key("final_distance");
        detail::write_interval(js, ci(col(v, dist)));
      }
      js.end_object();
    };
    put_stats("source_policy_on_source_arm", source_eval, false);
    if (cfg_.unn) put_stats("unn_source_policy_on_source_arm", unn_source_eval, false);
    put_stats("random", random_eval, true);

    ReportSection sec;
    sec.heading = reach ? "Target Reach" : "Target Push (the report's transfer task)";
    Table zt;
    zt.title = concat("Target ", tname, ": zero-shot and after fine-tuning (", ft_steps, " target steps)");
    zt.header = {"method", "zero-shot success", "of the source's success", "zero-shot return", "normalised zero-shot return", "zero-shot final dist",
                 "fine-tuned success", "fine-tuned return"};
    Table tt;
    tt.title = concat("Target ", tname, ": transfer metrics (Taylor & Stone 2009) on the success-rate curve; threshold = 0.9 x scratch final success = ",
                      fmt(threshold));
    tt.header = {"method", "jumpstart", "asymptotic", "total reward (AUC / steps)", "transfer ratio (return AUC)",
                 "time to threshold (fine-tune steps)", "+ recording steps", "+ recording + target Reach PPO",
                 "speed-up vs scratch (all counted; seeds reaching it)", "speed-up, median of all seeds (never = 0)"};
    zt.rows.push_back({label_of(Method::random), format_interval(ci(col(random_eval, succ))), "",
                       format_interval(ci(col(random_eval, retf)), 1), "0 (by definition)",
                       format_interval(ci(col(random_eval, dist))), "", ""});
    auto reference_row = [&](const std::string& label, const std::vector<EvalStats>& v) {
      zt.rows.push_back({label, format_interval(ci(col(v, succ))), "1", format_interval(ci(col(v, retf)), 1), "",
                         format_interval(ci(col(v, dist))), "", ""});
    };
    reference_row(concat("source policy on the ", N, "-DoF arm (reference)"), source_eval);
    if (cfg_.unn) reference_row(concat("source UNN on the ", N, "-DoF arm (reference for unn)"), unn_source_eval);
    zt.rows.push_back({label_of(Method::scratch) + concat(" (", cfg_.scratch_steps(task), " steps)"),
                       "", "", "", "1 (by definition)", "", format_interval(scratch_s),
                       format_interval(ci(col(scratch_final, retf)), 1)});
    tt.rows.push_back({label_of(Method::scratch), "0", fmt(scratch_s.mean), "", "0", detail::fmt_steps(scratch_ttt_ci),
                       "", "", "1", "1"});

    std::vector<Series> curves_full, curves_zoom;
    std::vector<Bar> bars;
    const auto pal = figure_palette();
    auto band_of = [&](const std::vector<Curve>& cs, double hi) {
      const std::vector<double> grid = linear_grid(0, hi, 41);
      return curve_band(cs, grid, 0.95, 2000, 3);
    };
    curves_full.push_back({label_of(Method::scratch), pal[0],
                           band_of(scratch_succ, double(cfg_.scratch_steps(task)))});
    curves_zoom.push_back({label_of(Method::scratch), pal[0], band_of(scratch_succ, double(ft_steps))});
    bars.push_back({"random", pal[7 % pal.size()], ci(col(random_eval, succ))});

    js.key("methods").begin_object();
    int ci_idx = 1;
    double best_learned_norm = -1e300;
    Method best_learned = Method::time;
    for (const MethodSpec& ms : methods_) {
      if (!ms.reported()) continue;
      const Method m = ms.id;
      const bool is_learned = ms.learned();
      const bool aligned_data = ms.uses_alignment_data();
      const std::vector<EvalStats>& own_source = ms.mapping == MappingKind::unn ? unn_source_eval : source_eval;
      std::vector<EvalStats> zs, fin;
      std::vector<Curve> cs, cr;
      std::vector<double> jump, asym, auc, ratio, ttt, ttt_rec, ttt_all, speed, norm, kept;
      for (int k = 0; k < S; ++k) {
        const Stage& st = seeds_[std::size_t(k)].transfers.at({task, m});
        zs.push_back(read_eval(st / "zeroshot.json"));
        kept.push_back(own_source[std::size_t(k)].success_rate > 0
                           ? zs.back().success_rate / own_source[std::size_t(k)].success_rate
                           : NAN);
        fin.push_back(read_eval(st / "eval.json"));
        cs.push_back(load_curve(st / "curve.csv", "eval/success_rate"));
        cr.push_back(load_curve(st / "curve.csv", "eval/mean_return"));
        const double rec = aligned_data ? record_steps[std::size_t(k)] : 0.0;
        const double reach = aligned_data ? double(cfg_.record_reach_steps) : 0.0;
        MetricOptions o;
        o.threshold = threshold;
        o.alignment_steps = rec;
        o.horizon = double(ft_steps);
        o.floor = random_eval[std::size_t(k)].success_rate;
        const TransferMetrics tm = transfer_metrics(cs.back(), scratch_succ[std::size_t(k)], o);
        MetricOptions orr = o;
        orr.threshold = -1e300;  // unused
        orr.floor = random_eval[std::size_t(k)].mean_return;
        const TransferMetrics trm = transfer_metrics(cr.back(), scratch_ret[std::size_t(k)], orr);
        jump.push_back(tm.jumpstart);
        asym.push_back(tm.asymptotic);
        auc.push_back(tm.total_reward);
        ratio.push_back(trm.transfer_ratio);
        ttt.push_back(tm.time_to_threshold);
        ttt_rec.push_back(tm.time_to_threshold_with_alignment);
        ttt_all.push_back(tm.time_to_threshold_with_alignment + reach);
        // A method at the threshold from step 0 with no alignment data would divide by zero: its
        // time counts as one PPO iteration (the first point at which fine-tuning could have stopped).
        const double counted = tm.time_to_threshold_with_alignment + reach;
        speed.push_back(std::isfinite(counted) ? scratch_ttt[std::size_t(k)] / std::max(counted, double(ppo_.batch_size()))
                                               : NAN);
        const double rr = random_eval[std::size_t(k)].mean_return, rs = scratch_final[std::size_t(k)].mean_return;
        norm.push_back(rs != rr ? normalized_score(zs.back().mean_return, rr, rs) : NAN);
      }
      // A seed that never reaches the threshold has no time: the interval is over the seeds that
      // did, and `reached` says how many.
      int reached = 0;
      for (double t : ttt) reached += std::isfinite(t);
      const Interval norm_ci = ci(norm);
      if (is_learned && norm_ci.mean > best_learned_norm) {
        best_learned_norm = norm_ci.mean;
        best_learned = m;
      }
      js.key(name_of(m)).begin_object();
      js.field("label", label_of(m));
      js.field("alignment_target_steps", aligned_data ? record_steps_mean : 0.0);
      auto put = [&](const char* k2, const Interval& iv) {
        js.key(k2);
        detail::write_interval(js, iv);
      };
      // Each interval once: the summary, the tables and the bars show the same numbers.
      const Interval zs_succ = ci(col(zs, succ)), zs_ret = ci(col(zs, retf)), zs_dist = ci(col(zs, dist));
      const Interval kept_ci = ci(kept), fin_succ = ci(col(fin, succ)), fin_ret = ci(col(fin, retf));
      const Interval fin_dist = ci(col(fin, dist)), jump_ci = ci(jump), asym_ci = ci(asym), auc_ci = ci(auc);
      const Interval ratio_ci = ci(ratio), ttt_ci = ci(ttt), ttt_rec_ci = ci(ttt_rec), ttt_all_ci = ci(ttt_all);
      const Interval speed_ci = ci(speed);
      // Over every seed, a seed that never reaches the threshold counting as no speed-up (0): at or
      // above a value on at least half of the seeds, unlike the mean over the seeds that reach it.
      std::vector<double> speed_all(speed);
      for (double& x : speed_all) x = std::isfinite(x) ? x : 0.0;
      std::sort(speed_all.begin(), speed_all.end());
      const double speed_median = armxfer::detail::sorted_quantile(speed_all, 0.5);
      put("zero_shot_success", zs_succ);
      put("zero_shot_return", zs_ret);
      put("zero_shot_final_distance", zs_dist);
      put("normalized_zero_shot_return", norm_ci);
      put("zero_shot_success_kept_of_source", kept_ci);
      put("finetuned_success", fin_succ);
      put("finetuned_return", fin_ret);
      put("finetuned_final_distance", fin_dist);
      put("jumpstart", jump_ci);
      put("asymptotic", asym_ci);
      put("total_reward", auc_ci);
      put("transfer_ratio_return", ratio_ci);
      put("time_to_threshold", ttt_ci);
      put("time_to_threshold_with_recording", ttt_rec_ci);
      put("time_to_threshold_with_recording_and_reach", ttt_all_ci);
      put("speedup_vs_scratch_all_counted", speed_ci);
      js.field("speedup_vs_scratch_all_counted_median_all_seeds", speed_median);
      js.field("seeds_reaching_threshold", reached);
      js.end_object();
      zt.rows.push_back({label_of(m), format_interval(zs_succ), format_interval(kept_ci), format_interval(zs_ret, 1),
                         format_interval(norm_ci), format_interval(zs_dist), format_interval(fin_succ),
                         format_interval(fin_ret, 1)});
      tt.rows.push_back({label_of(m), format_interval(jump_ci), format_interval(asym_ci), format_interval(auc_ci),
                         format_interval(ratio_ci), detail::fmt_steps(ttt_ci) + concat(" ", reached, "/", S, " seeds"),
                         detail::fmt_steps(ttt_rec_ci), detail::fmt_steps(ttt_all_ci), format_interval(speed_ci, 2), fmt(speed_median, 2)});
      const std::string colr = pal[std::size_t(ci_idx++) % pal.size()];
      const auto band = band_of(cs, double(ft_steps));
      curves_full.push_back({label_of(m) + " (fine-tuned)", colr, band});
      curves_zoom.push_back({label_of(m) + " (fine-tuned)", colr, band});
      bars.push_back({name_of(m), colr, zs_succ});
    }
    js.end_object();
    bars.push_back({"scratch (final)", pal[0], scratch_s});
    js.field("best_learned_method", name_of(best_learned));
    js.end_object();
    zt.note = "Normalised zero-shot return = (R - R_random) / (R_scratch - R_random), per seed, R_scratch the scratch "
              "baseline's final return. Published anchors: 0.42 (HalfCheetah) and 0.56 (Swimmer), Zhang et al. 2021.";
    tt.note = concat("Jumpstart: success at fine-tuning step 0 minus scratch at step 0. Asymptotic: success at the end of "
                     "fine-tuning. Total reward: area under the success curve over the fine-tuning horizon divided by "
                     "its length. Transfer ratio: (area - scratch area) / |scratch area| of the return curve above the "
                     "random policy's return, same horizon. Speed-up: scratch's time to threshold over the method's with "
                     "everything counted (a time of 0 counts as one PPO iteration; none when never reached). "
                     "Time to threshold: target steps until the success curve "
                     "(linearly interpolated between evaluations) reaches the threshold; over the seeds that reach it. "
                     "Recording steps: target env steps of the aligned Reach episodes (mean ", fmt(record_steps_mean, 0),
                     "); + target Reach PPO: also the ", cfg_.record_reach_steps,
                     " steps that trained the target Reach policy used for the recording. Scratch reaches the threshold at ",
                     detail::fmt_steps(scratch_ttt_ci), "; its last evaluation changed its success by ",
                     format_interval(plateau), " (plateau check).");
    sec.tables.push_back(zt);
    sec.tables.push_back(tt);
    ChartOptions co;
    co.title = concat("Target ", tname, ": success rate over target env steps (mean, 95% CI over seeds)");
    co.x_label = "target env steps";
    co.y_label = "success rate";
    co.y_min = 0;
    co.y_max = 1;
    sec.figures.push_back({concat("Learning curves, ", tname), concat("curves_", tname, ".svg"), line_chart_svg(curves_full, co),
                           "Scratch over its whole budget; every transfer method over its fine-tuning budget, starting "
                           "from its zero-shot score."});
    co.title = concat("Target ", tname, ": the fine-tuning window");
    sec.figures.push_back({concat("Learning curves, ", tname, ", fine-tuning window"), concat("curves_", tname, "_finetune.svg"),
                           line_chart_svg(curves_zoom, co), "The first fine-tuning-budget steps of every curve."});
    ChartOptions bo;
    bo.title = concat("Target ", tname, ": zero-shot success (mean, 95% CI)");
    bo.y_label = "success rate";
    bo.y_min = 0;
    bo.y_max = 1;
    sec.figures.push_back({concat("Zero-shot success, ", tname), concat("zeroshot_", tname, ".svg"), bar_chart_svg(bars, bo),
                           "Zero-shot success of each method; scratch's final success for reference."});
    if (!reach) {
      // The target arm pushing the ball under the best learned transfer (seed first_seed, episode 0).
      const auto policy = load_policy<Src<Task<Push>>>(seeds_[0].push_src);
      const Learned map = Learned::load(seeds_[0].maps.at(best_learned) / "mapping.bin");
      Transferred<std::decay_t<decltype(policy)>, Learned> tp(policy, map);  // one episode (tracks N >= 3)
      Env<DstArm, Task<Push>> env(dst_arm_);
      EpisodeRecorder rec;
      auto obs = env.reset(VecEnv<Env<DstArm, Task<Push>>>::episode_seed(cfg_.eval_seed, 0, 0));
      rec.record(env);
      bool success = false;
      for (;;) {
        const auto r = env.step(tp.act(obs));
        rec.record(env);
        obs = r.observation;
        if (r.terminated || r.truncated) {
          success = r.terminated;
          break;
        }
      }
      sec.figures.push_back({concat("The ", M, "-DoF arm pushing the ball under the transferred ", N, "-DoF policy"),
                             "push_transfer.svg", rec.strip_svg(),
                             concat("Zero-shot, mapping '", name_of(best_learned), "', seed ", cfg_.first_seed,
                                    ", evaluation episode 0 (", success ? "success" : "no success", ", ",
                                    rec.frames().size() - 1, " steps); end-effector trace in red.")});
    }
    task_secs.push_back(sec);
  }
  js.end_object();
  js.end_object();
  js.save(dir_ / "summary.json");

  // Goals: read back the numbers just written.
  const JsonValue sj = parse_json(read_text_file(dir_ / "summary.json"));
  const JsonValue& push = sj.at("tasks").at("push");
  const std::string best = push.at("best_learned_method").as_string();
  const JsonValue& bm = push.at("methods").at(best);
  ReportSection goals;
  goals.heading = "Targets";
  Table gt;
  gt.title = "The study's targets: the best learned mapping against PPO from scratch";
  gt.header = {"goal", "measured", "met"};
  const double norm = bm.at("normalized_zero_shot_return").at("mean").is_number()
                          ? bm.at("normalized_zero_shot_return").at("mean").as_double()
                          : NAN;
  const double speed = bm.at("speedup_vs_scratch_all_counted").at("mean").is_number()
                           ? bm.at("speedup_vs_scratch_all_counted").at("mean").as_double()
                           : NAN;
  const double speed_median = bm.at("speedup_vs_scratch_all_counted_median_all_seeds").as_double();
  const int reached_best = bm.at("seeds_reaching_threshold").as_integer<int>();
  gt.rows.push_back({"best learned mapping: normalised zero-shot Push return >= 0.6", concat(best, ": ", fmt(norm)),
                     norm >= 0.6 ? "yes" : "no"});
  gt.rows.push_back({"fine-tuning from it reaches the threshold with >= 5x fewer target steps than scratch (alignment counted)",
                     concat(best, ": median over all ", S, " seeds (never reached = 0) ", fmt(speed_median, 2), "x; ",
                            std::isfinite(speed) ? concat("mean ", fmt(speed, 2), "x over the ", reached_best, " reaching it")
                                                 : std::string("no seed reaches it")),
                     speed_median >= 5 ? "yes" : "no"});
  goals.tables.push_back(gt);
  if (cfg_.unn) {
    // UNN against full-policy transfer, per task: the same seeds, budgets and evaluations.
    Table ut;
    ut.title = "UNN against full-policy transfer through a mapping (mean over seeds; the tables below give the intervals)";
    ut.header = {"task", "method", "zero-shot success", "after target training", "success AUC over the training budget",
                 "seeds reaching the threshold"};
    for (const char* tname : {"push", "reach"}) {
      const JsonValue& t = sj.at("tasks").at(tname);
      const std::string bl = t.at("best_learned_method").as_string();
      for (const std::string& m : {std::string("unn"), bl, std::string("analytic")}) {
        const JsonValue& r = t.at("methods").at(m);
        auto mean = [&](const char* k) {
          const JsonValue& v = r.at(k).at("mean");
          return v.is_number() ? fmt(v.as_double()) : std::string("n/a");
        };
        ut.rows.push_back({tname, m == bl ? m + " (best learned mapping)" : m, mean("zero_shot_success"),
                           mean("finetuned_success"), mean("total_reward"),
                           concat(r.at("seeds_reaching_threshold").as_integer<int>(), "/", S)});
      }
    }
    goals.tables.push_back(ut);
  }

  ReportSection methods;
  methods.heading = "Methods and metrics";
  methods.paragraphs = {
      "PPO from scratch: the default PPO on the target arm (the baseline and the normalised score's 1).",
      "Random policy: uniform actions in [-1, 1] (the normalised score's 0).",
      "Naive: the source joints are the first target joints, the extra target joints are held at zero action.",
      "Time-aligned (the report's method): both trained Reach policies run the same seeded episodes; pairs of the same "
      "step index train T_s, T_a and their inverses with pairwise and cycle-consistency losses.",
      "DTW-aligned: the same, with pairs from dynamic time warping of the end-effector paths.",
      "Kinematic: time-aligned pairs, plus the kinematic-consistency loss through the arms' Jacobians, T_a conditioned on "
      "the target joints, and IK refinement of T_s at inference.",
      "Analytic oracle: T_s = IK_src(FK_dst), T_a = damped J_dst^+ J_src; needs no data.",
      "UNN (Mounsif et al. 2019, modular policies): encoder (joints -> latent), shared task module (latent + task "
      "block -> latent), decoder (latent + joints -> joint increments). Source: trained jointly by PPO on source Reach; "
      "source Push keeps the Reach encoder and decoder frozen and trains a fresh Push task module. Target: a fresh "
      "encoder and decoder aligned to the source's (LS-UNN: latent and recorded-action losses on the time-aligned "
      "Reach pairs), then combined with the source's task module, frozen, evaluated zero-shot and trained by PPO "
      "with the fine-tuning settings. UNN policies see raw observations (no normaliser), so the shared module sees "
      "the same scaling on both arms; its critic is PPO's default, fresh on the target. Its zero-shot 'of the "
      "source's success' is against the source UNN.",
      concat("Fine-tuning: PPO on the target with the policy T_a(mu(T_s(s))) whose Gaussian head lives in the target "
             "action space; a fresh critic, trained alone for the first ", cfg_.finetune_critic_warmup,
             " iterations; learning rate ", cfg_.finetune_learning_rate, "; trained: ",
             cfg_.freeze_source ? "" : "the source policy network, ",
             cfg_.finetune_freeze_mapping ? "" : "a learned mapping's T_s and T_a networks, ", "the log-std.")};
  if constexpr (N >= 3)
    methods.paragraphs.push_back(concat(
        "Tracking the source configuration (zero-shot, every mapping with IK: analytic and the learned ones): the ", N,
        "-DoF source reaches each point with a family of configurations, so T_s follows the one the source policy "
        "would be in. The first step uses T_s(q_target); each later one starts from the source joints moved by the "
        "source's last action and pulls them onto the target's end effector by damped least squares. Fine-tuning uses "
        "the stateless T_s.",
        M == 2 ? " On this 2-DoF target the analytic T_a also keeps the target to an elbow branch, which it changes "
                 "(swinging through the straight pose) where the source's path would need the base joint past +-pi."
               : ""));
  if (!cfg_.unn)
    std::erase_if(methods.paragraphs, [](const std::string& p) { return p.rfind("UNN (", 0) == 0; });
  doc.sections.push_back(goals);
  for (auto& s : task_secs) doc.sections.push_back(std::move(s));
  doc.sections.push_back(maps_sec);
  doc.sections.push_back(methods);
  write_report(doc, dir_);
}

}  // namespace armxfer::study
