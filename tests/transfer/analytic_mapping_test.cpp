#include <armxfer/core/random.hpp>
#include <armxfer/transfer/analytic_mapping.hpp>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

using namespace armxfer;

namespace {

template <int K>
Vector<float, K> random_joints(Rng& rng, float lo = -1.0f, float hi = 1.0f) {
  Vector<float, K> q;
  for (int i = 0; i < K; ++i) q[i] = rng.uniform<float>(lo, hi);
  return q;
}

// Smallest singular value of J / R.
template <class Arm>
float min_singular(const Arm& arm, const typename Arm::Configuration& q) {
  const Eigen::Matrix2f A = arm.jacobian(q) * arm.jacobian(q).transpose();
  return std::sqrt(std::max(0.0f, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2f>(A).eigenvalues()[0])) / arm.reach();
}

template <int N, int M>
void check_joint_mapping(int samples) {
  using Map = AnalyticMapping<PlanarArm<N>, PlanarArm<M>>;
  const Map map;
  Rng rng(100 + 10 * N + M);
  float worst = 0, worst_inv = 0;
  for (int s = 0; s < samples; ++s) {
    const Vector<float, M> qd = random_joints<M>(rng);
    const Vector<float, N> qs = map.map_joints(qd);
    REQUIRE(qs.allFinite());
    REQUIRE(qs.cwiseAbs().maxCoeff() <= 1.0f + 1e-6f);
    worst = std::max(worst, (map.source().end_effector(qs * pi_v<float>) - map.target().end_effector(qd * pi_v<float>)).norm());
    // The elbow rule: the source curl has the sign of the target's.
    if constexpr (N == 2) {
      if (std::abs(qd.template tail<M - 1>().sum()) > 1e-3f) {
        CHECK((qs[1] >= 0) == (qd.template tail<M - 1>().sum() >= 0));
      }
    }
    const Vector<float, N> qs2 = random_joints<N>(rng);
    const Vector<float, M> qd2 = map.unmap_joints(qs2);
    worst_inv = std::max(worst_inv,
                         (map.target().end_effector(qd2 * pi_v<float>) - map.source().end_effector(qs2 * pi_v<float>)).norm());
  }
  INFO(N << " -> " << M << ": worst FK error " << worst << ", inverse " << worst_inv);
  CHECK(worst < 2e-5f);
  CHECK(worst_inv < 2e-5f);
}

template <int N, int M>
void check_action_mapping(int samples) {
  using Map = AnalyticMapping<PlanarArm<N>, PlanarArm<M>>;
  const Map map;
  Rng rng(200 + 10 * N + M);
  int checked = 0, checked_inv = 0;
  float worst = 0, worst_inv = 0;
  for (int s = 0; s < samples; ++s) {
    const Vector<float, M> qd = random_joints<M>(rng, -0.9f, 0.9f);
    const Vector<float, N> qs = map.map_joints(qd);
    const Vector<float, N> a = random_joints<N>(rng, -0.3f, 0.3f);
    if (min_singular(map.target(), Vector<float, M>(qd * pi_v<float>)) > 0.1f) {
      const Vector<float, M> ad = map.map_action(a, qd);
      REQUIRE(ad.allFinite());
      // Same result with the source joints passed in.
      CHECK((map.map_action(a, qd, qs) - ad).norm() < 1e-6f);
      if (ad.cwiseAbs().maxCoeff() < 0.999f) {  // no clipping
        const Vector<float, 2> vs = map.source().jacobian(qs * pi_v<float>) * a;
        const Vector<float, 2> vd = map.target().jacobian(qd * pi_v<float>) * ad;
        worst = std::max(worst, (vs - vd).norm());
        ++checked;
      }
    }
    const Vector<float, N> qs2 = random_joints<N>(rng, -0.9f, 0.9f);
    const Vector<float, M> qd2 = map.unmap_joints(qs2);
    const Vector<float, M> ad2 = random_joints<M>(rng, -0.3f, 0.3f);
    if (min_singular(map.source(), Vector<float, N>(qs2 * pi_v<float>)) > 0.1f) {
      const Vector<float, N> as2 = map.unmap_action(ad2, qs2);
      if (as2.cwiseAbs().maxCoeff() < 0.999f) {
        const Vector<float, 2> vd = map.target().jacobian(qd2 * pi_v<float>) * ad2;
        const Vector<float, 2> vs = map.source().jacobian(qs2 * pi_v<float>) * as2;
        worst_inv = std::max(worst_inv, (vs - vd).norm());
        ++checked_inv;
      }
    }
  }
  INFO(N << " -> " << M << ": " << checked << " / " << checked_inv << " checked, worst displacement error " << worst
         << ", inverse " << worst_inv);
  CHECK(checked > samples / 4);
  CHECK(checked_inv > samples / 4);
  CHECK(worst < 1e-5f);
  CHECK(worst_inv < 1e-5f);
}

// Largest step of T_s along a smooth target trajectory, relative to the largest target step.
template <int N, int M, class Traj>
float max_step_ratio(const AnalyticMapping<PlanarArm<N>, PlanarArm<M>>& map, Traj traj, int steps, bool near = false) {
  Vector<float, N> prev = map.map_joints(traj(0.0f));
  Vector<float, M> prev_d = traj(0.0f);
  float worst = 0;
  for (int k = 1; k <= steps; ++k) {
    const float t = float(k) / float(steps);
    const Vector<float, M> qd = traj(t);
    const Vector<float, N> qs = near ? map.map_joints_near(qd, prev) : map.map_joints(qd);
    worst = std::max(worst, (qs - prev).cwiseAbs().maxCoeff() / std::max(1e-6f, (qd - prev_d).cwiseAbs().maxCoeff()));
    prev = qs;
    prev_d = qd;
  }
  return worst;
}

}  // namespace

