// A third task, defined in hold_task.hpp outside the library, runs through Env and VecEnv with its
// own state: the hold counter is stepped, observed, saved and restored like the arm's fields.
#include "hold_task.hpp"

#include <armxfer/env/vec_env.hpp>
#include <armxfer/io/binary.hpp>

#include <catch2/catch.hpp>

using namespace armxfer;
using hold_task::Hold;

namespace {
using Hold2 = Env<PlanarArm<2>, Task<Hold>>;
using Hold3 = Env<PlanarArm<3>, Task<Hold>>;

static_assert(Environment<Hold2>);
static_assert(Environment<Hold3>);
static_assert(Hold3::obs_dim == 6 && Hold3::layout.held.offset == 5);
static_assert(std::is_same_v<Hold3::State, hold_task::HoldState<float, 3>>);
// Only tasks whose state has a ball offer `ball()`.
template <class E>
concept HasBall = requires(const E& e) { e.ball(); };
static_assert(!HasBall<Hold2>);
static_assert(HasBall<Env<PlanarArm<2>, Task<Push>>>);
static_assert(!HasBall<Env<PlanarArm<2>, Task<Reach>>>);

// Moves the joints straight to an inverse-kinematics solution of the target (inside [-pi, pi], so
// the path never meets a joint limit), then holds still.
template <class E>
typename E::Action toward_target(const E& env) {
  const auto goal = env.arm().inverse_kinematics(env.target(), Elbow::positive).q;
  return ((goal - env.q()) / float(env.task().params.dq_max)).cwiseMax(-1.f).cwiseMin(1.f);
}
}  // namespace

TEST_CASE("the hold task counts consecutive steps at the target and ends in success", "[env][task]") {
  hold_task::HoldParams p;
  p.hold_steps = 4;
  Hold3 env(PlanarArm<3>::uniform(), Task<Hold>(p));
  int successes = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    auto o = env.reset(seed);
    REQUIRE(o[Hold3::layout.held.offset] == 0.f);
    int inside = 0;
    for (;;) {
      const auto r = env.step(toward_target(env));
      inside = r.distance < p.eps ? inside + 1 : 0;
      REQUIRE(r.observation[Hold3::layout.held.offset] == Approx(float(inside) / float(p.hold_steps)));
      REQUIRE(r.success == (inside >= p.hold_steps));
      if (r.terminated || r.truncated) {
        successes += r.success;
        break;
      }
    }
  }
  CHECK(successes == 20);
}

TEST_CASE("one VecEnv of the hold task matches single Envs, and its state restores bit for bit", "[env][task]") {
  constexpr Index B = 6;
  hold_task::HoldParams p;
  p.max_steps = 15;  // several auto-resets
  const Task<Hold> task(p);
  VecEnv<Hold2> vec(B, PlanarArm<2>::uniform(), task);
  std::vector<Hold2> single(B, Hold2(PlanarArm<2>::uniform(), task));
  vec.reset(7);
  std::vector<std::uint64_t> episode(B, 0);
  for (Index b = 0; b < B; ++b) REQUIRE(single[std::size_t(b)].reset(VecEnv<Hold2>::episode_seed(7, b, 0)) == vec.observations().col(b));
  Rng rng(11);
  Batch<float, 2> a(2, B);
  Bytes saved;
  VecEnv<Hold2> resumed(B, PlanarArm<2>::uniform(), task);
  for (int t = 0; t < 60; ++t) {
    for (Index b = 0; b < B; ++b)
      for (int j = 0; j < 2; ++j) a(j, b) = rng.uniform(-0.3f, 0.3f);
    if (t == 30) {
      ByteWriter w;
      vec.save_state(w);
      saved = w.bytes();
      ByteReader r(saved);
      resumed.load_state(r);
      r.expect_end("env state");
      REQUIRE(resumed.state().held.matrix() == vec.state().held.matrix());
    }
    vec.step(a);
    if (t >= 30) {
      resumed.step(a);
      REQUIRE(resumed.observations() == vec.observations());
      REQUIRE(resumed.rewards().matrix() == vec.rewards().matrix());
    }
    for (Index b = 0; b < B; ++b) {
      auto& e = single[std::size_t(b)];
      const auto r = e.step(a.col(b));
      REQUIRE(r.reward == vec.rewards()[b]);
      if (r.terminated || r.truncated)
        REQUIRE(e.reset(VecEnv<Hold2>::episode_seed(7, b, ++episode[std::size_t(b)])) == vec.observations().col(b));
      else
        REQUIRE(r.observation == vec.observations().col(b));
    }
  }
  CHECK(vec.episodes_finished(0) >= 3);
}

TEST_CASE("the hold task's parameters are validated by name", "[env][task]") {
  hold_task::HoldParams p;
  p.hold_steps = 0;
  CHECK_THROWS_WITH(Task<Hold>(p), Catch::Contains("task.hold_steps") && Catch::Contains("0"));
}
