#include "transfer_test_support.hpp"

#include <armxfer/core/reflect.hpp>
#include <armxfer/io/json.hpp>
#include <armxfer/env/scripted.hpp>
#include <armxfer/transfer/transfer.hpp>

#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <sstream>

using namespace armxfer;
using transfer_test::run_sequential;

using Arm2 = PlanarArm<2>;
using Arm3 = PlanarArm<3>;
using Reach2 = Env<Arm2, Task<Reach>>;
using Reach3 = Env<Arm3, Task<Reach>>;
using Push3 = Env<Arm3, Task<Push>>;
using Map23 = Mapping<Arm2, Arm3>;

static_assert(ArmMapping<Map23>);
static_assert(InvertibleArmMapping<Map23>);
static_assert(InvertibleArmMapping<AnalyticMapping<Arm2, Arm3>>);
static_assert(PolicyFor<Transferred<ScriptedReach<Arm2>, Map23>, Reach3>);
static_assert(PolicyFor<Transferred<ScriptedPush<Arm2>, Map23>, Push3>);
static_assert(PolicyFor<Transferred<ScriptedReach<Arm3>, Mapping<Arm3, Arm2>>, Reach2>);
static_assert(PolicyFor<Transferred<ScriptedReach<Arm2>, Mapping<Arm2, PlanarArm<5>>>, Env<PlanarArm<5>, Task<Reach>>>);

namespace {

void print_errors(const char* name, const MappingErrors& e) {
  std::printf("  %-34s pair |dT_s| %.3f |dT_a| %.3f  cycle T_s d->s->d %.3f s->d->s %.3f  T_a %.3f / %.3f  "
              "ee mean %.4f max %.3f  ee-displacement %.3f\n",
              name, e.joint_pair_error, e.action_pair_error, e.joint_cycle_error_dst, e.joint_cycle_error_src,
              e.action_cycle_error_src, e.action_cycle_error_dst, e.ee_error_mean, e.ee_error_max,
              e.ee_displacement_error_mean);
}

// One recording and the fits shared by several test cases, each computed on first use.
struct Recorded {
  AlignedDataset<2, 3> data;
  IndexPairs dtw;
};

const Recorded& recorded() {
  static const Recorded r = [] {
    Recorded x;
    ScriptedReach<Arm2> p2;
    ScriptedReach<Arm3> p3;
    x.data = record_aligned(p2, p3, Reach2{}, Reach3{}, 300, 1);
    x.dtw = align_by_dtw(x.data);
    return x;
  }();
  return r;
}

struct Fit {
  Map23 map;
  MappingReport report;
};

// The mapping fitted on the DTW pairs with the default config (seed 7) and `w_kinematic`.
const Fit& fitted(bool kinematic) {
  auto make = [](double wk) {
    Fit f;
    MappingConfig cfg;
    cfg.seed = 7;
    cfg.w_kinematic = wk;
    f.report = f.map.fit(recorded().data, recorded().dtw, cfg);
    return f;
  };
  if (kinematic) {
    static const Fit k = make(100.0);
    return k;
  }
  static const Fit p = make(0.0);
  return p;
}

using io_test::slurp;

}  // namespace