TEST_CASE("AnalyticMapping T_s keeps the end effector: FK_src(T_s(q)) = FK_dst(q), and T_s^-1 likewise",
          "[transfer][analytic]") {
  check_joint_mapping<2, 3>(2000);
  check_joint_mapping<3, 2>(2000);
  check_joint_mapping<2, 5>(2000);
  check_joint_mapping<3, 3>(500);
}

TEST_CASE("AnalyticMapping T_a keeps the end-effector displacement: J_dst T_a(a) = J_src a", "[transfer][analytic]") {
  check_action_mapping<2, 3>(2000);
  check_action_mapping<3, 2>(2000);
  check_action_mapping<2, 5>(2000);
}

TEST_CASE("AnalyticMapping T_a clips by scaling and keeps the direction, and it is damped at singular poses",
          "[transfer][analytic]") {
  const AnalyticMapping<PlanarArm<2>, PlanarArm<3>> map;
  const Vector<float, 3> qd(0.1f, 0.3f, 0.2f);
  const Vector<float, 2> qs = map.map_joints(qd);
  const Vector<float, 2> a(1.0f, -1.0f);
  const Vector<float, 3> ad = map.map_action(a, qd);
  CHECK(ad.cwiseAbs().maxCoeff() <= 1.0f + 1e-6f);
  const Vector<float, 2> vs = map.source().jacobian(qs * pi_v<float>) * a;
  const Vector<float, 2> vd = map.target().jacobian(qd * pi_v<float>) * ad;
  CHECK(vs.normalized().dot(vd.normalized()) > 0.9999f);
  // At the straight (singular) pose a radial displacement cannot be produced: the result stays
  // finite and bounded.
  const Vector<float, 3> straight(0.2f, 0.0f, 0.0f);
  const Vector<float, 3> as = map.map_action(Vector<float, 2>(0.5f, 0.5f), straight);
  CHECK(as.allFinite());
  CHECK(as.cwiseAbs().maxCoeff() <= 1.0f);
  // A zero action maps to zero.
  CHECK(map.map_action(Vector<float, 2>::Zero(), qd).norm() == 0.0f);
}

