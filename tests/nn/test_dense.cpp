#include "nn_test_support.hpp"

#include <armxfer/nn/dense.hpp>
#include <armxfer/nn/gradient_check.hpp>
#include <catch2/catch.hpp>

using namespace armxfer;
using armxfer_test::normal_matrix;

TEST_CASE("Dense views [W column-major, b] in external buffers", "[nn][dense]") {
  using D = Dense<double, 3, 4>;
  static_assert(D::num_params == 3 * 4 + 4);
  static_assert(D::num_weights == 12);
  Eigen::VectorXd params = Eigen::VectorXd::LinSpaced(D::num_params, 0.0, D::num_params - 1.0);
  Eigen::VectorXd grads = Eigen::VectorXd::Zero(D::num_params);
  D layer(params.data(), grads.data());
  CHECK(layer.weight()(2, 1) == params[2 + 1 * 4]);
  CHECK(layer.bias()(3) == params[12 + 3]);
  layer.weight()(0, 2) = -7.0;
  CHECK(params[0 + 2 * 4] == -7.0);
  layer.bias_grad()(1) = 5.0;
  CHECK(grads[12 + 1] == 5.0);
  const D& c = layer;
  CHECK(c.weight().data() == params.data());
  CHECK(c.bias_grad().data() == grads.data() + 12);
}

TEST_CASE("Dense forward is W x + b for any input layout", "[nn][dense]") {
  using D = Dense<double, 3, 4>;
  Rng rng(11);
  Eigen::VectorXd params = normal_matrix(D::num_params, 1, rng);
  Eigen::VectorXd grads = Eigen::VectorXd::Zero(D::num_params);
  D layer(params.data(), grads.data());
  const Eigen::MatrixXd x = normal_matrix(3, 5, rng);
  const Eigen::MatrixXd expected = (layer.weight() * x).colwise() + Eigen::VectorXd(layer.bias());
  const Eigen::Matrix<double, 4, Eigen::Dynamic> y = layer.forward(x);
  CHECK(y.isApprox(expected, 1e-14));
  const Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> x_row = x;
  CHECK(layer.forward(x_row).isApprox(expected, 1e-14));
  // With an activation, into a block of a bigger matrix.
  Eigen::MatrixXd big = Eigen::MatrixXd::Zero(6, 5);
  layer.forward<Tanh>(x, big.middleRows(1, 4));
  CHECK(big.middleRows(1, 4).isApprox(expected.array().tanh().matrix(), 1e-14));
  CHECK(big.row(0).isZero());
  CHECK(big.row(5).isZero());
}

TEST_CASE("Dense backward matches finite differences (parameters and input)", "[nn][dense]") {
  using D = Dense<double, 3, 4>;
  Rng rng(12);
  const Eigen::VectorXd params0 = normal_matrix(D::num_params, 1, rng);
  const Eigen::MatrixXd x = normal_matrix(3, 5, rng);
  const Eigen::MatrixXd c = normal_matrix(4, 5, rng);  // L = sum(c .* y^2)

  const auto loss_of = [&](const Eigen::VectorXd& p, const Eigen::MatrixXd& in) {
    Eigen::VectorXd pc = p;
    Eigen::VectorXd gc = Eigen::VectorXd::Zero(D::num_params);
    const D l(pc.data(), gc.data());
    const Eigen::MatrixXd y = l.forward(in);
    return (c.array() * y.array().square()).sum();
  };

  Eigen::VectorXd params = params0;
  Eigen::VectorXd grads = Eigen::VectorXd::Zero(D::num_params);
  D layer(params.data(), grads.data());
  const Eigen::MatrixXd y = layer.forward(x);
  const Eigen::MatrixXd dy = 2.0 * c.cwiseProduct(y);
  Eigen::MatrixXd dx;
  layer.backward(x, dy, dx);
  REQUIRE(dx.rows() == 3);
  REQUIRE(dx.cols() == 5);

  const auto rp = check_gradient([&](const Eigen::VectorXd& p) { return loss_of(p, x); }, params0, grads);
  CHECK(rp.num_checked == D::num_params);
  CHECK(rp.max_rel_error < 1e-6);
  const auto rx = check_input_gradient([&](const Eigen::MatrixXd& in) { return loss_of(params0, in); }, x, dx);
  CHECK(rx.max_rel_error < 1e-6);

  // Gradients accumulate; the returning overload gives the same input gradient.
  const Eigen::VectorXd once = grads;
  const Eigen::MatrixXd dx2 = layer.backward(x, dy);
  CHECK(grads.isApprox(2.0 * once, 1e-14));
  CHECK(dx2.isApprox(dx, 1e-14));
}

TEST_CASE("Dense tiles large products without changing the result", "[nn][dense]") {
  // A 200 x 300 layer over 700 samples is split into several Eigen products (depth > 256).
  using D = Dense<double, 300, 200>;
  Rng rng(13);
  Eigen::VectorXd params = 0.05 * normal_matrix(D::num_params, 1, rng);
  Eigen::VectorXd grads = Eigen::VectorXd::Zero(D::num_params);
  D layer(params.data(), grads.data());
  const Eigen::MatrixXd x = normal_matrix(300, 700, rng);
  const Eigen::MatrixXd dy = normal_matrix(200, 700, rng);
  const Eigen::MatrixXd w = layer.weight();
  const Eigen::MatrixXd y = layer.forward(x);
  const Eigen::MatrixXd expected = (w * x).colwise() + Eigen::VectorXd(layer.bias());
  CHECK(y.isApprox(expected, 1e-12));
  Eigen::MatrixXd dx;
  layer.backward(x, dy, dx);
  CHECK(dx.isApprox(w.transpose() * dy, 1e-12));
  const Eigen::MatrixXd dw_expected = dy * x.transpose();
  CHECK(Eigen::MatrixXd(layer.weight_grad()).isApprox(dw_expected, 1e-12));
  CHECK(Eigen::VectorXd(layer.bias_grad()).isApprox(Eigen::VectorXd(dy.rowwise().sum()), 1e-12));
}
