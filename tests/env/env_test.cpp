#include "hold_task.hpp"

#include <armxfer/env/vec_env.hpp>
#include <armxfer/core/random.hpp>

#include <catch2/catch.hpp>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

using namespace armxfer;

#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
// Counts heap allocations, to prove that stepping never allocates.
static std::atomic<long> g_allocations{0};
static void* counted_alloc(std::size_t n) noexcept {
  ++g_allocations;
  return std::malloc(n ? n : 1);
}
// Every replaceable form, so allocation and deallocation always match (ASan checks that).
void* operator new(std::size_t n) {
  if (void* p = counted_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = counted_alloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

static_assert(Environment<Env<PlanarArm<2>, Task<Reach>>>);
static_assert(Environment<Env<PlanarArm<3>, Task<Reach>>>);
static_assert(Environment<Env<PlanarArm<7>, Task<Reach>>>);
static_assert(Environment<Env<PlanarArm<2>, Task<Push>>>);
static_assert(Environment<Env<PlanarArm<3>, Task<Push>>>);
static_assert(Environment<Env<PlanarArm<7>, Task<Push>>>);
static_assert(Env<PlanarArm<3>, Task<Reach>>::obs_dim == 5 && Env<PlanarArm<3>, Task<Reach>>::act_dim == 3);
static_assert(Env<PlanarArm<2>, Task<Push>>::obs_dim == 10);
static_assert(Env<PlanarArm<3>, Task<Push>>::layout.ball.offset == 5);

using Reach2 = Env<PlanarArm<2>, Task<Reach>>;
using Reach3 = Env<PlanarArm<3>, Task<Reach>>;
using Push2 = Env<PlanarArm<2>, Task<Push>>;
using Push3 = Env<PlanarArm<3>, Task<Push>>;

TEST_CASE("Reach observation layout and reward follow the report", "[env]") {
  Reach2 env;
  const auto o0 = env.reset(5);
  CHECK(o0.head<2>().isApprox(env.q() / float(M_PI)));
  CHECK(o0.tail<2>().isApprox(env.target() - env.end_effector()));
  const Reach2::Action a(0.5f, -2.0f);  // second entry is clipped to -1
  const auto q0 = env.q();
  const auto r = env.step(a);
  const Eigen::Vector2f expected_q(q0[0] + 0.05f, q0[1] - 0.1f);
  CHECK(env.q().isApprox(expected_q.cwiseMax(-float(M_PI)).cwiseMin(float(M_PI)), 1e-6f));
  const float d = (env.target() - env.end_effector()).norm();
  CHECK(r.distance == Approx(d).epsilon(1e-5));
  CHECK(r.reward == Approx(-d - 0.01f * (0.25f + 1.0f)).epsilon(1e-5));
  CHECK_FALSE(r.terminated);
  CHECK_FALSE(r.truncated);
  CHECK(r.observation.tail<2>().isApprox(env.target() - env.end_effector(), 1e-5f));
}

TEST_CASE("joints are clipped to [-pi, pi]", "[env]") {
  Reach3 env;
  env.reset(1);
  for (int i = 0; i < 100; ++i) env.step(Reach3::Action::Constant(1.0f));
  CHECK((env.q().array() <= float(M_PI)).all());
  CHECK(env.q().maxCoeff() == Approx(float(M_PI)));
}

template <class E>
int drive_to_target(E& env) {
  // Joint-space plan: IK to the target on the branch nearest the start, then bounded steps.
  const auto& arm = env.arm();
  auto goal = arm.inverse_kinematics(env.target()).q;
  if constexpr (E::dof == 2) {
    const auto alt = arm.inverse_kinematics(env.target(), Elbow::negative).q;
    if ((alt - env.q()).template lpNorm<Eigen::Infinity>() < (goal - env.q()).template lpNorm<Eigen::Infinity>()) goal = alt;
  }
  for (int t = 1;; ++t) {
    const typename E::Action a = ((goal - env.q()) / float(env.task().params.dq_max)).cwiseMax(-1.0f).cwiseMin(1.0f);
    const auto r = env.step(a);
    if (r.terminated) {
      CHECK(r.success);
      CHECK(r.distance < 0.05f);
      CHECK(r.reward > 9.0f);  // includes the success bonus
      return t;
    }
    if (r.truncated) return -1;
  }
}

TEST_CASE("Reach terminates on success with the bonus, truncates at max_steps", "[env]") {
  Reach2 env;
  int solved = 0;
  for (std::uint64_t s = 0; s < 50; ++s) {
    env.reset(s);
    solved += drive_to_target(env) > 0;
  }
  CHECK(solved == 50);
  ReachParams p;
  p.max_steps = 7;
  Env<PlanarArm<2>, Task<Reach>> short_env(PlanarArm<2>::uniform(), Task<Reach>(p));
  short_env.reset(3);
  Reach2::Result r{};
  for (int i = 0; i < 7; ++i) {
    CHECK_FALSE(r.truncated);
    r = short_env.step(Reach2::Action::Zero());
  }
  CHECK(r.truncated);
  CHECK_FALSE(r.terminated);
  CHECK_THROWS_AS(short_env.step(Reach2::Action::Zero()), std::logic_error);
}

TEST_CASE("a NaN or infinite action throws, naming the joint", "[env]") {
  Reach3 env;
  env.reset(0);
  CHECK_THROWS_WITH(env.step(Reach3::Action(0.0f, NAN, 0.0f)), Catch::Contains("joint 1"));
  CHECK_THROWS_AS(env.step(Reach3::Action(0.0f, 0.0f, INFINITY)), std::invalid_argument);
  VecEnv<Push2> v(4);
  v.reset(0);
  Batch<float, 2> a = Batch<float, 2>::Zero(2, 4);
  a(0, 3) = NAN;
  CHECK_THROWS_WITH(v.step(a), Catch::Contains("joint 0") && Catch::Contains("environment 3"));
  CHECK_THROWS_WITH(v.step(Batch<float, 2>::Zero(2, 3)), Catch::Contains("batch size"));
}

TEST_CASE("the same seed gives the same target, ball and start for every arm of the same reach", "[env]") {
  for (std::uint64_t seed : {0ull, 1ull, 17ull, 123456789ull}) {
    Reach2 r2;
    Reach3 r3;
    Env<PlanarArm<5>, Task<Reach>> r5;
    r2.reset(seed);
    r3.reset(seed);
    r5.reset(seed);
    CHECK(r2.target() == r3.target());
    CHECK(r2.target() == r5.target());
    CHECK((r2.end_effector() - r3.end_effector()).norm() < 1e-5f);
    CHECK((r2.end_effector() - r5.end_effector()).norm() < 1e-5f);
    Push2 p2;
    Push3 p3;
    Env<PlanarArm<5>, Task<Push>> p5;
    p2.reset(seed);
    p3.reset(seed);
    p5.reset(seed);
    CHECK(p2.ball() == p3.ball());
    CHECK(p2.ball() == p5.ball());
    CHECK(p2.target() == p5.target());
    CHECK((p2.end_effector() - p3.end_effector()).norm() < 1e-5f);
    CHECK((p2.end_effector() - p5.end_effector()).norm() < 1e-5f);
  }
  Reach2 a, b;
  a.reset(1);
  b.reset(2);
  CHECK(a.target() != b.target());
}

TEST_CASE("targets are uniform in area over the annulus", "[env]") {
  Reach2 env;
  int inner = 0;
  const int n = 4000;
  double rmin = 1, rmax = 0;
  for (int s = 0; s < n; ++s) {
    env.reset(s);
    const double r = env.target().norm();
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
    inner += r < std::sqrt((0.2 * 0.2 + 0.95 * 0.95) / 2);  // the median radius by area
  }
  CHECK(rmin >= 0.2 - 1e-6);
  CHECK(rmax <= 0.95 + 1e-6);
  CHECK(std::abs(inner / double(n) - 0.5) < 0.03);
}

TEST_CASE("push contact: no tunnelling, no overlap, ball stays in the workspace", "[env]") {
  using V = Eigen::Vector2d;
  const double rc = 0.07, limit = 0.93;
  // A step that jumps right across the ball still pushes it.
  const V b1 = push_ball<double>(V(-0.3, 0.0), V(0.3, 0.0), V(0.0, 0.01), rc, limit);
  CHECK((b1 - V(0.0, 0.01)).norm() > 0.01);
  CHECK((b1 - V(0.3, 0.0)).norm() >= rc - 1e-12);
  // A miss leaves it alone.
  CHECK(push_ball<double>(V(-0.3, 0.2), V(0.3, 0.2), V(0.0, 0.0), rc, limit) == V(0.0, 0.0));
  // Head-on push moves it along the motion by the remaining displacement.
  const V b2 = push_ball<double>(V(0.0, 0.0), V(0.1, 0.0), V(0.1, 0.0), rc, limit);
  CHECK(b2.x() == Approx(0.17).margin(1e-9));
  CHECK(b2.y() == Approx(0.0).margin(1e-12));
  // Pushing outward at the boundary slides it along the limit circle without overlap.
  const V b3 = push_ball<double>(V(0.80, 0.0), V(0.90, 0.0), V(0.88, 0.001), rc, limit);
  CHECK(b3.norm() <= limit + 1e-9);
  CHECK((b3 - V(0.9, 0.0)).norm() >= rc - 1e-9);

  // Random episodes on the real env: invariants hold after every step.
  Push3 env;
  Rng rng(11);
  for (std::uint64_t s = 0; s < 30; ++s) {
    env.reset(s);
    for (int t = 0; t < 200; ++t) {
      Push3::Action a;
      for (int j = 0; j < 3; ++j) a[j] = rng.uniform(-1.0f, 1.0f);
      const auto r = env.step(a);
      REQUIRE((env.ball() - env.end_effector()).norm() >= 0.07f - 1e-5f);
      REQUIRE(env.ball().norm() <= 0.93f + 1e-5f);
      if (r.terminated || r.truncated) break;
    }
  }
}

TEST_CASE("push contact: a glancing push and a push into the workspace limit end at the expected positions",
          "[env]") {
  using V = Eigen::Vector2d;
  const double rc = 0.07, limit = 0.93;
  // The end effector sweeps (0, 0) -> (0.5, 0) past a ball rc / 2 off its line. First contact at
  // x = 0.4 - rc cos 30 deg; the normal is at 30 deg, and the remaining motion 0.5 - x projected on
  // it, (0.5 - x) cos 30 deg, moves the ball along the normal.
  const double xc = 0.4 - rc * std::sqrt(3.0) / 2, push = (0.5 - xc) * std::sqrt(3.0) / 2;
  const V glancing = push_ball<double>(V(0.0, 0.0), V(0.5, 0.0), V(0.4, 0.035), rc, limit);
  CHECK(glancing.x() == Approx(0.4 + push * std::sqrt(3.0) / 2).margin(1e-12));
  CHECK(glancing.y() == Approx(0.035 + push / 2).margin(1e-12));
  CHECK(glancing.x() == Approx(0.5204663).margin(1e-7));  // the same numbers, worked by hand
  CHECK(glancing.y() == Approx(0.1045513).margin(1e-7));
  // Pushed outward past the limit circle, the ball ends where |x| = limit meets |x - e1| = rc, on
  // the side it came from: x = (limit^2 - rc^2 + 0.9^2) / (2 0.9) = 0.92778, y = +sqrt(limit^2 - x^2).
  const V slid = push_ball<double>(V(0.80, 0.0), V(0.90, 0.0), V(0.88, 0.001), rc, limit);
  const double x = (limit * limit - rc * rc + 0.81) / 1.8;
  CHECK(slid.x() == Approx(x).margin(1e-12));
  CHECK(slid.y() == Approx(std::sqrt(limit * limit - x * x)).margin(1e-12));
  CHECK(slid.y() == Approx(0.0642526).margin(1e-7));
}

TEST_CASE("Push observation and reward follow the report", "[env]") {
  Push2 env;
  env.reset(4);
  const auto r = env.step(Push2::Action(0.3f, 0.2f));
  const auto& o = r.observation;
  CHECK(o.head<2>().isApprox(env.q() / float(M_PI)));
  CHECK(o.segment<2>(2).isApprox(env.end_effector()));
  CHECK(o.segment<2>(4).isApprox(env.ball()));
  CHECK(o.segment<2>(6).isApprox(env.target()));
  const float d_eb = (env.ball() - env.end_effector()).norm(), d_bt = (env.target() - env.ball()).norm();
  CHECK(o[8] == Approx(d_eb));
  CHECK(o[9] == Approx(d_bt));
  CHECK(r.reward == Approx(-d_eb - d_bt - 0.01f * (0.09f + 0.04f)).epsilon(1e-5));
  CHECK(r.distance == Approx(d_bt));
}

TEST_CASE("Params validation names the field and the value", "[env]") {
  ReachParams r;
  r.eps = 0;
  CHECK_THROWS_WITH(Task<Reach>(r), Catch::Contains("task.eps") && Catch::Contains("0"));
  r = {};
  r.dq_max = -0.1;
  CHECK_THROWS_WITH(Task<Reach>(r), Catch::Contains("task.dq_max") && Catch::Contains("-0.1"));
  r = {};
  r.max_steps = 0;
  CHECK_THROWS_WITH(Task<Reach>(r), Catch::Contains("task.max_steps"));
  PushParams p;
  p.ball_radius = 0.3;
  CHECK_THROWS_WITH(Task<Push>(p), Catch::Contains("task.ball_radius") && Catch::Contains("too large"));
  p = {};
  p.alpha = NAN;
  CHECK_THROWS_WITH(Task<Push>(p), Catch::Contains("task.alpha"));
  p = {};
  p.push_min = 0.5;
  CHECK_THROWS_WITH(Task<Push>(p), Catch::Contains("task.push_min"));
  CHECK_NOTHROW(Task<Push>(PushParams{}));
}

template <class E>
void check_vec_matches_single() {
  constexpr int B = 13;
  typename E::task_type::Params p;
  p.max_steps = 25;  // several auto-resets
  const typename E::task_type task(p);
  VecEnv<E> vec(B, E::arm_type::uniform(), task);
  std::vector<E> single(B, E(E::arm_type::uniform(), task));
  const std::uint64_t base = 99;
  vec.reset(base);
  std::vector<std::uint64_t> episode(B, 0);
  for (int b = 0; b < B; ++b) {
    const auto o = single[b].reset(VecEnv<E>::episode_seed(base, b, 0));
    REQUIRE(o == vec.observations().col(b));
  }
  Rng rng(3);
  Batch<float, E::act_dim> a(E::act_dim, B);
  for (int t = 0; t < 80; ++t) {
    for (int b = 0; b < B; ++b)
      for (int j = 0; j < E::act_dim; ++j) a(j, b) = rng.uniform(-1.2f, 1.2f);
    vec.step(a);
    for (int b = 0; b < B; ++b) {
      const auto r = single[b].step(a.col(b));
      REQUIRE(r.reward == vec.rewards()[b]);
      REQUIRE(r.terminated == (vec.terminated()[b] != 0));
      REQUIRE(r.truncated == (vec.truncated()[b] != 0));
      if (r.terminated || r.truncated) {
        REQUIRE(vec.episode_done(b));
        REQUIRE(r.observation == vec.final_observation().col(b));
        const auto o = single[b].reset(VecEnv<E>::episode_seed(base, b, ++episode[b]));
        REQUIRE(o == vec.observations().col(b));
      } else {
        REQUIRE(r.observation == vec.observations().col(b));
      }
    }
  }
  CHECK(vec.episodes_finished(0) >= 3);
}

TEST_CASE("B single Envs and one VecEnv give identical results step for step", "[env]") {
  check_vec_matches_single<Reach2>();
  check_vec_matches_single<Reach3>();
  check_vec_matches_single<Env<PlanarArm<7>, Task<Reach>>>();
  check_vec_matches_single<Push2>();
  check_vec_matches_single<Push3>();
  check_vec_matches_single<Env<PlanarArm<3>, Task<hold_task::Hold>>>();
}

TEST_CASE("VecEnv episode statistics", "[env]") {
  ReachParams p;
  p.max_steps = 10;
  VecEnv<Reach2> vec(8, PlanarArm<2>::uniform(), Task<Reach>(p));
  vec.reset(0);
  Batch<float, 2> a = Batch<float, 2>::Zero(2, 8);
  double ret0 = 0;
  for (int t = 0; t < 10; ++t) {
    vec.step(a);
    ret0 += vec.rewards()[0];
  }
  REQUIRE(vec.episode_done(0));
  CHECK(vec.last_episode().length[0] == 10);
  CHECK(vec.last_episode().ret[0] == Approx(ret0).epsilon(1e-5));
  CHECK(vec.last_episode().success[0] == 0);
  CHECK(vec.episodes_finished(0) == 1);
}

TEST_CASE("VecEnv::step and Env::step never allocate", "[env]") {
  VecEnv<Reach3> vr(256);
  VecEnv<Push3> vp(256);
  vr.reset(1);
  vp.reset(1);
  Batch<float, 3> a = Batch<float, 3>::Constant(3, 256, 0.7f);
  Reach3 single;
  single.reset(2);
  const long before = g_allocations.load();
  for (int t = 0; t < 500; ++t) {  // includes auto-resets
    vr.step(a);
    vp.step(a);
    if (single.step(Reach3::Action::Constant(0.1f)).truncated) single.reset(t);
  }
  CHECK(g_allocations.load() == before);
}