TEST_CASE("AnalyticMapping T_s is continuous along smooth target trajectories", "[transfer][analytic]") {
  const float pi = pi_v<float>;
  // 2 -> 3: curl stays positive.
  const AnalyticMapping<PlanarArm<2>, PlanarArm<3>> m23;
  auto wave3 = [&](float t) {
    const float w = 2 * pi * t;
    return Vector<float, 3>(Vector<float, 3>(0.4f * std::sin(w), 0.5f + 0.3f * std::sin(2 * w), 0.4f + 0.2f * std::cos(w)) / pi);
  };
  const float r23 = max_step_ratio(m23, wave3, 4000);
  // Through the straight pose, where the curl changes sign and both source branches coincide.
  auto through_straight = [&](float t) { return Vector<float, 3>(Vector<float, 3>(0.3f, 0.6f - 1.2f * t, 0.6f - 1.2f * t) / pi); };
  const float r23s = max_step_ratio(m23, through_straight, 4000);
  // 3 -> 2: the 2-link target's elbow crosses zero (straight pose).
  const AnalyticMapping<PlanarArm<3>, PlanarArm<2>> m32;
  auto wave2 = [&](float t) {
    const float w = 2 * pi * t;
    return Vector<float, 2>(Vector<float, 2>(0.5f * std::sin(w), 1.2f * std::cos(w)) / pi);
  };
  const float r32 = max_step_ratio(m32, wave2, 4000);
  // 2 -> 5.
  const AnalyticMapping<PlanarArm<2>, PlanarArm<5>> m25;
  auto wave5 = [&](float t) {
    const float w = 2 * pi * t;
    Vector<float, 5> q;
    q << 0.5f * std::sin(w), 0.3f + 0.2f * std::sin(w), 0.4f, 0.2f + 0.1f * std::cos(3 * w), 0.3f * std::cos(w) + 0.35f;
    return Vector<float, 5>(q / pi);
  };
  const float r25 = max_step_ratio(m25, wave5, 4000);
  std::printf("AnalyticMapping continuity (max |dT_s| / |dq_dst|): 2->3 %.2f, 2->3 through straight %.2f, 3->2 %.2f, 2->5 %.2f\n",
              r23, r23s, r32, r25);
  // A jump would be a source step of order 1 against a target step of order 1e-3.
  CHECK(r23 < 20);
  CHECK(r23s < 60);
  CHECK(r32 < 20);
  CHECK(r25 < 20);
}

TEST_CASE("AnalyticMapping: where the target's curl changes sign away from the straight pose, the stateless rule "
          "jumps and map_joints_near does not",
          "[transfer][analytic]") {
  const AnalyticMapping<PlanarArm<2>, PlanarArm<3>> map;
  const float pi = pi_v<float>;
  auto flip = [&](float t) { return Vector<float, 3>(Vector<float, 3>(0.2f, 0.6f, -0.9f + 0.6f * t) / pi); };
  CHECK(max_step_ratio(map, flip, 2000) > 100);  // the documented jump of the elbow rule
  CHECK(max_step_ratio(map, flip, 2000, true) < 20);
  // map_joints_near also keeps the end effector.
  const Vector<float, 3> qd = flip(0.7f);
  const Vector<float, 2> qs = map.map_joints_near(qd, map.map_joints(flip(0.0f)));
  CHECK((map.source().end_effector(qs * pi) - map.target().end_effector(qd * pi)).norm() < 2e-5f);
}

TEST_CASE("AnalyticMapping works between arms of different reaches, in units of the reach", "[transfer][analytic]") {
  const AnalyticMapping<PlanarArm<2>, PlanarArm<3>> map(PlanarArm<2>({0.6f, 0.4f}), PlanarArm<3>({1.0f, 0.6f, 0.4f}));
  const Vector<float, 3> qd(0.1f, 0.2f, 0.3f);
  const Vector<float, 2> qs = map.map_joints(qd);
  CHECK((map.source().end_effector(qs * pi_v<float>) / 1.0f - map.target().end_effector(qd * pi_v<float>) / 2.0f).norm() <
        1e-5f);
}

