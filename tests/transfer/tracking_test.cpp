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

// AnalyticMapping without map_action_on_branch: the tracked T_s with T_a's Jacobian form.
template <class M>
struct TrackedJacobianMapping : StatelessMapping<M> {
  auto map_joints_near(const Vector<typename M::Scalar, M::dst_dof>& q, const Vector<typename M::Scalar, M::src_dof>& prev) const {
    return this->m.map_joints_near(q, prev);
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
static_assert(Transferred<ScriptedReach<Arm3>, AnalyticMapping<Arm3, Arm2>>::follows_branch);
static_assert(Transferred<ScriptedReach<Arm4>, AnalyticMapping<Arm4, Arm2>>::follows_branch);
static_assert(!Transferred<ScriptedReach<Arm3>, AnalyticMapping<Arm3, Arm4>>::follows_branch);  // M >= 3: T_a's null space
static_assert(!Transferred<ScriptedReach<Arm2>, AnalyticMapping<Arm2, Arm2>>::follows_branch);  // not tracked
static_assert(!Transferred<ScriptedReach<Arm3>, Mapping<Arm3, Arm2>>::follows_branch);          // no map_action_on_branch
static_assert(Transferred<ScriptedReach<Arm3>, TrackedJacobianMapping<AnalyticMapping<Arm3, Arm2>>>::tracks_source);
static_assert(!Transferred<ScriptedReach<Arm3>, TrackedJacobianMapping<AnalyticMapping<Arm3, Arm2>>>::follows_branch);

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

TEST_CASE("Tracking keeps at least 90% of a redundant scripted source's Push success, stateless at most 80%",
          "[transfer][tracking]") {
  const int K = 500;
  const std::uint64_t seed = 12345;
  auto kept = [&]<int N, int M>(std::integral_constant<int, N>, std::integral_constant<int, M>) {
    using Src = PlanarArm<N>;
    using Dst = PlanarArm<M>;
    using Map = AnalyticMapping<Src, Dst>;
    const ScriptedPush<Src> ctl;
    const double own = evaluate(ctl, Env<Src, Task<Push>>{}, K, seed).success_rate;
    const Transferred<ScriptedPush<Src>, Map> tracked(ctl, Map{});
    const Transferred<ScriptedPush<Src>, StatelessMapping<Map>> stateless(ctl, StatelessMapping<Map>{Map{}});
    const double tr = evaluate(tracked, Env<Dst, Task<Push>>{}, K, seed).success_rate / own;
    const double st = evaluate(stateless, Env<Dst, Task<Push>>{}, K, seed).success_rate / own;
    std::printf("scripted Push %d -> %d (K=%d): source %.3f; kept: tracked %.3f, stateless %.3f\n", N, M, K, own, tr, st);
    return std::pair{tr, st};
  };
  // Measured: 3 -> 2 0.944 / 0.690, 4 -> 3 0.982 / 0.650, 4 -> 2 0.918 / 0.600, 3 -> 4 0.996 / 0.726.
  const auto [t32, s32] = kept(std::integral_constant<int, 3>{}, std::integral_constant<int, 2>{});
  const auto [t43, s43] = kept(std::integral_constant<int, 4>{}, std::integral_constant<int, 3>{});
  const auto [t42, s42] = kept(std::integral_constant<int, 4>{}, std::integral_constant<int, 2>{});
  const auto [t34, s34] = kept(std::integral_constant<int, 3>{}, std::integral_constant<int, 4>{});
  CHECK(t32 >= 0.90);
  CHECK(t43 >= 0.95);
  CHECK(t42 >= 0.90);
  CHECK(t34 >= 0.95);
  CHECK(s32 <= 0.75);
  CHECK(s43 <= 0.75);
  CHECK(s42 <= 0.75);
  CHECK(s34 <= 0.8);
}

TEST_CASE("A 2-joint target that keeps to a branch goes round its base joint's limit, where T_a's Jacobian form stops",
          "[transfer][tracking]") {
  // Both track the source; with the Jacobian form, the target stops where the source's end-effector
  // path needs its base past +-pi. Keeping to a branch, it swings onto the other one there.
  using E = Env<Arm2, Task<Push>>;
  auto run = [](auto t) {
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
    return std::pair{failures, at_limit};
  };
  using Map = AnalyticMapping<Arm3, Arm2>;
  const auto [f_branch, l_branch] = run(Transferred<ScriptedPush<Arm3>, Map>(ScriptedPush<Arm3>{}, Map{}));
  const auto [f_jac, l_jac] = run(Transferred<ScriptedPush<Arm3>, TrackedJacobianMapping<Map>>(
      ScriptedPush<Arm3>{}, TrackedJacobianMapping<Map>{{Map{}}}));
  std::printf("scripted Push 3 -> 2, tracked, 500 episodes: keeping to a branch %d failures (%d with the base at +-pi), "
              "Jacobian form %d (%d)\n", f_branch, l_branch, f_jac, l_jac);
  // Measured: keeping to a branch 28 failures (0 at the limit), the Jacobian form 37 (36).
  CHECK(f_jac > 0);
  CHECK(l_jac >= 0.9 * f_jac);  // the Jacobian form's failures are at the limit ...
  CHECK(l_branch <= 0.2 * l_jac);  // ... and keeping to a branch removes most of them
  CHECK(f_branch < f_jac);
}
