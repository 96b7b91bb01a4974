#include "transfer_test_support.hpp"

#include <armxfer/env/scripted.hpp>
#include <armxfer/nn/mlp.hpp>
#include <armxfer/rl/evaluate.hpp>
#include <armxfer/rl/gaussian_policy.hpp>
#include <armxfer/transfer/analytic_mapping.hpp>
#include <armxfer/transfer/transferred.hpp>

#include <catch2/catch.hpp>
#include <cstdio>

using namespace armxfer;
using transfer_test::run_sequential;

using Arm2 = PlanarArm<2>;
using Arm3 = PlanarArm<3>;
using Arm5 = PlanarArm<5>;
using Reach2 = Env<Arm2, Task<Reach>>;
using Reach3 = Env<Arm3, Task<Reach>>;
using Reach5 = Env<Arm5, Task<Reach>>;
using Push2 = Env<Arm2, Task<Push>>;
using Push3 = Env<Arm3, Task<Push>>;

// A Transferred policy for Env<SrcArm, T> through a mapping <SrcArm, DstArm> is a policy for Env<DstArm, T>.
static_assert(PolicyFor<Transferred<ScriptedReach<Arm2>, AnalyticMapping<Arm2, Arm3>>, Reach3>);
static_assert(PolicyFor<Transferred<ScriptedPush<Arm2>, AnalyticMapping<Arm2, Arm3>>, Push3>);
static_assert(PolicyFor<Transferred<ScriptedReach<Arm3>, AnalyticMapping<Arm3, Arm2>>, Reach2>);
static_assert(PolicyFor<Transferred<ScriptedReach<Arm2>, AnalyticMapping<Arm2, Arm5>>, Reach5>);
static_assert(PolicyFor<Transferred<GaussianPolicy<Mlp<10, 64, 64, 2>>, AnalyticMapping<Arm2, Arm3>>, Push3>);
static_assert(check_transferred_for<Transferred<ScriptedPush<Arm2>, AnalyticMapping<Arm2, Arm3>>, Push3>());
// ... and not for another arm or task.
static_assert(!PolicyFor<Transferred<ScriptedReach<Arm2>, AnalyticMapping<Arm2, Arm3>>, Reach2>);
static_assert(!PolicyFor<Transferred<ScriptedReach<Arm2>, AnalyticMapping<Arm2, Arm3>>, Push3>);
static_assert(!PolicyFor<Transferred<ScriptedReach<Arm2>, AnalyticMapping<Arm2, Arm3>>, Reach5>);
static_assert(Transferred<ScriptedPush<Arm2>, AnalyticMapping<Arm2, Arm5>>::obs_dim == 13);
static_assert(Transferred<ScriptedPush<Arm2>, AnalyticMapping<Arm2, Arm5>>::task_dim == 8);

TEST_CASE("Zero-shot Reach: ScriptedReach<2> through AnalyticMapping keeps >= 95% of its own success",
          "[transfer][zero_shot]") {
  const int K = 300;
  const std::uint64_t seed = 11;
  ScriptedReach<Arm2> own;
  const auto base = run_sequential(own, Reach2{}, K, seed);
  auto t23 = make_transferred<Reach3>(ScriptedReach<Arm2>{}, AnalyticMapping<Arm2, Arm3>{});
  const auto r23 = run_sequential(t23, Reach3{}, K, seed);
  auto t25 = make_transferred<Reach5>(ScriptedReach<Arm2>{}, AnalyticMapping<Arm2, Arm5>{});
  const auto r25 = run_sequential(t25, Reach5{}, K, seed);
  ScriptedReach<Arm3> own3;
  const auto base3 = run_sequential(own3, Reach3{}, K, seed);
  auto t32 = make_transferred<Reach2>(ScriptedReach<Arm3>{}, AnalyticMapping<Arm3, Arm2>{});
  const auto r32 = run_sequential(t32, Reach2{}, K, seed);
  std::printf("zero-shot Reach (K=%d): 2 on 2 %.3f (len %.1f); 2 on 3 %.3f (len %.1f); 2 on 5 %.3f (len %.1f); "
              "3 on 3 %.3f; 3 on 2 %.3f (len %.1f)\n",
              K, base.rate(), base.mean_length, r23.rate(), r23.mean_length, r25.rate(), r25.mean_length, base3.rate(),
              r32.rate(), r32.mean_length);
  CHECK(r23.rate() >= 0.95 * base.rate());
  CHECK(r25.rate() >= 0.95 * base.rate());
  // 3 -> 2 tracks the redundant source's configuration and keeps the 2-joint target to an elbow
  // branch (0.967 measured; tracking_test.cpp has the comparisons). The bound keeps 95% of the source.
  CHECK(r32.rate() >= 0.95 * base3.rate());
}

TEST_CASE("Zero-shot Push: ScriptedPush<2> through AnalyticMapping<2, 3> keeps >= 95% of its own success",
          "[transfer][zero_shot]") {
  const int K = 200;
  const std::uint64_t seed = 12;
  ScriptedPush<Arm2> own;
  const auto base = run_sequential(own, Push2{}, K, seed);
  auto t23 = make_transferred<Push3>(ScriptedPush<Arm2>{}, AnalyticMapping<Arm2, Arm3>{});
  const auto r23 = run_sequential(t23, Push3{}, K, seed);
  std::printf("zero-shot Push (K=%d): 2 on 2 %.3f (len %.1f); 2 on 3 %.3f (len %.1f)\n", K, base.rate(),
              base.mean_length, r23.rate(), r23.mean_length);
  CHECK(r23.rate() >= 0.95 * base.rate());
}

TEST_CASE("Transferred<GaussianPolicy> has a const act, works with evaluate, and equals the manual composition",
          "[transfer][zero_shot]") {
  using Net = Mlp<4, 64, 64, 2>;
  Rng rng(5);
  GaussianPolicy<Net> policy;
  policy.net = Net(rng);
  const AnalyticMapping<Arm2, Arm3> map;
  const auto t = make_transferred<Reach3>(policy, map);
  Reach3 env;
  const auto obs = env.reset(3);
  Vector<float, 4> src_obs;
  src_obs.head<2>() = map.map_joints(obs.head<3>());
  src_obs.tail<2>() = obs.tail<2>();
  CHECK((t.source_observation(obs) - src_obs).norm() == 0.0f);
  const Vector<float, 3> expected = clip_to_unit_box<float, 3>(map.map_action(policy.act(src_obs), obs.head<3>()));
  CHECK((t.act(obs) - expected).norm() < 1e-6f);
  CHECK(t.act(obs).cwiseAbs().maxCoeff() <= 1.0f);
  const EvalStats s = evaluate(t, env, 8, 1);
  CHECK(s.episodes == 8);
  CHECK(std::isfinite(s.mean_return));
}