TEST_CASE("AnalyticMapping options are validated, naming the field", "[transfer][analytic]") {
  AnalyticMappingOptions bad;
  bad.damping = -1;
  CHECK_THROWS_WITH((AnalyticMapping<PlanarArm<2>, PlanarArm<3>>(PlanarArm<2>::uniform(), PlanarArm<3>::uniform(), bad)),
                    Catch::Contains("analytic_mapping.damping"));
}

TEST_CASE("AnalyticMapping's branch-keeping T_a for a 2-joint target: the Jacobian step to first order, "
          "and the other branch where the base joint would turn through its limit",
          "[transfer][analytic]") {
  const AnalyticMapping<PlanarArm<3>, PlanarArm<2>> map;
  Rng rng(31);
  // Away from the limits, a small action gives the target step that T_a's Jacobian form gives: both
  // move the end effector as the source's moves, one exactly, the other to first order.
  float worst = 0;
  int runs = 0, kept_branch = 0;
  for (int k = 0; k < 200; ++k) {
    const Vector<float, 2> qd = random_joints<2>(rng, -0.7f, 0.7f);
    if (std::abs(qd[1]) < 0.1f) continue;  // near the straight pose both forms are damped differently
    const Vector<float, 3> qs = map.map_joints(qd);
    const Vector<float, 3> a = 0.2f * random_joints<3>(rng);
    Elbow b = map.elbow_of(Vector<float, 2>(qd * pi_v<float>));
    const Elbow b0 = b;
    const Vector<float, 2> on_branch = map.map_action_on_branch(a, qd, qs, b);
    ++runs;
    kept_branch += b == b0;
    worst = std::max(worst, (on_branch - map.map_action(a, qd, qs)).cwiseAbs().maxCoeff());
  }
  std::printf("branch-keeping T_a against the Jacobian form, %d samples: largest difference %.4f, branch kept %d\n",
              runs, worst, kept_branch);
  CHECK(worst < 0.005f);  // 0.0020 measured
  CHECK(runs > 150);
  CHECK(kept_branch == runs);  // away from the limits the branch never changes
  // At the limit: base at +pi - 0.01 on the negative branch (end effector at angle pi - beta), and
  // a source action that turns the end effector anticlockwise. The negative branch's goal needs the
  // base past +pi; the positive branch's, 2 beta back, is reached by swinging the elbow through the
  // straight pose. The source posture has its base well inside its range (map_joints_near from
  // one), so the action turns it freely.
  const Vector<float, 2> qd(1.0f - 0.01f / pi_v<float>, -0.4f);
  const Vector<float, 3> qs = map.map_joints_near(qd, Vector<float, 3>(0.6f, 0.15f, 0.15f));
  REQUIRE((map.source().end_effector(Vector<float, 3>(qs * pi_v<float>)) -
           map.target().end_effector(Vector<float, 2>(qd * pi_v<float>))).norm() < 1e-4f);
  REQUIRE(std::abs(qs[0]) < 0.9f);
  const Vector<float, 3> turn(1.0f, 0.0f, 0.0f);
  Elbow b = Elbow::negative;
  const Vector<float, 2> a = map.map_action_on_branch(turn, qd, qs, b);
  CHECK(b == Elbow::positive);
  CHECK(a[1] > 0.5f);  // the elbow swings towards (and through) the straight pose
  CHECK(a[0] < 0.0f);  // the base turns back, away from its limit
  CHECK(a.cwiseAbs().maxCoeff() <= 1.0f);
  // The same action from the middle of the range keeps the branch.
  const Vector<float, 2> mid(0.0f, -0.4f);
  Elbow bm = Elbow::negative;
  static_cast<void>(map.map_action_on_branch(turn, mid, map.map_joints(mid), bm));
  CHECK(bm == Elbow::negative);
}