TEST_CASE("MappingConfig is reflected: defaults, text, overrides, validation naming the field",
          "[transfer][mapping]") {
  MappingConfig c;
  const std::string text = to_text(c, "mapping");
  CHECK(text.find("mapping.w_kinematic=0\n") != std::string::npos);
  CHECK(text.find("mapping.conditioned_action=true\n") != std::string::npos);
  CHECK(field_keys(c).size() == 15);
  CHECK(text.find("mapping.restarts=1\n") != std::string::npos);
  CHECK(text.find("mapping.refine_action=false\n") != std::string::npos);
  CHECK(text.find("mapping.kinematic_samples=0\n") != std::string::npos);
  set_field(c, "w_cycle", "0.5");
  CHECK(c.w_cycle == 0.5);
  CHECK(apply_overrides(c, "mapping", {"mapping.epochs=3", "task.eps=0.1"}) == 1);
  CHECK(c.epochs == 3);
  CHECK(to_json(c).find("\"batch_size\":256") != std::string::npos);
  MappingConfig bad;
  bad.batch_size = 0;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("mapping.batch_size"));
  bad = MappingConfig{};
  bad.validation_fraction = 1.0;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("mapping.validation_fraction"));
  bad = MappingConfig{};
  bad.w_kinematic = -1;
  CHECK_THROWS_WITH((Map23(Arm2::uniform(), Arm3::uniform(), bad)), Catch::Contains("mapping.w_kinematic"));
  bad = MappingConfig{};
  bad.w_kinematic = 1;
  bad.kinematic_samples = -1;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("mapping.kinematic_samples") && Catch::Contains("-1"));
  bad.w_kinematic = 0;
  bad.kinematic_samples = 8;  // samples carry only the kinematic terms: with them off, a mistake
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("mapping.kinematic_samples") && Catch::Contains("w_kinematic is 0"));
  bad = MappingConfig{};
  bad.restarts = 0;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("mapping.restarts") && Catch::Contains("0"));
  bad.restarts = 65;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("mapping.restarts") && Catch::Contains("65"));
}

TEST_CASE("Mapping fitted on ScriptedReach pairs: errors without and with the kinematic loss",
          "[transfer][mapping][fit]") {
  const Recorded& f = recorded();
  const auto& rp = fitted(false).report;
  const auto& rk = fitted(true).report;
  std::printf("Mapping<2,3> on %ld samples of 300 ScriptedReach episodes, %zu DTW pairs (%ld train / %ld validation), "
              "%d epochs: %.1f s / %.1f s\n",
              long(f.data.size()), f.dtw.size(), long(rp.train_pairs), long(rp.validation_pairs), rp.epochs, rp.seconds,
              rk.seconds);
  print_errors("validation, w_kinematic = 0:", rp.validation);
  print_errors("validation, w_kinematic = 100:", rk.validation);
  Map23 refined = fitted(true).map;
  refined.set_refine_iterations(2);
  const MappingErrors re = measure_mapping(refined, f.data, f.dtw, refined.source(), refined.target());
  print_errors("all pairs, w_kin = 100, refine 2:", re);
  const AnalyticMapping<Arm2, Arm3> oracle;
  print_errors("all pairs, AnalyticMapping:", measure_mapping(oracle, f.data, f.dtw, oracle.source(), oracle.target()));

  std::printf("  training loss, first -> last epoch: w_kinematic = 0 %.4f -> %.4f, w_kinematic = 100 %.4f -> %.4f\n",
              rp.loss_history.front(), rp.loss_history.back(), rk.loss_history.front(), rk.loss_history.back());

  // Bounds within 25% of the values printed above (errors: at most 1.25 times, lower bounds at
  // least 0.8 times), a margin for another CPU's rounding in a 150-epoch fit.
  CHECK(rp.validation_pairs > 0);
  CHECK(rp.train_pairs + rp.validation_pairs == Index(f.dtw.size()));
  CHECK(rp.loss_history.size() == std::size_t(rp.epochs));
  CHECK(rp.loss_history.back() < 1.25 * 0.544 * rp.loss_history.front());
  CHECK(rk.loss_history.back() < 1.25 * 0.0336 * rk.loss_history.front());
  // The kinematic loss is what makes T_s keep the end effector ...
  CHECK(rp.validation.ee_error_mean > 0.8 * 0.2097);
  CHECK(rk.validation.ee_error_mean < 1.25 * 0.0128);
  CHECK(rk.validation.ee_displacement_error_mean < 1.25 * 0.023);
  CHECK(rp.validation.ee_displacement_error_mean > 0.8 * 0.565);
  // ... and with two refinement iterations at inference the error is below 0.2% of the reach.
  CHECK(re.ee_error_mean < 1.25 * 0.0017);
}

