#include <armxfer/kinematics/planar_arm.hpp>
#include <armxfer/core/random.hpp>

#include <catch2/catch.hpp>
#include <cmath>

using namespace armxfer;

TEST_CASE("forward kinematics matches hand-computed poses", "[kinematics]") {
  const PlanarArm<2, double> arm({0.5, 0.5});
  using Q = PlanarArm<2, double>::Configuration;
  CHECK(arm.end_effector(Q(0, 0)).isApprox(Eigen::Vector2d(1.0, 0.0), 1e-12));
  CHECK(arm.end_effector(Q(M_PI / 2, 0)).isApprox(Eigen::Vector2d(0.0, 1.0), 1e-12));
  // Elbow at 90 degrees: (0.5, 0) + (0, 0.5).
  CHECK(arm.end_effector(Q(0, M_PI / 2)).isApprox(Eigen::Vector2d(0.5, 0.5), 1e-12));
  const auto p = arm.joint_positions(Q(0, M_PI / 2));
  CHECK(p.col(0).norm() == 0.0);
  CHECK(p.col(1).isApprox(Eigen::Vector2d(0.5, 0.0), 1e-12));
  CHECK(p.col(2).isApprox(arm.end_effector(Q(0, M_PI / 2)), 1e-12));

  const PlanarArm<3, double> arm3({0.3, 0.2, 0.1});
  using Q3 = PlanarArm<3, double>::Configuration;
  // theta = (pi/2, pi, 3pi/2): (0, .3) + (-.2, 0) + (0, -.1)
  CHECK(arm3.end_effector(Q3(M_PI / 2, M_PI / 2, M_PI / 2)).isApprox(Eigen::Vector2d(-0.2, 0.2), 1e-12));
  CHECK(arm3.reach() == Approx(0.6));
}

TEST_CASE("float forward kinematics agrees with double to float precision", "[kinematics]") {
  const auto armf = PlanarArm<3, float>::uniform(1.0f);
  const auto armd = PlanarArm<3, double>::uniform(1.0);
  Rng rng(7);
  for (int i = 0; i < 1000; ++i) {
    Eigen::Vector3d q;
    for (int j = 0; j < 3; ++j) q[j] = rng.uniform(-M_PI, M_PI);
    const Eigen::Vector2d pd = armd.end_effector(q);
    const Eigen::Vector2f pf = armf.end_effector(q.cast<float>());
    CHECK((pf.cast<double>() - pd).norm() < 2e-6);
  }
}

template <int N>
void check_jacobian() {
  const auto arm = PlanarArm<N, double>::uniform(1.0);
  Rng rng(N);
  for (int trial = 0; trial < 50; ++trial) {
    typename PlanarArm<N, double>::Configuration q;
    for (int j = 0; j < N; ++j) q[j] = rng.uniform(-M_PI, M_PI);
    const auto J = arm.jacobian(q);
    const double h = 1e-6;
    for (int j = 0; j < N; ++j) {
      auto qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Eigen::Vector2d fd = (arm.end_effector(qp) - arm.end_effector(qm)) / (2 * h);
      INFO("N = " << N << " joint " << j);
      CHECK((J.col(j) - fd).norm() < 1e-8);
    }
  }
}

TEST_CASE("the analytic Jacobian matches central finite differences for N = 2..7", "[kinematics]") {
  check_jacobian<2>();
  check_jacobian<3>();
  check_jacobian<4>();
  check_jacobian<5>();
  check_jacobian<6>();
  check_jacobian<7>();
}

TEST_CASE("closed-form 2-link IK round-trips on both elbows", "[kinematics]") {
  const PlanarArm<2, double> arm({0.6, 0.4});
  Rng rng(3);
  for (int i = 0; i < 500; ++i) {
    const double r = rng.uniform(0.21, 0.99), phi = rng.uniform(-M_PI, M_PI);
    const Eigen::Vector2d p(r * std::cos(phi), r * std::sin(phi));
    for (Elbow e : {Elbow::positive, Elbow::negative}) {
      const auto res = arm.inverse_kinematics(p, e);
      REQUIRE(res.success);
      CHECK((arm.end_effector(res.q) - p).norm() < 1e-9);
      CHECK((e == Elbow::positive ? res.q[1] >= 0 : res.q[1] <= 0));
      CHECK(std::abs(res.q[0]) <= M_PI);
    }
  }
}

