#include "nn_test_support.hpp"

#include <armxfer/nn/gradient_check.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>

using namespace armxfer;
using armxfer_test::normal_matrix;

namespace {

// f(p) = sum_i sin(p_i) p_{i+1} + p_0^3 / 3
double f(const Eigen::VectorXd& p) {
  double s = p[0] * p[0] * p[0] / 3.0;
  for (Index i = 0; i + 1 < p.size(); ++i) s += std::sin(p[i]) * p[i + 1];
  return s;
}

Eigen::VectorXd grad_f(const Eigen::VectorXd& p) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(p.size());
  g[0] += p[0] * p[0];
  for (Index i = 0; i + 1 < p.size(); ++i) {
    g[i] += std::cos(p[i]) * p[i + 1];
    g[i + 1] += std::sin(p[i]);
  }
  return g;
}

}  // namespace

TEST_CASE("The gradient checker accepts a correct gradient", "[nn][gradcheck]") {
  Rng rng(101);
  const Eigen::VectorXd p = 3.0 * normal_matrix(12, 1, rng);
  const auto r = check_gradient(f, p, grad_f(p));
  CHECK(r.num_checked == 12);
  CHECK(r.worst_index >= 0);
  CHECK(r.worst_index < 12);
  CHECK(r.max_abs_error < 1e-8);
  CHECK(r.max_rel_error < 1e-7);
  CHECK(r.passed(1e-6));
}

TEST_CASE("The gradient checker finds a wrong entry", "[nn][gradcheck]") {
  Rng rng(102);
  const Eigen::VectorXd p = normal_matrix(12, 1, rng);
  Eigen::VectorXd g = grad_f(p);
  g[7] += 1e-3 * (std::abs(g[7]) + 1.0);
  const auto r = check_gradient(f, p, g);
  CHECK(r.worst_index == 7);
  CHECK(r.worst_analytic == g[7]);
  CHECK(r.worst_numeric == Approx(grad_f(p)[7]).epsilon(1e-6));
  CHECK(r.max_rel_error > 1e-4);
  CHECK(r.max_abs_error == Approx(1e-3 * (std::abs(g[7] - 1e-3 * (std::abs(g[7]) + 1.0)) + 1.0)).epsilon(1e-3));
  CHECK_FALSE(r.passed(1e-6));
}

TEST_CASE("The input-gradient checker works on a batch and reports column-major indices", "[nn][gradcheck]") {
  Rng rng(103);
  const Eigen::MatrixXd a = normal_matrix(3, 4, rng);
  const Eigen::MatrixXd x = normal_matrix(3, 4, rng);
  const auto loss = [&](const Eigen::MatrixXd& z) { return (a.array() * z.array().cube()).sum(); };
  Eigen::MatrixXd dx = 3.0 * a.cwiseProduct(x.cwiseAbs2());
  CHECK(check_input_gradient(loss, x, dx).max_rel_error < 1e-6);
  dx(2, 1) *= 1.01;
  const auto r = check_input_gradient(loss, x, dx);
  CHECK(r.worst_index == 2 + 1 * 3);
  CHECK(r.max_rel_error > 1e-3);
}

TEST_CASE("The gradient checker reports NaN and validates its inputs", "[nn][gradcheck]") {
  const Eigen::VectorXd p = Eigen::VectorXd::Ones(3);
  const auto nan_loss = [](const Eigen::VectorXd& q) { return q[1] > 1.0 ? std::nan("") : q.sum(); };
  const auto r = check_gradient(nan_loss, p, Eigen::VectorXd::Ones(3));
  CHECK(std::isnan(r.max_rel_error));
  CHECK(r.worst_index == 1);
  CHECK_FALSE(r.passed(1.0));
  const auto sum = [](const Eigen::VectorXd& q) { return q.sum(); };
  CHECK_THROWS_AS(check_gradient(sum, p, Eigen::VectorXd::Ones(4)), std::invalid_argument);
  CHECK_THROWS_AS(check_gradient(sum, p, Eigen::VectorXd::Ones(3), {0.0, 1e-6}), std::invalid_argument);
  CHECK(check_gradient(sum, p, Eigen::VectorXd::Ones(3), {1e-4, 1e-3}).passed(1e-8));
}