namespace {

// `measure_mapping` at `n` uniformly drawn target joints (normalised, in [-1, 1)) and source
// actions, each a pair of running arms: T_s's end-effector error and T_a's displacement error off
// the recorded states (the other errors of the result mean nothing here).
MappingErrors uniform_errors(const Map23& m, int n) {
  Rng rng(99);
  AlignedDataset<2, 3> d;
  d.resize(n, 1);
  d.src_obs.setZero();
  d.dst_obs.setZero();
  d.dst_act.setZero();
  d.src_done.setZero();
  d.dst_done.setZero();
  IndexPairs pairs;
  for (Index k = 0; k < n; ++k) {
    for (int i = 0; i < 3; ++i) d.dst_obs(i, k) = rng.uniform(-1.f, 1.f);
    for (int i = 0; i < 2; ++i) d.src_act(i, k) = rng.uniform(-1.f, 1.f);
    pairs.push_back({k, k});
  }
  return measure_mapping(m, d, pairs, m.source(), m.target());
}

}  // namespace

TEST_CASE("Mapping kinematic samples: the kinematic terms also hold off the recorded states", "[transfer][mapping][fit]") {
  // The ScriptedReach pairs cover the paths of a scripted reacher only; the fit with 256 uniformly
  // drawn samples per batch (40 epochs) against the pairs-only kinematic fit (150 epochs).
  MappingConfig cfg;
  cfg.seed = 7;
  cfg.w_kinematic = 100;
  cfg.kinematic_samples = 256;
  cfg.epochs = 40;
  Map23 sampled;
  const MappingReport rs = sampled.fit(recorded().data, recorded().dtw, cfg);
  const MappingErrors u0 = uniform_errors(fitted(true).map, 2000), us = uniform_errors(sampled, 2000);
  std::printf("Mapping<2,3> at 2000 uniform joints and actions: T_s ee error %.4f -> %.4f, T_a displacement error "
              "%.4f -> %.4f with 256 samples per batch (validation ee %.4f -> %.4f; %.1f s)\n",
              u0.ee_error_mean, us.ee_error_mean, u0.ee_displacement_error_mean, us.ee_displacement_error_mean,
              fitted(true).report.validation.ee_error_mean,
              rs.validation.ee_error_mean, rs.seconds);
  // Within 25% of the printed ratios (0.55 and 0.46) and error (0.0189).
  CHECK(us.ee_error_mean < 1.25 * 0.55 * u0.ee_error_mean);
  CHECK(us.ee_displacement_error_mean < 1.25 * 0.46 * u0.ee_displacement_error_mean);
  CHECK(rs.validation.ee_error_mean < 1.25 * 0.0189);  // still kinematic on the recorded states
}

TEST_CASE("Mapping alignment comparison: time-index and nearest pairs, with and without the kinematic loss", "[transfer][mapping][fit]") {
  const Recorded& f = recorded();
  MappingConfig cfg;
  cfg.seed = 7;
  cfg.epochs = 60;
  // The values printed for each fit; the checks keep the pair error within 1.25 times and the
  // end-effector error within [0.8, 1.25] times them: without the kinematic loss T_s loses the end
  // effector whatever the pairs, with it the error is about 1.5% of the reach.
  struct Expected {
    Alignment how;
    double w_kinematic, joint_pair_error, ee_error_mean;
  };
  for (const Expected e : {Expected{Alignment::time, 0.0, 0.289, 0.3132}, Expected{Alignment::time, 100.0, 0.332, 0.0160},
                           Expected{Alignment::nearest, 0.0, 0.281, 0.1780},
                           Expected{Alignment::nearest, 100.0, 0.306, 0.0156}}) {
    cfg.w_kinematic = e.w_kinematic;
    Map23 m;
    const auto rep = m.fit(f.data, align(f.data, e.how), cfg);
    const std::string name =
        concat("validation, ", detail::format_scalar(e.how), " pairs, w_kin = ", e.w_kinematic, ":");
    print_errors(name.c_str(), rep.validation);
    INFO(name);
    CHECK(rep.validation.joint_pair_error < 1.25 * e.joint_pair_error);
    CHECK(rep.validation.ee_error_mean < 1.25 * e.ee_error_mean);
    CHECK(rep.validation.ee_error_mean > 0.8 * e.ee_error_mean);
  }
}

