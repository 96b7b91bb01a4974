#include <armxfer/core/random.hpp>
#include <armxfer/kinematics/angles.hpp>
#include <armxfer/kinematics/box_fit.hpp>
#include <armxfer/kinematics/damped_inverse.hpp>
#include <armxfer/kinematics/forward.hpp>
#include <armxfer/kinematics/joint_limits.hpp>
#include <armxfer/kinematics/planar_arm.hpp>

#include <catch2/catch.hpp>
#include <cmath>

using namespace armxfer;

TEST_CASE("wrap_angle and wrap_joints wrap to one period", "[kinematics]") {
  CHECK(wrap_angle(3 * M_PI) == Approx(-M_PI));
  CHECK(wrap_angle(-0.5) == Approx(-0.5));
  CHECK(wrap_angle(7.0) == Approx(7.0 - 2 * M_PI));
  CHECK(wrap_angle(M_PI) == Approx(-M_PI));  // [-pi, pi): +pi maps to -pi
  const Eigen::Vector3d q(1.0, 2.5, -3.25);
  const Eigen::Vector3d w = wrap_joints(q);
  CHECK(w[0] == -1.0);
  CHECK(w[1] == Approx(0.5));
  CHECK(w[2] == Approx(0.75));
  // The same formula in both units: wrap_joints(q) pi = wrap_angle(q pi).
  Rng rng(3);
  for (int k = 0; k < 200; ++k) {
    const double x = rng.uniform(-20.0, 20.0);
    CHECK(wrap_joints(Eigen::Matrix<double, 1, 1>(x))[0] * M_PI == Approx(wrap_angle(x * M_PI)).margin(1e-12));
  }
}

TEST_CASE("the free forward kinematics are the arm's members, bit for bit", "[kinematics]") {
  const PlanarArm<4, float> arm({0.4f, 0.3f, 0.2f, 0.1f});
  Rng rng(11);
  for (int k = 0; k < 100; ++k) {
    Vector<float, 4> q, a;
    for (int i = 0; i < 4; ++i) q[i] = rng.uniform(-3.1f, 3.1f), a[i] = rng.uniform(-1.0f, 1.0f);
    const Eigen::Vector2f ee = kinematics::end_effector<float, 4>(arm.lengths(), q);
    CHECK((arm.end_effector(q).array() == ee.array()).all());
    const auto p = kinematics::joint_positions<float, 4>(arm.lengths(), q);
    CHECK((p.col(4).array() == ee.array()).all());
    CHECK((arm.jacobian(q).array() == kinematics::jacobian<float, 4>(arm.lengths(), q).array()).all());
  }
}

TEST_CASE("d(J a)/dq matches central finite differences", "[kinematics]") {
  const PlanarArm<3, double> arm({0.5, 0.3, 0.2});
  Rng rng(5);
  for (int k = 0; k < 20; ++k) {
    Vector<double, 3> q, a;
    for (int i = 0; i < 3; ++i) q[i] = rng.uniform(-3.0, 3.0), a[i] = rng.uniform(-1.0, 1.0);
    const Eigen::Matrix<double, 2, 3> D = arm.jacobian_action_derivative(q, a);
    for (int j = 0; j < 3; ++j) {
      Vector<double, 3> hi = q, lo = q;
      hi[j] += 1e-6;
      lo[j] -= 1e-6;
      const Eigen::Vector2d fd = (arm.jacobian(hi) * a - arm.jacobian(lo) * a) / 2e-6;
      CHECK((D.col(j) - fd).norm() < 1e-8);
    }
  }
}

TEST_CASE("the damped pseudo-inverse is the pseudo-inverse away from singular poses", "[kinematics]") {
  const PlanarArm<3, double> arm = PlanarArm<3, double>::uniform();
  const Vector<double, 3> q(0.3, 1.1, -0.7);
  const Eigen::Matrix<double, 2, 3> J = arm.jacobian(q);
  const Eigen::Matrix<double, 3, 2> P = kinematics::damped_pseudo_inverse<double, 3>(J, arm.reach());
  CHECK((J * P).isApprox(Eigen::Matrix2d::Identity(), 1e-12));
  const Eigen::Vector2d v(0.2, -0.1);
  const Vector<double, 3> x = kinematics::damped_solve<double, 3>(J, v, arm.reach());
  CHECK(x.isApprox(P * v, 1e-12));
  CHECK((J * x).isApprox(v, 1e-12));
  // The minimum-norm solution: orthogonal to the null space of J.
  const Eigen::Vector3d null = J.fullPivLu().kernel().col(0);
  CHECK(std::abs(x.dot(null)) < 1e-12);
}

