// Tests for the Jacobians of DifferentiableArmMapping (transfer/differentiable_mapping.hpp): each
// mapping kind's d T_s / d q_dst and d T_a / d a_src against central differences, in double.
#include <armxfer/core/random.hpp>
#include <armxfer/transfer/analytic_mapping.hpp>
#include <armxfer/transfer/differentiable_mapping.hpp>
#include <armxfer/transfer/mapping.hpp>
#include <armxfer/transfer/naive_mapping.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <type_traits>
#include <utility>

using namespace armxfer;

namespace {

// The largest entry of |J - J_fd| relative to max(1, |J_fd|_max), over `samples` random states.
template <DifferentiableArmMapping Map>
double worst_jacobian_error(const Map& map, int samples, std::uint64_t seed, double joint_range = 0.9) {
  constexpr int N = Map::source_arm::dof, M = Map::target_arm::dof;
  using JS = Eigen::Matrix<double, N, M>;
  using JA = Eigen::Matrix<double, M, N>;
  Rng rng(seed);
  const double h = 1e-6;
  double worst = 0;
  for (int k = 0; k < samples; ++k) {
    Vector<double, M> q;
    Vector<double, N> a;
    for (int i = 0; i < M; ++i) q[i] = rng.uniform(-joint_range, joint_range);
    for (int i = 0; i < N; ++i) a[i] = rng.uniform(-1.0, 1.0);
    JS js;
    JA ja;
    static_cast<void>(map.map_joints(q, &js));
    static_cast<void>(map.map_action(a, q, &ja));
    JS js_fd;
    for (int j = 0; j < M; ++j) {
      Vector<double, M> hi = q, lo = q;
      hi[j] += h;
      lo[j] -= h;
      js_fd.col(j) = (map.map_joints(hi) - map.map_joints(lo)) / (2 * h);
    }
    JA ja_fd;
    for (int j = 0; j < N; ++j) {
      Vector<double, N> hi = a, lo = a;
      hi[j] += h;
      lo[j] -= h;
      ja_fd.col(j) = (map.map_action(hi, q) - map.map_action(lo, q)) / (2 * h);
    }
    worst = std::max(worst, (js - js_fd).cwiseAbs().maxCoeff() / std::max(1.0, js_fd.cwiseAbs().maxCoeff()));
    worst = std::max(worst, (ja - ja_fd).cwiseAbs().maxCoeff() / std::max(1.0, ja_fd.cwiseAbs().maxCoeff()));
  }
  return worst;
}

using A2 = PlanarArm<2, double>;
using A3 = PlanarArm<3, double>;
using A4 = PlanarArm<4, double>;

}  // namespace

TEST_CASE("NaiveMapping's Jacobians are the joint selections", "[transfer][gradient]") {
  CHECK(worst_jacobian_error(NaiveMapping<A2, A3>(), 20, 1) < 1e-8);
  CHECK(worst_jacobian_error(NaiveMapping<A3, A2>(), 20, 2) < 1e-8);
}

TEST_CASE("AnalyticMapping's Jacobians match central differences", "[transfer][gradient]") {
  // 2 -> 3 and 3 -> 2 (closed-form and uniform-curl IK), and a 2 -> 4 pair with unequal links.
  const double e23 = worst_jacobian_error(AnalyticMapping<A2, A3>(), 300, 3);
  const double e32 = worst_jacobian_error(AnalyticMapping<A3, A2>(), 300, 4);
  const double e24 = worst_jacobian_error(AnalyticMapping<A2, A4>(A2({0.6, 0.4}), A4::uniform(2.0)), 300, 5);
  INFO("2->3 " << e23 << ", 3->2 " << e32 << ", 2->4 " << e24);
  CHECK(e23 < 1e-5);
  CHECK(e32 < 1e-5);
  CHECK(e24 < 1e-5);
  // Without the null-space term T_a is the locked, damped pseudo-inverse alone.
  AnalyticMappingOptions plain;
  plain.nullspace_gain = 0;
  CHECK(worst_jacobian_error(AnalyticMapping<A2, A3>(A2::uniform(), A3::uniform(), plain), 100, 6) < 1e-5);
}

TEST_CASE("AnalyticMapping's branch-keeping T_a for a 2-joint target matches central differences",
          "[transfer][gradient]") {
  // d T_a / d a_src with the branch held, for 3 -> 2 and 4 -> 2 with unequal links; actions inside
  // (-1, 1) and source joints away from the limits, where T_a is smooth.
  auto worst = [](const auto& map, std::uint64_t seed) {
    using Map = std::decay_t<decltype(map)>;
    constexpr int N = Map::src_dof;
    Rng rng(seed);
    const double h = 1e-6;
    double w = 0;
    int switched = 0;
    for (int k = 0; k < 200; ++k) {
      Vector<double, 2> q;
      Vector<double, N> a;
      for (int i = 0; i < 2; ++i) q[i] = rng.uniform(-0.9, 0.9);
      for (int i = 0; i < N; ++i) a[i] = rng.uniform(-0.95, 0.95);
      const Vector<double, N> qs = map.map_joints(q);
      Elbow b = map.elbow_of(Vector<double, 2>(q * pi_v<double>));
      typename Map::ActionJacobian J, fd;
      static_cast<void>(map.map_action_on_branch(a, q, qs, b, &J));
      for (int j = 0; j < N; ++j) {
        Vector<double, N> hi = a, lo = a;
        hi[j] += h;
        lo[j] -= h;
        Elbow bh = b, bl = b;
        fd.col(j) = (map.map_action_on_branch(hi, q, qs, bh) - map.map_action_on_branch(lo, q, qs, bl)) / (2 * h);
        switched += bh != b || bl != b;  // where the branch changes T_a is not smooth
      }
      w = std::max(w, (J - fd).cwiseAbs().maxCoeff() / std::max(1.0, fd.cwiseAbs().maxCoeff()));
    }
    return std::pair{w, switched};
  };
  const auto [e32, s32] = worst(AnalyticMapping<A3, A2>(), 7);
  const auto [e42, s42] = worst(AnalyticMapping<A4, A2>(A4::uniform(), A2({0.6, 0.4})), 8);
  std::printf("branch-keeping T_a Jacobian: worst 3->2 %.2e, 4->2 %.2e; differences across a branch change %d, %d\n",
              e32, e42, s32, s42);
  CHECK(e32 < 1e-5);
  CHECK(e42 < 1e-5);
  CHECK(s32 + s42 == 0);  // every column compared on one branch
}