TEST_CASE("Mapping inference: batched equals single-sample, outputs are wrapped and clipped", "[transfer][mapping]") {
  const Recorded& f = recorded();
  Map23 m = fitted(true).map;
  const Index B = 50;
  const Eigen::Matrix<float, 3, Eigen::Dynamic> q = f.data.dst_obs.leftCols(B).topRows(3);
  const Eigen::Matrix<float, 2, Eigen::Dynamic> a = f.data.src_act.leftCols(B);
  const Eigen::Matrix<float, 2, Eigen::Dynamic> qs = m.map_joints_batch(q);
  const Eigen::Matrix<float, 3, Eigen::Dynamic> ad = m.map_action_batch(a, q);
  for (Index b = 0; b < B; ++b) {
    CHECK((qs.col(b) - m.map_joints(q.col(b))).norm() < 1e-5f);
    CHECK((ad.col(b) - m.map_action(a.col(b), q.col(b))).norm() < 1e-5f);
    CHECK(qs.col(b).cwiseAbs().maxCoeff() <= 1.0f);
    CHECK(ad.col(b).cwiseAbs().maxCoeff() <= 1.0f + 1e-6f);
  }
  m.set_refine_iterations(2);
  const Eigen::Matrix<float, 2, Eigen::Dynamic> qr = m.map_joints_batch(q);
  for (Index b = 0; b < B; ++b) CHECK((qr.col(b) - m.map_joints(q.col(b))).norm() < 1e-5f);
  CHECK_THROWS_WITH(m.set_refine_iterations(-1), Catch::Contains("mapping.refine_iterations"));
  m.set_refine_action(true);
  const Eigen::Matrix<float, 3, Eigen::Dynamic> ar = m.map_action_batch(a, q);
  double moved = 0;
  for (Index b = 0; b < B; ++b) {
    CHECK((ar.col(b) - m.map_action(a.col(b), q.col(b))).norm() < 1e-5f);
    CHECK((ar.col(b) - m.map_action(a.col(b), q.col(b), m.map_joints(q.col(b)))).norm() < 1e-5f);
    CHECK(ar.col(b).cwiseAbs().maxCoeff() <= 1.0f + 1e-6f);
    moved = std::max(moved, double((ar.col(b) - ad.col(b)).norm()));
  }
  CHECK(moved > 1e-3);  // the refinement changed something
}

