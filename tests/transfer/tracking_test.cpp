// Transferred tracks a redundant source arm's configuration: which compositions track, the
// tracked T_s keeping the target's end effector, reset, evaluate on a stateful policy, and the
// success the tracking keeps against a stateless T_s.
#include "transfer_test_support.hpp"

#include <armxfer/env/scripted.hpp>
#include <armxfer/rl/evaluate.hpp>
#include <armxfer/transfer/analytic_mapping.hpp>
#include <armxfer/transfer/mapping.hpp>
#include <armxfer/transfer/naive_mapping.hpp>
#include <armxfer/transfer/transferred.hpp>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

using namespace armxfer;
using transfer_test::run_sequential;

namespace {

using Arm2 = PlanarArm<2>;
using Arm3 = PlanarArm<3>;
using Arm4 = PlanarArm<4>;

// AnalyticMapping without map_joints_near: the same T_s and T_a, stateless.
template <class M>
struct StatelessMapping {
  using source_arm = typename M::source_arm;
  using target_arm = typename M::target_arm;
  using Scalar = typename M::Scalar;
  static constexpr int src_dof = M::src_dof;
  static constexpr int dst_dof = M::dst_dof;
  M m;
  auto map_joints(const Vector<Scalar, dst_dof>& q) const { return m.map_joints(q); }
  auto unmap_joints(const Vector<Scalar, src_dof>& q) const { return m.unmap_joints(q); }
  auto map_action(const Vector<Scalar, src_dof>& a, const Vector<Scalar, dst_dof>& q) const { return m.map_action(a, q); }
  auto map_action(const Vector<Scalar, src_dof>& a, const Vector<Scalar, dst_dof>& q,
                  const Vector<Scalar, src_dof>& qs) const {
    return m.map_action(a, q, qs);
  }
  auto unmap_action(const Vector<Scalar, dst_dof>& a, const Vector<Scalar, src_dof>& q) const {
    return m.unmap_action(a, q);
  }
};

// A source Reach policy that only moves the 3-joint arm in its null space (the end effector stays).
struct NullSpacePolicy {
  static constexpr int obs_dim = 5;
  static constexpr int act_dim = 3;
  Vector<float, 3> act(const Vector<float, 5>& obs) const {
    const Arm3 arm = Arm3::uniform();
    const Eigen::Matrix<float, 2, 3> J = arm.jacobian(Vector<float, 3>(obs.head<3>() * pi_v<float>));
    const Eigen::Matrix<float, 3, 3> P =
        Eigen::Matrix<float, 3, 3>::Identity() - J.completeOrthogonalDecomposition().pseudoInverse() * J;
    Vector<float, 3> n = P * Vector<float, 3>(1, -1, 1);
    return n / std::max(n.cwiseAbs().maxCoeff(), 1e-6f);
  }
};

}  // namespace

static_assert(Transferred<ScriptedReach<Arm3>, AnalyticMapping<Arm3, Arm2>>::tracks_source);
static_assert(Transferred<ScriptedReach<Arm3>, Mapping<Arm3, Arm4>>::tracks_source);
static_assert(!Transferred<ScriptedReach<Arm2>, AnalyticMapping<Arm2, Arm3>>::tracks_source);  // N = 2: no family
static_assert(!Transferred<ScriptedReach<Arm3>, NaiveMapping<Arm3, Arm2>>::tracks_source);    // no map_joints_near
static_assert(!Transferred<ScriptedReach<Arm3>, StatelessMapping<AnalyticMapping<Arm3, Arm2>>>::tracks_source);

TEST_CASE("A tracked T_s follows the source policy's null-space motion and keeps the target's end effector",
          "[transfer][tracking]") {
  const AnalyticMapping<Arm3, Arm2> map;
  Transferred<NullSpacePolicy, AnalyticMapping<Arm3, Arm2>> t(NullSpacePolicy{}, map);
  Env<Arm2, Task<Reach>> env;
  auto obs = env.reset(7);
  t.reset();
  const Vector<float, 3> first = t.source_observation(obs).head<3>();
  CHECK((first - map.map_joints(obs.head<2>())).norm() == 0.0f);  // the first step is T_s itself
  for (int k = 0; k < 10; ++k) obs = env.step(t.act(obs)).observation;
  const Vector<float, 3> tracked = t.source_observation(obs).head<3>();
  const Vector<float, 3> stateless = map.map_joints(obs.head<2>());
  const Arm3 src = Arm3::uniform();
  const Vector<float, 2> ee_dst = env.end_effector() / float(env.arm().reach());
  // The source posture moved (0.1 rad of null-space motion per step) ...
  CHECK((tracked - stateless).cwiseAbs().maxCoeff() > 0.1f);
  // ... on the target's end effector (the target itself barely moved: T_a of a null-space action).
  CHECK((src.end_effector(Vector<float, 3>(tracked * pi_v<float>)) / float(src.reach()) - ee_dst).norm() < 1e-4f);
  CHECK((src.end_effector(Vector<float, 3>(first * pi_v<float>)) / float(src.reach()) - ee_dst).norm() < 0.02f);
  // reset() forgets the track.
  t.reset();
  CHECK((t.source_observation(obs).head<3>() - stateless).norm() == 0.0f);
}