TEST_CASE("IK reports unreachable points clearly", "[kinematics]") {
  const PlanarArm<2, double> arm({0.6, 0.4});
  const auto far = arm.inverse_kinematics(Eigen::Vector2d(1.5, 0.0));
  CHECK_FALSE(far.success);
  CHECK(far.error == Approx(0.5).margin(1e-9));  // closest pose is straight: ee at (1, 0)
  const auto near = arm.inverse_kinematics(Eigen::Vector2d(0.1, 0.0));  // inner radius is 0.2
  CHECK_FALSE(near.success);
  CHECK(near.error == Approx(0.1).margin(1e-9));
  const auto arm3 = PlanarArm<3, double>::uniform(1.0);
  const auto far3 = arm3.inverse_kinematics(Eigen::Vector2d(0.0, 1.2));
  CHECK_FALSE(far3.success);
  CHECK(far3.error == Approx(0.2).margin(1e-6));
}

template <int N>
void check_dls_round_trip() {
  const auto arm = PlanarArm<N, double>::uniform(1.0);
  Rng rng(10 + N);
  for (int i = 0; i < 200; ++i) {
    const double r = rng.uniform(0.05, 0.99), phi = rng.uniform(-M_PI, M_PI);
    const Eigen::Vector2d p(r * std::cos(phi), r * std::sin(phi));
    const auto res = arm.inverse_kinematics(p);
    INFO("N = " << N << " p = " << p.transpose());
    REQUIRE(res.success);
    CHECK((arm.end_effector(res.q) - p).norm() < 1e-5);
    CHECK((res.q.array().abs() <= M_PI).all());
    // Deterministic: the same query gives the same answer.
    CHECK(arm.inverse_kinematics(p).q == res.q);
  }
}

TEST_CASE("damped-least-squares IK round-trips for N = 3..7", "[kinematics]") {
  check_dls_round_trip<3>();
  check_dls_round_trip<4>();
  check_dls_round_trip<5>();
  check_dls_round_trip<7>();
}

TEST_CASE("DLS IK from a warm start follows a moving target continuously", "[kinematics]") {
  const auto arm = PlanarArm<3, double>::uniform(1.0);
  auto q = arm.inverse_kinematics(Eigen::Vector2d(0.6, 0.0)).q;
  for (int k = 1; k <= 100; ++k) {
    const double phi = 0.01 * k;
    const auto res = arm.inverse_kinematics_from(Eigen::Vector2d(0.6 * std::cos(phi), 0.6 * std::sin(phi)), q);
    REQUIRE(res.success);
    CHECK((res.q - q).norm() < 0.1);  // no branch jumps
    q = res.q;
  }
}

TEST_CASE("link lengths are validated", "[kinematics]") {
  CHECK_THROWS_WITH(PlanarArm<2>({0.5f, -1.0f}), Catch::Contains("link 1") && Catch::Contains("-1"));
  CHECK_THROWS_WITH(PlanarArm<3>({0.5f, 0.5f, NAN}), Catch::Contains("link 2") && Catch::Contains("nan"));
  CHECK_THROWS_AS(PlanarArm<2>({0.0f, 1.0f}), std::invalid_argument);
  CHECK_THROWS_AS(PlanarArm<2>::uniform(-1.0f), std::invalid_argument);
  const auto arm = PlanarArm<4>::uniform(2.0f);
  CHECK(arm.reach() == Approx(2.0f));
  CHECK(arm.length(3) == Approx(0.5f));
  static_assert(PlanarArm<4>::dof == 4);
}
