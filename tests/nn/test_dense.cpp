#include "nn_test_support.hpp"

#include <armxfer/nn/dense.hpp>
#include <armxfer/nn/gradient_check.hpp>
#include <catch2/catch.hpp>

#include <cmath>
#include <type_traits>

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

namespace {

// Dense<S, In, Out>'s three products (forward, input gradient, weight gradient; overwrite and
// accumulate) through `detail::product`, on operands that are blocks of wider matrices, against
// the same products evaluated by Eigen in double precision. The columns outside the result's
// block must stay untouched.
template <class S, int In, int Out>
void check_products(Index B, Rng& rng) {
  using W = Eigen::Matrix<S, Out, In>;
  const Eigen::Matrix<S, Eigen::Dynamic, 1> w_store = normal_matrix(Out * In, 1, rng).cast<S>();
  const Eigen::Map<const W> w(w_store.data());
  const Eigen::Matrix<S, In, Eigen::Dynamic> x_all = normal_matrix(In, B + 3, rng).cast<S>();
  const Eigen::Matrix<S, Out, Eigen::Dynamic> dy_all = normal_matrix(Out, B + 3, rng).cast<S>();
  const auto x = x_all.middleCols(2, B);
  const auto dy = dy_all.middleCols(1, B);
  const Eigen::Matrix<S, Out, Eigen::Dynamic> y0 = normal_matrix(Out, B + 2, rng).cast<S>();
  const Eigen::Matrix<S, In, Eigen::Dynamic> dx0 = normal_matrix(In, B + 2, rng).cast<S>();
  const Eigen::Matrix<S, Eigen::Dynamic, 1> dw0_store = normal_matrix(Out * In, 1, rng).cast<S>();
  const Eigen::Map<const W> dw0(dw0_store.data());
  const Eigen::MatrixXd wd = w.template cast<double>();
  const Eigen::MatrixXd xd = x.template cast<double>();
  const Eigen::MatrixXd dyd = dy.template cast<double>();
  INFO("In = " << In << ", Out = " << Out << ", B = " << B << ", scalar of " << sizeof(S) << " bytes");
  for (const bool accumulate : {false, true}) {
    INFO("accumulate = " << accumulate);
    Eigen::Matrix<S, Out, Eigen::Dynamic> y = y0;
    Eigen::Matrix<S, In, Eigen::Dynamic> dx = dx0;
    Eigen::Matrix<S, Eigen::Dynamic, 1> dw_store = dw0_store;
    Eigen::Map<W> dw(dw_store.data());
    if (accumulate) {
      detail::product<true>(y.middleCols(1, B), w, x);
      detail::product<true>(dx.middleCols(1, B), w.transpose(), dy);
      detail::product<true>(dw, dy, x.transpose());
    } else {
      detail::product<false>(y.middleCols(1, B), w, x);
      detail::product<false>(dx.middleCols(1, B), w.transpose(), dy);
      detail::product<false>(dw, dy, x.transpose());
    }
    const double tol = std::is_same_v<S, float> ? 1e-5 : 1e-13;
    const auto close = [&](const auto& got, Eigen::MatrixXd expected, const auto& initial) {
      if (accumulate) expected += initial.template cast<double>();
      const double scale = 1.0 + expected.cwiseAbs().maxCoeff();
      const double error = (got.template cast<double>() - expected).cwiseAbs().maxCoeff();
      return error <= tol * scale * std::sqrt(double(In + Out + B));
    };
    CHECK(close(y.middleCols(1, B), wd * xd, y0.middleCols(1, B)));
    CHECK(close(dx.middleCols(1, B), wd.transpose() * dyd, dx0.middleCols(1, B)));
    CHECK(close(dw, dyd * xd.transpose(), dw0));
    CHECK(y.col(0) == y0.col(0));
    CHECK(y.col(B + 1) == y0.col(B + 1));
    CHECK(dx.col(0) == dx0.col(0));
    CHECK(dx.col(B + 1) == dx0.col(B + 1));
  }
}

}  // namespace

TEST_CASE("Dense's products are right on every path of the kernel", "[nn][dense]") {
  // The paths, by shape: one sample (B = 1) through the fixed-size kernels; the lazy product on
  // the weight's own sizes (2 and 4 inputs), and in `gemm` after copying a row-major operand
  // (the input gradient of 3 and 1 outputs, the weight gradient at B = 3); a matrix-vector
  // product per row (the weight gradient of 3 and 1 outputs; a 1-output layer's weights are
  // stored row-major) or per column (of 2 and 4 inputs); GEMM; and tiles (depth 300 > 256, and
  // 200 rows over tiles of 64).
  Rng rng(21);
  for (const Index B : {Index(1), Index(3), Index(37), Index(256)}) {
    check_products<float, 2, 64>(B, rng);
    check_products<float, 4, 64>(B, rng);
    check_products<float, 12, 64>(B, rng);
    check_products<float, 64, 3>(B, rng);
    check_products<float, 64, 1>(B, rng);
    check_products<double, 64, 64>(B, rng);
  }
  check_products<float, 300, 200>(700, rng);
  check_products<double, 300, 20>(700, rng);
}

TEST_CASE("Dense's products read an expression that is not in memory", "[nn][dense]") {
  // A product whose operand is an expression evaluates it first, with the same numbers.
  Rng rng(22);
  const Eigen::MatrixXf w = normal_matrix(5, 6, rng).cast<float>();
  const Eigen::MatrixXf x = normal_matrix(6, 9, rng).cast<float>();
  Eigen::MatrixXf direct(5, 9), via_expression(5, 9);
  const Eigen::MatrixXf twice = 2.0f * x;
  detail::product<false>(direct, w, twice);
  detail::product<false>(via_expression, w, 2.0f * x);
  CHECK(direct == via_expression);
}
