#include "nn_test_support.hpp"

#include <armxfer/nn/dense.hpp>
#include <armxfer/nn/gradient_check.hpp>
#include <catch2/catch.hpp>

#include <cstring>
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

template <class M>
bool same_bits(const M& a, const M& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(typename M::Scalar) * std::size_t(a.size())) == 0;
}

// Dense<S, In, Out>'s three products (forward, input gradient, weight gradient; overwrite and
// accumulate) over a batch of B columns of a wider matrix, through `tiled_product` and through
// `detail::typed_tiled_product`.
template <class S, int In, int Out>
void check_views_match_typed_products(Index B, Rng& rng) {
  using W = Eigen::Matrix<S, Out, In>;
  const W w_store = normal_matrix(Out, In, rng).cast<S>();
  const Eigen::Map<const W> w(w_store.data());
  const Eigen::Matrix<S, In, Eigen::Dynamic> x_all = normal_matrix(In, B + 3, rng).cast<S>();
  const Eigen::Matrix<S, Out, Eigen::Dynamic> dy_all = normal_matrix(Out, B + 3, rng).cast<S>();
  const auto x = x_all.middleCols(2, B);
  const auto dy = dy_all.middleCols(1, B);
  const Eigen::Matrix<S, Out, Eigen::Dynamic> y0 = normal_matrix(Out, B + 2, rng).cast<S>();
  const Eigen::Matrix<S, In, Eigen::Dynamic> dx0 = normal_matrix(In, B + 2, rng).cast<S>();
  const W dw0 = normal_matrix(Out, In, rng).cast<S>();
  INFO("In = " << In << ", Out = " << Out << ", B = " << B << ", scalar of " << sizeof(S) << " bytes");
  for (const bool accumulate : {false, true}) {
    INFO("accumulate = " << accumulate);
    Eigen::Matrix<S, Out, Eigen::Dynamic> y_view = y0, y_typed = y0;
    Eigen::Matrix<S, In, Eigen::Dynamic> dx_view = dx0, dx_typed = dx0;
    W dw_view = dw0, dw_typed = dw0;
    auto yv = y_view.middleCols(1, B);
    auto yt = y_typed.middleCols(1, B);
    auto dxv = dx_view.middleCols(1, B);
    auto dxt = dx_typed.middleCols(1, B);
    Eigen::Map<W> dwv(dw_view.data()), dwt(dw_typed.data());
    const auto products = [&](auto acc) {
      constexpr bool A = decltype(acc)::value;
      detail::tiled_product<A>(yv, w, x);
      detail::typed_tiled_product<A>(yt, w, x);
      detail::tiled_product<A>(dxv, w.transpose(), dy);
      detail::typed_tiled_product<A>(dxt, w.transpose(), dy);
      detail::tiled_product<A>(dwv, dy, x.transpose());
      detail::typed_tiled_product<A>(dwt, dy, x.transpose());
    };
    if (accumulate) products(std::true_type{});
    else products(std::false_type{});
    CHECK(same_bits(y_view, y_typed));
    CHECK(same_bits(dx_view, dx_typed));
    CHECK(same_bits(dw_view, dw_typed));
    // And they are the products (the columns outside the block untouched).
    const S tol = std::is_same_v<S, float> ? S(1e-4) : S(1e-12);
    Eigen::Matrix<S, Out, Eigen::Dynamic> y_expected = w * x;
    if (accumulate) y_expected += y0.middleCols(1, B);
    CHECK(y_view.middleCols(1, B).isApprox(y_expected, tol));
    CHECK(y_view.col(0) == y0.col(0));
    CHECK(y_view.col(B + 1) == y0.col(B + 1));
    W dw_expected = dy * x.transpose();
    if (accumulate) dw_expected += dw0;
    CHECK(dw_view.isApprox(dw_expected, tol));
  }
}

}  // namespace

TEST_CASE("Dense's products through dynamic-size views equal the products on the layer's own types bit for bit",
          "[nn][dense]") {
  // The views (which let every layer shape share Eigen's kernels) must not change a single bit:
  // the study's numbers were produced with the typed products. Layers of the study's networks:
  // 4 and 12 inputs (the lazy product and GEMM forward), 3 outputs (a lazy input gradient over a
  // compile-time depth of 3, which rounds differently on dynamic types), 1 output (row-major
  // weights); and one wide enough to be tiled (depth 300 > 256). Each typed shape costs about
  // 20 s of compile time, hence so few.
  Rng rng(21);
  for (const Index B : {Index(1), Index(3), Index(37), Index(256)}) {
    check_views_match_typed_products<float, 4, 64>(B, rng);
    check_views_match_typed_products<float, 12, 64>(B, rng);
    check_views_match_typed_products<float, 64, 3>(B, rng);
    check_views_match_typed_products<float, 64, 1>(B, rng);
  }
  check_views_match_typed_products<float, 300, 20>(700, rng);
}