TEST_CASE("Mapping refine_action: T_a moves the end effector as the source action does, keeps the network's "
          "null-space part where it fits the box, moves it least to fit, and locks joints at their limits",
          "[transfer][mapping]") {
  using Arm2d = PlanarArm<2, double>;
  using Arm3d = PlanarArm<3, double>;
  using MapD = Mapping<Arm2d, Arm3d, 16>;
  MappingConfig cfg;
  cfg.seed = 3;
  MapD plain(Arm2d({0.6, 0.4}), Arm3d({0.5, 0.3, 0.4}), cfg);  // untrained: T_a far from right
  MapD refined = plain;
  refined.set_refine_action(true);
  const Arm2d& src = plain.source();
  const Arm3d& dst = plain.target();
  const double pi = pi_v<double>;
  Rng rng(11);
  int checked = 0, locked = 0, unscaled_locked = 0, kept = 0, shifted = 0, min_max = 0;
  double worst_disp = 0, worst_null = 0, worst_inverse = 0, plain_disp = 0, worst_shift_excess = 0, worst_min_max = 0;
  for (int k = 0; k < 1600; ++k) {
    Vector<double, 3> q;
    for (int i = 0; i < 3; ++i) q[i] = rng.uniform(-0.8, 0.8);
    if (k % 4 == 0) q[k % 3] = (k % 8 == 0) ? 1.0 : -1.0;  // a joint at +pi or -pi
    // Small actions, and actions at the box's corners (which the 3-link arm often cannot follow
    // within its own box).
    const double scale = k % 2 == 0 ? 0.4 : 1.0;
    Vector<double, 2> a(rng.uniform(-scale, scale), rng.uniform(-scale, scale));
    if (k % 2 == 1) a = a.array().sign().matrix();
    const Vector<double, 2> qs = refined.map_joints(q);
    const Eigen::Matrix<double, 2, 3> J = dst.jacobian(q * pi);
    const Vector<double, 2> v = src.jacobian(qs * pi) * a / src.reach();  // target displacement, in reaches
    const Vector<double, 3> a0 = plain.action_net().forward((Vector<double, 5>() << a, q).finished());
    CHECK((plain.map_action(a, q) - clip_to_unit_box<double, 3>(a0)).norm() == 0.0);  // off: the network as it is
    const auto r = refined.action_refinement(a, q, qs, a0);
    const Vector<double, 3> pre = r.apply(a0, a);
    CHECK((pre - (r.E * a0 + r.F * a + r.c)).norm() == 0.0);
    const Vector<double, 3> out = refined.map_action(a, q);
    CHECK((out - clip_to_unit_box<double, 3>(pre)).norm() < 1e-12);
    // Never further out at a limit.
    for (int i = 0; i < 3; ++i) {
      if (q[i] >= 1.0) CHECK(out[i] <= 0.0);
      if (q[i] <= -1.0) CHECK(out[i] >= 0.0);
    }
    Eigen::Matrix<double, 2, 3> Jl = J;
    int nl = 0;
    for (int i = 0; i < 3; ++i)
      if (r.E.row(i).isZero(0) && r.F.row(i).isZero(0)) {
        Jl.col(i).setZero();
        ++nl;
      }
    locked += nl > 0;
    // Away from singular poses (of the unlocked joints) the refined action moves the end effector
    // exactly as the source action does, before the box scaling.
    Eigen::JacobiSVD<Eigen::Matrix<double, 2, 3>> svd(Jl / dst.reach());
    if (svd.singularValues()[1] < 0.1) continue;
    ++checked;
    worst_disp = std::max(worst_disp, (J * pre / dst.reach() - v).norm());
    if (pre.cwiseAbs().maxCoeff() <= 1.0) {
      unscaled_locked += nl > 0;
      plain_disp = std::max(plain_disp, (J * clip_to_unit_box<double, 3>(a0) / dst.reach() - v).norm());
    }
    if (nl > 0) continue;
    // No joint locked: the pseudo-inverse correction p of a0 keeps a0's null-space part, and the
    // refinement then moves along the null vector n only as far as the box needs.
    const Vector<double, 3> n = Vector<double, 3>(J.row(0).transpose()).cross(Vector<double, 3>(J.row(1).transpose())).normalized();
    const Eigen::Matrix<double, 3, 2> P = kinematics::damped_pseudo_inverse<double, 3>(J, dst.reach());
    const Vector<double, 3> p = a0 + P * (v * dst.reach() - J * a0);
    CHECK(std::abs(std::abs(n.dot(pre - p)) - (pre - p).norm()) < 1e-9);  // pre - p is along n
    const auto box = [&](double t) {
      double m = (p + t * n).cwiseAbs().maxCoeff();
      for (int i = 0; i < 3; ++i)  // a joint at a limit must not move outwards
        if ((q[i] >= 1.0 && (p + t * n)[i] > 1e-12) || (q[i] <= -1.0 && (p + t * n)[i] < -1e-12)) m = 1e9;
      return m;
    };
    double best = box(0), t_fit = 1e9;
    for (double t = -4; t <= 4; t += 1e-4) {
      const double m = box(t);
      best = std::min(best, m);
      if (m <= 1.0 && std::abs(t) < std::abs(t_fit)) t_fit = t;
    }
    const double t_pre = n.dot(pre - p);
    if (p.cwiseAbs().maxCoeff() <= 1.0) {
      ++kept;  // in the box already: a0's null-space part as it was
      worst_null = std::max(worst_null, std::abs(n.dot(out - a0)));
    } else if (best < 1.0 - 1e-3) {
      ++shifted;  // fits after a step along n: the shortest such step, and no scaling
      CHECK(pre.cwiseAbs().maxCoeff() <= 1.0 + 1e-9);
      worst_shift_excess = std::max(worst_shift_excess, std::abs(t_pre) - std::abs(t_fit));
    } else if (best > 1.0 + 1e-3) {
      ++min_max;  // nothing fits: the largest entry as small as it gets on the line
      worst_min_max = std::max(worst_min_max, pre.cwiseAbs().maxCoeff() - best);
    }
    // T_a^-1 refined the same way, from target to source.
    const Vector<double, 2> inv = refined.unmap_action(out, qs);
    const Vector<double, 3> qd_back = refined.unmap_joints(qs);
    Eigen::JacobiSVD<Eigen::Matrix<double, 2, 2>> svds(src.jacobian(qs * pi) / src.reach());
    if (svds.singularValues()[1] > 0.1 && inv.cwiseAbs().maxCoeff() < 1.0)
      worst_inverse = std::max(worst_inverse, (src.jacobian(qs * pi) * inv / src.reach() -
                                               dst.jacobian(qd_back * pi) * out / dst.reach()).norm());
  }
  INFO("checked " << checked << " locked " << locked << " (" << unscaled_locked << " in the box) displacement error "
                  << worst_disp << " (network alone " << plain_disp << ") null-space change " << worst_null << " kept "
                  << kept << " shifted " << shifted << " (excess step " << worst_shift_excess << ") min-max " << min_max
                  << " (excess " << worst_min_max << ") inverse " << worst_inverse);
  CHECK(checked > 400);
  CHECK(unscaled_locked > 20);
  CHECK(kept > 100);
  CHECK(shifted > 10);
  CHECK(min_max > 100);
  CHECK(worst_disp < 1e-9);
  CHECK(plain_disp > 0.1);
  CHECK(worst_null < 1e-9);
  CHECK(worst_shift_excess < 1e-3);  // the grid's resolution
  CHECK(worst_min_max < 1e-9);       // never worse than the best point of the grid
  CHECK(worst_inverse < 1e-9);
}

