#include "nn_test_support.hpp"

#include <armxfer/nn/activation.hpp>
#include <armxfer/nn/gradient_check.hpp>
#include <catch2/catch.hpp>
#include <cmath>

using namespace armxfer;
using armxfer_test::normal_matrix;

namespace {

// Finite-difference check of Act::backward for L(x) = sum(c .* f(x)) over a 4 x 5 batch.
template <class Act>
GradientCheckResult check_activation(const Eigen::MatrixXd& x, const Eigen::MatrixXd& c) {
  const auto loss = [&](const Eigen::MatrixXd& z) {
    Eigen::MatrixXd y = z;
    Act::forward(y);
    return (c.array() * y.array()).sum();
  };
  Eigen::MatrixXd y = x;
  Act::forward(y);
  Eigen::MatrixXd g = c;  // dL/dy
  Act::backward(y, g);    // -> dL/dx
  return check_input_gradient(loss, x, g);
}

}  // namespace

TEST_CASE("Tanh forward is tanh and backward matches finite differences", "[nn][activation]") {
  Rng rng(1);
  const Eigen::MatrixXd x = 1.5 * normal_matrix(4, 5, rng);
  const Eigen::MatrixXd c = normal_matrix(4, 5, rng);
  Eigen::MatrixXd y = x;
  Tanh::forward(y);
  for (Index j = 0; j < x.cols(); ++j) {
    for (Index i = 0; i < x.rows(); ++i) REQUIRE(y(i, j) == Approx(std::tanh(x(i, j))).epsilon(1e-14));
  }
  const auto r = check_activation<Tanh>(x, c);
  CHECK(r.num_checked == 20);
  CHECK(r.max_rel_error < 1e-7);
}

TEST_CASE("Relu forward is max(x, 0) and backward matches finite differences", "[nn][activation]") {
  Rng rng(2);
  Eigen::MatrixXd x = normal_matrix(4, 5, rng);
  x = x.unaryExpr([](double v) { return v < 0 ? v - 0.1 : v + 0.1; });  // away from the kink
  const Eigen::MatrixXd c = normal_matrix(4, 5, rng);
  Eigen::MatrixXd y = x;
  Relu::forward(y);
  REQUIRE((y.array() == x.array().max(0.0)).all());
  REQUIRE((y.array() == 0.0).any());
  const auto r = check_activation<Relu>(x, c);
  CHECK(r.max_rel_error < 1e-7);
  // The gradient is exactly zero where the unit is off.
  Eigen::MatrixXd g = c;
  Relu::backward(y, g);
  CHECK(((x.array() > 0.0) || (g.array() == 0.0)).all());
}

TEST_CASE("Identity leaves values and gradients unchanged", "[nn][activation]") {
  Rng rng(3);
  const Eigen::MatrixXd x = normal_matrix(4, 5, rng);
  const Eigen::MatrixXd c = normal_matrix(4, 5, rng);
  Eigen::MatrixXd y = x;
  Identity::forward(y);
  CHECK(y == x);
  Eigen::MatrixXd g = c;
  Identity::backward(y, g);
  CHECK(g == c);
  CHECK(check_activation<Identity>(x, c).max_rel_error < 1e-7);
}

TEST_CASE("Activations work in place on blocks, arrays and float", "[nn][activation]") {
  Eigen::MatrixXf m = Eigen::MatrixXf::Constant(3, 2, -1.0f);
  Relu::forward(m.col(1));  // a temporary block
  CHECK((m.col(0).array() == -1.0f).all());
  CHECK((m.col(1).array() == 0.0f).all());

  Eigen::ArrayXXd a = Eigen::ArrayXXd::Constant(2, 2, 0.5);
  Tanh::forward(a);
  CHECK(a(1, 1) == Approx(std::tanh(0.5)));
  Eigen::ArrayXXd g = Eigen::ArrayXXd::Ones(2, 2);
  Tanh::backward(a, g);
  CHECK(g(0, 1) == Approx(1.0 - std::tanh(0.5) * std::tanh(0.5)));

  static_assert(ActivationFunction<Tanh> && ActivationFunction<Relu> && ActivationFunction<Identity>);
  static_assert(!ActivationFunction<int>);
}