TEST_CASE("the learned Mapping's Jacobians match central differences", "[transfer][gradient]") {
  MappingConfig cfg;
  cfg.seed = 7;
  Mapping<A2, A3, 16> plain(A2::uniform(), A3::uniform(), cfg);
  CHECK(worst_jacobian_error(plain, 100, 8) < 1e-5);
  Mapping<A2, A3, 16> refined = plain;
  refined.set_refine_action(true);
  CHECK(worst_jacobian_error(refined, 100, 9) < 1e-5);
  Mapping<A3, A2, 16> reverse(A3::uniform(), A2::uniform(), cfg);
  reverse.set_refine_action(true);
  CHECK(worst_jacobian_error(reverse, 100, 10) < 1e-5);
}

TEST_CASE("the learned Mapping's refined T_s has the converged refinement's Jacobian", "[transfer][gradient]") {
  // Where the refinement lands on the end-effector constraint with no joint at a limit and the
  // source arm away from its singular straight pose, the documented first-order formula is the
  // derivative. The refinement stops within 1e-7 of the constraint, so the differences take a
  // step of 1e-3 (noise ~1e-4) and the bound is 1e-3: a formula without the null-space or the
  // reach factor is off by order 1. Samples where the refined point changes branch within the
  // step are skipped.
  MappingConfig cfg;
  cfg.seed = 7;
  cfg.refine_iterations = 50;
  const Mapping<A2, A3, 16> map(A2::uniform(), A3::uniform(), cfg);
  Rng rng(12);
  double worst = 0;
  int used = 0;
  for (int k = 0; k < 200; ++k) {
    Vector<double, 3> q;
    for (int i = 0; i < 3; ++i) q[i] = rng.uniform(-0.8, 0.8);
    Eigen::Matrix<double, 2, 3> J;
    const Vector<double, 2> s = map.map_joints(q, &J);
    if (s.cwiseAbs().maxCoeff() > 0.9 || std::abs(s[1]) < 0.1) continue;
    auto differences = [&](double h) {
      Eigen::Matrix<double, 2, 3> fd;
      for (int j = 0; j < 3; ++j) {
        Vector<double, 3> hi = q, lo = q;
        hi[j] += h;
        lo[j] -= h;
        fd.col(j) = (map.map_joints(hi) - map.map_joints(lo)) / (2 * h);
      }
      return fd;
    };
    const Eigen::Matrix<double, 2, 3> fd = differences(1e-3);
    // A step that straddles a switch of the refined solution's branch (the guess crossing into
    // the other basin) shows as differences that depend on the step.
    if ((fd - differences(5e-4)).cwiseAbs().maxCoeff() > 0.1 * std::max(1.0, fd.cwiseAbs().maxCoeff())) continue;
    worst = std::max(worst, (J - fd).cwiseAbs().maxCoeff() / std::max(1.0, fd.cwiseAbs().maxCoeff()));
    ++used;
  }
  INFO(used << " interior samples, worst " << worst);
  CHECK(used >= 40);
  CHECK(worst < 1e-3);
}

TEST_CASE("PlanarArm's IK Jacobian matches central differences", "[kinematics][gradient]") {
  Rng rng(13);
  const A2 two({0.6, 0.4});
  const A3 three = A3::uniform();
  double worst2 = 0, worst3 = 0;
  for (int k = 0; k < 200; ++k) {
    const double r = rng.uniform(0.3, 0.95), t = rng.uniform(-3.0, 3.0);
    const Eigen::Vector2d p(r * std::cos(t), r * std::sin(t));
    const Elbow e = k % 2 ? Elbow::positive : Elbow::negative;
    A2::IkJacobian G2;
    A3::IkJacobian G3;
    static_cast<void>(two.inverse_kinematics(p, e, {}, &G2));
    static_cast<void>(three.inverse_kinematics(p, e, {}, &G3));
    A2::IkJacobian F2;
    A3::IkJacobian F3;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d hi = p, lo = p;
      hi[j] += 1e-7;
      lo[j] -= 1e-7;
      F2.col(j) = (two.inverse_kinematics(hi, e).q - two.inverse_kinematics(lo, e).q) / 2e-7;
      F3.col(j) = (three.inverse_kinematics(hi, e).q - three.inverse_kinematics(lo, e).q) / 2e-7;
    }
    worst2 = std::max(worst2, (G2 - F2).cwiseAbs().maxCoeff() / std::max(1.0, F2.cwiseAbs().maxCoeff()));
    worst3 = std::max(worst3, (G3 - F3).cwiseAbs().maxCoeff() / std::max(1.0, F3.cwiseAbs().maxCoeff()));
  }
  INFO("closed form " << worst2 << ", uniform curl " << worst3);
  CHECK(worst2 < 1e-5);
  CHECK(worst3 < 1e-5);
}
