#include <armxfer/core/concepts.hpp>
#include <armxfer/env/scripted.hpp>

#include <catch2/catch.hpp>
#include <algorithm>
#include <cstdint>
#include <cstdio>

using namespace armxfer;

static_assert(PolicyFor<ScriptedReach<PlanarArm<2>>, Env<PlanarArm<2>, Task<Reach>>>);
static_assert(PolicyFor<ScriptedReach<PlanarArm<3>>, Env<PlanarArm<3>, Task<Reach>>>);
static_assert(PolicyFor<ScriptedReach<PlanarArm<7>>, Env<PlanarArm<7>, Task<Reach>>>);
static_assert(PolicyFor<ScriptedPush<PlanarArm<2>>, Env<PlanarArm<2>, Task<Push>>>);
static_assert(PolicyFor<ScriptedPush<PlanarArm<3>>, Env<PlanarArm<3>, Task<Push>>>);
static_assert(!PolicyFor<ScriptedReach<PlanarArm<2>>, Env<PlanarArm<3>, Task<Reach>>>);
static_assert(!PolicyFor<ScriptedReach<PlanarArm<2>>, Env<PlanarArm<2>, Task<Push>>>);
static_assert(check_policy_for<ScriptedPush<PlanarArm<3>>, Env<PlanarArm<3>, Task<Push>>>());

namespace {

struct Outcome {
  int episodes = 0;
  int successes = 0;
  int touched_in_approach = 0;  // Push: episodes whose ball moved while the controller approached
  double mean_length = 0;
  int max_length = 0;
  [[nodiscard]] double rate() const { return double(successes) / episodes; }
};

// Runs episodes with seeds 0 .. episodes-1; `reset_policy` false leaves the policy to notice the new
// episode from the observation alone.
template <class E, class P>
Outcome run_episodes(int episodes, bool reset_policy = true) {
  E env;
  P policy(env);
  Outcome out;
  out.episodes = episodes;
  long steps = 0;
  for (int seed = 0; seed < episodes; ++seed) {
    auto obs = env.reset(static_cast<std::uint64_t>(seed));
    if (reset_policy) policy.reset();
    bool touched = false;
    for (;;) {
      const auto a = policy.act(obs);
      REQUIRE(a.allFinite());
      REQUIRE(a.cwiseAbs().maxCoeff() <= 1.0f + 1e-6f);
      if constexpr (std::is_same_v<typename E::task_type, Task<Push>>) {
        const bool approaching = policy.phase() == P::Phase::approach;
        const auto ball = env.ball();
        const auto r = env.step(a);
        if (approaching && (env.ball() - ball).norm() > 1e-6f) touched = true;
        obs = r.observation;
        if (r.terminated || r.truncated) {
          out.successes += r.terminated;
          break;
        }
      } else {
        const auto r = env.step(a);
        obs = r.observation;
        if (r.terminated || r.truncated) {
          out.successes += r.terminated;
          break;
        }
      }
    }
    steps += env.steps();
    out.max_length = std::max(out.max_length, int(env.steps()));
    out.touched_in_approach += touched;
  }
  out.mean_length = double(steps) / episodes;
  return out;
}

}  // namespace

TEST_CASE("ScriptedReach succeeds in >= 99% of 1000 seeded episodes for N = 2, 3, 7", "[env][scripted]") {
  const Outcome r2 = run_episodes<Env<PlanarArm<2>, Task<Reach>>, ScriptedReach<PlanarArm<2>>>(1000);
  const Outcome r3 = run_episodes<Env<PlanarArm<3>, Task<Reach>>, ScriptedReach<PlanarArm<3>>>(1000);
  const Outcome r7 = run_episodes<Env<PlanarArm<7>, Task<Reach>>, ScriptedReach<PlanarArm<7>>>(1000);
  std::printf("ScriptedReach success: N=2 %.3f, N=3 %.3f, N=7 %.3f (mean lengths %.1f, %.1f, %.1f; longest %d, %d, %d)\n",
              r2.rate(), r3.rate(), r7.rate(), r2.mean_length, r3.mean_length, r7.mean_length, r2.max_length,
              r3.max_length, r7.max_length);
  CHECK(r2.rate() >= 0.99);
  CHECK(r3.rate() >= 0.99);
  CHECK(r7.rate() >= 0.99);
  // Bounded joint steps to the nearest IK solution: every joint moves at once, so no episode
  // takes more than ceil(2 pi / dq_max) = 63 steps, whatever N.
  CHECK(r2.max_length <= 63);
  CHECK(r3.max_length <= 63);
  CHECK(r7.max_length <= 63);
}