TEST_CASE("the damped pseudo-inverse is damped near and zero at singular poses", "[kinematics]") {
  const PlanarArm<2, double> arm = PlanarArm<2, double>::uniform();
  // Straight arm: J has rank 1 and the plain pseudo-inverse is unbounded along the radius.
  const Eigen::Matrix<double, 2, 2> J = arm.jacobian(Vector<double, 2>(0.0, 0.0));
  const kinematics::DampedNormal<double> n = kinematics::damped_normal<double, 2>(J, arm.reach());
  CHECK(n.invertible());
  CHECK(n.a00 == Approx(0.05 * 0.05));  // J J^T = [[0, 0], [0, 1.25]]: lambda^2 = (damping R)^2
  const Vector<double, 2> x = kinematics::damped_solve<double, 2>(J, Eigen::Vector2d(1.0, 0.0), arm.reach());
  CHECK(x.norm() == 0.0);  // a radial displacement has no joint step
  // Zero Jacobian with no damping: no step rather than a division by zero.
  const Vector<double, 2> z = kinematics::damped_solve<double, 2>(Eigen::Matrix<double, 2, 2>::Zero(), Eigen::Vector2d(1.0, 1.0),
                                                                  1.0, {0.05, 0.0});
  CHECK(z.isZero(0));
}

TEST_CASE("joint locking removes the joints a step pushes past their limits", "[kinematics]") {
  const PlanarArm<3, double> arm({0.5, 0.3, 0.2});
  const Vector<double, 3> q(0.4, pi_v<double>, -0.8);  // joint 1 at its upper limit (folded back)
  const Eigen::Vector2d v = arm.jacobian(q).col(1) * 0.1;  // the displacement joint 1 alone would give
  Eigen::Matrix<double, 2, 3> J = arm.jacobian(q);
  Vector<double, 3> keep = Vector<double, 3>::Ones();
  int solves = 0;
  const Vector<double, 3> dq = kinematics::solve_with_joint_locking<double, 3>(J, keep, q, [&](const auto& Jl) {
    ++solves;
    return kinematics::damped_solve<double, 3>(Jl, v, arm.reach());
  });
  CHECK(keep[1] == 0.0);
  CHECK(keep[0] == 1.0);
  CHECK(keep[2] == 1.0);
  CHECK(J.col(1).isZero(0));
  CHECK(dq[1] == 0.0);
  CHECK(solves == 2);
  CHECK((arm.jacobian(q) * dq).isApprox(v, 1e-9));  // the free joints still make the displacement
  CHECK_FALSE(kinematics::pushes_past_limit(pi_v<double>, -0.1));
  CHECK(kinematics::pushes_past_limit(-pi_v<double> + 5e-5, -0.1));
  CHECK_FALSE(kinematics::pushes_past_limit(-pi_v<double> + 2e-4, -0.1));
}

TEST_CASE("the null-space box fit keeps the displacement and fits the box", "[kinematics]") {
  const PlanarArm<3, double> arm = PlanarArm<3, double>::uniform();
  const Vector<double, 3> q(0.2, 0.9, 0.6);
  const Eigen::Matrix<double, 2, 3> J = arm.jacobian(q);
  const Eigen::Vector3d null = J.fullPivLu().kernel().col(0).normalized();
  const Vector<double, 3> ones = Vector<double, 3>::Ones();
  // A step that leaves the box only through its null-space part.
  const Vector<double, 3> p = Vector<double, 3>(0.1, 0.1, 0.1) + 1.5 * null;
  REQUIRE(p.cwiseAbs().maxCoeff() > 1.0);
  const kinematics::AffineMap<double, 3> m = kinematics::null_space_box_fit<double, 3>(J, ones, arm.reach(), p, -ones, ones);
  const Vector<double, 3> fitted = m.G * p + m.c;
  CHECK(fitted.cwiseAbs().maxCoeff() <= 1.0 + 1e-9);
  CHECK((J * fitted).isApprox(J * p, 1e-9));
  // A step inside the box is left alone.
  const kinematics::AffineMap<double, 3> id = kinematics::null_space_box_fit<double, 3>(J, ones, arm.reach(), Vector<double, 3>(0.1, 0.2, 0.3), -ones, ones);
  CHECK(id.G.isIdentity(0));
  CHECK(id.c.isZero(0));
}