TEST_CASE("map_observation maps the joint block and passes the task block (Reach and Push, both mappings)",
          "[transfer][mapping]") {
  const Map23& learned = fitted(true).map;
  const AnalyticMapping<Arm2, Arm3> oracle;
  Reach3 reach;
  Push3 push;
  const Reach3::Observation o = reach.reset(5);
  const Push3::Observation p = push.reset(5);
  const auto check_both = [&](const auto& map) {
    const Vector<float, 4> so = map_observation<Task<Reach>>(map, o);
    CHECK((so.head<2>() - map.map_joints(o.head<3>())).norm() == 0.0f);
    CHECK(so.tail<2>() == o.tail<2>());
    const Vector<float, 10> sp = map_observation<Task<Push>>(map, p);
    CHECK((sp.head<2>() - map.map_joints(p.head<3>())).norm() == 0.0f);
    CHECK(sp.tail<8>() == p.tail<8>());
  };
  check_both(oracle);
  check_both(learned);
  // The same fitted mapping drives the Push environment (types check, actions valid).
  auto t = make_transferred<Push3>(ScriptedPush<Arm2>{}, learned);
  const auto a = t.act(p);
  CHECK(a.allFinite());
  CHECK(a.cwiseAbs().maxCoeff() <= 1.0f);
}