TEST_CASE("ScriptedReach is a policy of the observation: it re-plans on a new target without reset",
          "[env][scripted]") {
  const Outcome r = run_episodes<Env<PlanarArm<3>, Task<Reach>>, ScriptedReach<PlanarArm<3>>>(200, false);
  std::printf("ScriptedReach without reset, N=3: success %.3f\n", r.rate());
  CHECK(r.rate() >= 0.99);

  Env<PlanarArm<2>, Task<Reach>> env;
  ScriptedReach<PlanarArm<2>> policy(env);
  const auto obs = env.reset(17);
  policy.act(obs);
  // The goal configuration's end effector is the target recovered from the observation.
  CHECK((env.arm().end_effector(policy.goal()) - env.target()).norm() < 1e-4f);
  // Its goal is the IK branch nearest in max-joint distance.
  const auto pos = env.arm().inverse_kinematics(env.target(), Elbow::positive).q;
  const auto neg = env.arm().inverse_kinematics(env.target(), Elbow::negative).q;
  const float dpos = (pos - env.q()).cwiseAbs().maxCoeff(), dneg = (neg - env.q()).cwiseAbs().maxCoeff();
  CHECK((policy.goal() - env.q()).cwiseAbs().maxCoeff() == Approx(std::min(dpos, dneg)).margin(1e-4));
}

TEST_CASE("ScriptedPush pushes the ball onto the target in 99% of 200 seeded episodes (N = 2, 3)", "[env][scripted]") {
  const Outcome p2 = run_episodes<Env<PlanarArm<2>, Task<Push>>, ScriptedPush<PlanarArm<2>>>(200);
  const Outcome p3 = run_episodes<Env<PlanarArm<3>, Task<Push>>, ScriptedPush<PlanarArm<3>>>(200);
  std::printf("ScriptedPush success: N=2 %.3f, N=3 %.3f (mean lengths %.1f, %.1f); approach touches %d, %d\n",
              p2.rate(), p3.rate(), p2.mean_length, p3.mean_length, p2.touched_in_approach, p3.touched_in_approach);
  CHECK(p2.rate() >= 0.99);
  CHECK(p3.rate() >= 0.99);
  // The approach plans keep the end effector off the ball.
  CHECK(p2.touched_in_approach == 0);
  CHECK(p3.touched_in_approach == 0);
}

TEST_CASE("ScriptedPush notices a new episode from the observation alone", "[env][scripted]") {
  const Outcome p = run_episodes<Env<PlanarArm<2>, Task<Push>>, ScriptedPush<PlanarArm<2>>>(100, false);
  std::printf("ScriptedPush without reset, N=2: success %.3f\n", p.rate());
  CHECK(p.rate() >= 0.99);
}

TEST_CASE("ScriptedPush settings are validated, naming the field", "[env][scripted]") {
  ScriptedPushConfig bad;
  bad.push_step = -1;
  CHECK_THROWS_WITH(ScriptedPush<PlanarArm<2>>(PlanarArm<2>::uniform(), PushParams{}, bad),
                    Catch::Contains("scripted_push.push_step"));
  ScriptedPushConfig gap;
  gap.align_gap = 0.01;
  CHECK_THROWS_WITH(ScriptedPush<PlanarArm<3>>(PlanarArm<3>::uniform(), PushParams{}, gap),
                    Catch::Contains("scripted_push.align_gap"));
  CHECK_THROWS_WITH(ScriptedReach<PlanarArm<2>>(PlanarArm<2>::uniform(), 0.0), Catch::Contains("dq_max"));
}

TEST_CASE("scripted controllers work for other reaches and link lengths", "[env][scripted]") {
  const PlanarArm<3> arm({0.9f, 0.7f, 0.4f});  // reach 2, unequal links
  Env<PlanarArm<3>, Task<Reach>> env(arm);
  ScriptedReach<PlanarArm<3>> reach(env);
  int ok = 0;
  for (int seed = 0; seed < 200; ++seed) {
    auto obs = env.reset(static_cast<std::uint64_t>(seed));
    for (;;) {
      const auto r = env.step(reach.act(obs));
      obs = r.observation;
      if (r.terminated || r.truncated) {
        ok += r.terminated;
        break;
      }
    }
  }
  std::printf("ScriptedReach, unequal links of reach 2: %d of 200\n", ok);
  CHECK(ok >= 198);

  Env<PlanarArm<2>, Task<Push>> push_env(PlanarArm<2>::uniform(2.0f));
  ScriptedPush<PlanarArm<2>> push(push_env);
  int pushed = 0;
  for (int seed = 0; seed < 100; ++seed) {
    auto obs = push_env.reset(static_cast<std::uint64_t>(seed));
    push.reset();
    for (;;) {
      const auto r = push_env.step(push.act(obs));
      obs = r.observation;
      if (r.terminated || r.truncated) {
        pushed += r.terminated;
        break;
      }
    }
  }
  std::printf("ScriptedPush, reach 2: %d of 100\n", pushed);
  CHECK(pushed >= 95);
}