TEST_CASE("evaluate gives each episode of a stateful policy its own reset copy", "[transfer][tracking]") {
  const auto t = make_transferred<Env<Arm2, Task<Push>>>(ScriptedPush<Arm3>{}, AnalyticMapping<Arm3, Arm2>{});
  const int K = 24;
  const EvalStats s = evaluate(t, Env<Arm2, Task<Push>>{}, K, 5);
  auto one = t;
  const auto seq = run_sequential(one, Env<Arm2, Task<Push>>{}, K, 5);
  CHECK(s.episodes == K);
  CHECK(std::lround(s.success_rate * K) == seq.successes);
  CHECK(s.mean_length == Approx(seq.mean_length).epsilon(1e-12));
  // The same bits on a second call (the copies start from `t`, which evaluate leaves untouched).
  const EvalStats again = evaluate(t, Env<Arm2, Task<Push>>{}, K, 5);
  CHECK(again.returns == s.returns);
}

TEST_CASE("Tracking keeps at least 85% of a redundant scripted source's Push success, stateless at most 80%",
          "[transfer][tracking]") {
  const int K = 500;
  const std::uint64_t seed = 12345;
  auto kept = [&]<int N, int M>(std::integral_constant<int, N>, std::integral_constant<int, M>) {
    using Src = PlanarArm<N>;
    using Dst = PlanarArm<M>;
    const ScriptedPush<Src> ctl;
    const double own = evaluate(ctl, Env<Src, Task<Push>>{}, K, seed).success_rate;
    const Transferred<ScriptedPush<Src>, AnalyticMapping<Src, Dst>> tracked(ctl, AnalyticMapping<Src, Dst>{});
    const Transferred<ScriptedPush<Src>, StatelessMapping<AnalyticMapping<Src, Dst>>> stateless(
        ctl, StatelessMapping<AnalyticMapping<Src, Dst>>{AnalyticMapping<Src, Dst>{}});
    const double tr = evaluate(tracked, Env<Dst, Task<Push>>{}, K, seed).success_rate / own;
    const double st = evaluate(stateless, Env<Dst, Task<Push>>{}, K, seed).success_rate / own;
    std::printf("scripted Push %d -> %d (K=%d): source %.3f; kept: tracked %.3f, stateless %.3f\n", N, M, K, own, tr, st);
    return std::pair{tr, st};
  };
  // Measured: 3 -> 2 0.926 / 0.690, 4 -> 3 0.982 / 0.650, 4 -> 2 0.894 / 0.600, 3 -> 4 0.996 / 0.726.
  const auto [t32, s32] = kept(std::integral_constant<int, 3>{}, std::integral_constant<int, 2>{});
  const auto [t43, s43] = kept(std::integral_constant<int, 4>{}, std::integral_constant<int, 3>{});
  const auto [t42, s42] = kept(std::integral_constant<int, 4>{}, std::integral_constant<int, 2>{});
  const auto [t34, s34] = kept(std::integral_constant<int, 3>{}, std::integral_constant<int, 4>{});
  CHECK(t32 >= 0.90);
  CHECK(t43 >= 0.95);
  CHECK(t42 >= 0.85);
  CHECK(t34 >= 0.95);
  CHECK(s32 <= 0.75);
  CHECK(s43 <= 0.75);
  CHECK(s42 <= 0.75);
  CHECK(s34 <= 0.8);
}

TEST_CASE("What bounds tracking going down to 2 joints: the failures end with the target's base at +-pi",
          "[transfer][tracking]") {
  // The 2-joint target follows the source's end-effector path, and where that path needs its base
  // joint past +-pi it stops: going the other way round is a plan no mapping of single steps makes.
  Transferred<ScriptedPush<Arm3>, AnalyticMapping<Arm3, Arm2>> t(ScriptedPush<Arm3>{}, AnalyticMapping<Arm3, Arm2>{});
  using E = Env<Arm2, Task<Push>>;
  int failures = 0, at_limit = 0;
  for (int k = 0; k < 500; ++k) {
    E env;
    auto obs = env.reset(VecEnv<E>::episode_seed(12345, k, 0));
    t.reset();
    for (;;) {
      const auto r = env.step(t.act(obs));
      obs = r.observation;
      if (r.terminated) break;
      if (r.truncated) {
        ++failures;
        at_limit += std::abs(std::abs(env.q()[0]) - pi_v<float>) < 1e-3f;
        break;
      }
    }
  }
  std::printf("scripted Push 3 -> 2, tracked: %d failures of 500, %d with the base joint at +-pi\n", failures, at_limit);
  // Measured: 37 failures, 36 at the limit.
  CHECK(failures > 0);
  CHECK(at_limit >= 0.9 * failures);
}