TEST_CASE("Zero-shot Reach through the learned mapping keeps 96% with the kinematic loss", "[transfer][mapping][zero_shot]") {
  const int K = 200;
  ScriptedReach<Arm2> own;
  const auto base = run_sequential(own, Reach2{}, K, 21);
  Map23 refined = fitted(true).map;
  refined.set_refine_iterations(2);
  auto t_plain = make_transferred<Reach3>(ScriptedReach<Arm2>{}, fitted(false).map);
  auto t_kin = make_transferred<Reach3>(ScriptedReach<Arm2>{}, fitted(true).map);
  auto t_ref = make_transferred<Reach3>(ScriptedReach<Arm2>{}, refined);
  auto t_oracle = make_transferred<Reach3>(ScriptedReach<Arm2>{}, AnalyticMapping<Arm2, Arm3>{});
  const auto r_plain = run_sequential(t_plain, Reach3{}, K, 21);
  const auto r_kin = run_sequential(t_kin, Reach3{}, K, 21);
  const auto r_ref = run_sequential(t_ref, Reach3{}, K, 21);
  const auto r_oracle = run_sequential(t_oracle, Reach3{}, K, 21);
  std::printf("zero-shot Reach 2 -> 3 (K=%d): own %.3f; learned w_kin=0 %.3f, w_kin=100 %.3f, w_kin=100 + refine 2 %.3f; "
              "analytic %.3f\n",
              K, base.rate(), r_plain.rate(), r_kin.rate(), r_ref.rate(), r_oracle.rate());
  // Success rates over 200 episodes, bounds 0.05 below the printed ones; without the kinematic
  // loss the learned T_s loses the end effector, and zero-shot Reach fails half the time (0.465).
  CHECK(r_oracle.rate() >= 0.95 * base.rate());
  CHECK(r_kin.rate() >= 0.91);
  CHECK(r_ref.rate() >= 0.92);
  CHECK(r_plain.rate() < 0.6);
}

TEST_CASE("Mapping files: round trip, and refusals naming the mismatch", "[transfer][mapping][io]") {
  transfer_test::TempDir dir;
  const Recorded& f = recorded();
  const Map23& learned = fitted(true).map;
  const auto path = dir / "map.bin";
  learned.save(path);
  const Map23 back = Map23::load(path);
  CHECK(back.parameters() == learned.parameters());
  CHECK(fields_equal(back.config(), learned.config()));
  const Vector<float, 3> q(0.1f, 0.2f, -0.3f);
  CHECK(back.map_joints(q) == learned.map_joints(q));
  CHECK(peek_container_header(path).shape_tag == "src_dof=2 dst_dof=3 hidden=64 scalar=float32");
  CHECK_THROWS_WITH((Mapping<Arm2, PlanarArm<4>>::load(path)),
                    Catch::Contains("mapping written for other arms") && Catch::Contains("dst_dof=3 in the file, expected dst_dof=4"));
  CHECK_THROWS_WITH((Mapping<Arm3, Arm2>::load(path)), Catch::Contains("src_dof=2 in the file, expected src_dof=3"));
  CHECK_THROWS_WITH((Mapping<Arm2, Arm3, 32>::load(path)), Catch::Contains("hidden=64 in the file, expected hidden=32"));
  std::string bytes = slurp(path);
  bytes[bytes.size() / 3] = char(bytes[bytes.size() / 3] ^ 1);
  {
    std::ofstream out(dir / "bad.bin", std::ios::binary);
    out << bytes;
  }
  CHECK_THROWS_WITH(Map23::load(dir / "bad.bin"), Catch::Contains("checksum"));
  {
    std::ofstream out(dir / "short.bin", std::ios::binary);
    out << bytes.substr(0, 100);
  }
  CHECK_THROWS_WITH(Map23::load(dir / "short.bin"), Catch::Contains("truncated"));
  save_dataset(f.data, dir / "data.bin");
  CHECK_THROWS_WITH(Map23::load(dir / "data.bin"), Catch::Contains("kind is aligned-dataset, expected mapping"));
}

TEST_CASE("Mapping::fit checks its inputs and is deterministic", "[transfer][mapping]") {
  const Recorded& f = recorded();
  Map23 m;
  MappingConfig cfg;
  cfg.epochs = 2;
  CHECK_THROWS_WITH(m.fit(f.data, IndexPairs{}, cfg), Catch::Contains("pairs"));
  CHECK_THROWS_WITH(m.fit(f.data, IndexPairs{{0, f.data.size()}}, cfg), Catch::Contains("pair"));
  Mapping<Arm2, Arm3> other_arm(Arm2::uniform(), Arm3({0.5f, 0.3f, 0.2f}));
  CHECK_THROWS_WITH(other_arm.fit(f.data, f.dtw, cfg), Catch::Contains("target link 0"));
  const IndexPairs few(f.dtw.begin(), f.dtw.begin() + 600);
  Map23 a, b;
  const auto ra = a.fit(f.data, few, cfg);
  const auto rb = b.fit(f.data, few, cfg);
  CHECK(a.parameters() == b.parameters());
  CHECK(ra.loss_history == rb.loss_history);
  cfg.seed = 1;
  b.fit(f.data, few, cfg);
  CHECK(a.parameters() != b.parameters());
}

TEST_CASE("Mapping::fit with restarts keeps the restart whose T_s does best on its held-out pairs", "[transfer][mapping]") {
  const Recorded& f = recorded();
  const IndexPairs few(f.dtw.begin(), f.dtw.begin() + 2000);
  MappingConfig cfg;
  cfg.seed = 3;
  cfg.epochs = 3;
  cfg.w_kinematic = 10;
  cfg.kinematic_samples = 32;
  Map23 one, four;
  const MappingReport r1 = one.fit(f.data, few, cfg);
  cfg.restarts = 4;
  const MappingReport r4 = four.fit(f.data, few, cfg);
  REQUIRE(r1.restart_errors.size() == 1);
  REQUIRE(r4.restart_errors.size() == 4);
  CHECK(r1.restart == 0);
  CHECK(r1.restart_errors[0] == r1.validation.joint_pair_error);
  // Restart 0 is the one-restart fit, bit for bit; the others start elsewhere.
  CHECK(r4.restart_errors[0] == r1.restart_errors[0]);
  for (std::size_t r = 1; r < 4; ++r) CHECK(r4.restart_errors[r] != r4.restart_errors[0]);
  const auto kept = std::min_element(r4.restart_errors.begin(), r4.restart_errors.end());
  CHECK(r4.restart == int(kept - r4.restart_errors.begin()));
  // The mapping left behind is the kept restart's, measured on that restart's held-out pairs.
  CHECK(r4.validation.joint_pair_error == *kept);
  if (r4.restart == 0) {
    CHECK(four.parameters() == one.parameters());
  } else {
    CHECK(four.parameters() != one.parameters());
    CHECK(*kept < r1.validation.joint_pair_error);
  }
  CHECK(r4.loss_history.size() == std::size_t(cfg.epochs));
  CHECK(four.config().restarts == 4);
  CHECK(r4.train_pairs + r4.validation_pairs == Index(few.size()));
  // Restart r draws from its own seed whatever the count: a 2-restart fit's restarts are the
  // 4-restart fit's first two, so raising the count can only add candidates.
  cfg.restarts = 2;
  Map23 two;
  const MappingReport r2 = two.fit(f.data, few, cfg);
  REQUIRE(r2.restart_errors.size() == 2);
  CHECK(r2.restart_errors[0] == r4.restart_errors[0]);
  CHECK(r2.restart_errors[1] == r4.restart_errors[1]);
  CHECK(r2.restart == int(std::min_element(r2.restart_errors.begin(), r2.restart_errors.end()) -
                          r2.restart_errors.begin()));
}
