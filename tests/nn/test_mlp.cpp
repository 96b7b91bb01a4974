#include "nn_test_support.hpp"

#include <armxfer/nn/gradient_check.hpp>
#include <armxfer/nn/mlp.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <utility>

using namespace armxfer;
using armxfer_test::normal_matrix;

namespace {

// L = sum(c .* y^2) over the batch: the loss used by every gradient check here.
double weighted_square_loss(const Eigen::MatrixXd& y, const Eigen::MatrixXd& c) {
  return (c.array() * y.array().square()).sum();
}

template <class Net>
void check_mlp_gradients(Net& net, std::uint64_t seed) {
  Rng rng(seed);
  const Eigen::MatrixXd x = normal_matrix(Net::in_dim, 5, rng);
  const Eigen::MatrixXd c = normal_matrix(Net::out_dim, 5, rng);
  const Eigen::VectorXd params0 = net.params();

  const auto loss_params = [&](const Eigen::VectorXd& p) {
    Net copy = net;
    copy.params() = p;
    return weighted_square_loss(copy.forward(x), c);
  };
  const auto loss_input = [&](const Eigen::MatrixXd& in) {
    Net copy = net;
    return weighted_square_loss(copy.forward(in), c);
  };

  net.zero_grad();
  const Eigen::MatrixXd y = net.forward(x);
  const Eigen::MatrixXd dx = net.backward(2.0 * c.cwiseProduct(y));
  const Eigen::VectorXd grads = net.grads();
  REQUIRE(grads.norm() > 0.0);

  const auto rp = check_gradient(loss_params, params0, grads);
  INFO("worst parameter " << rp.worst_index << ": analytic " << rp.worst_analytic << ", numeric "
                          << rp.worst_numeric);
  CHECK(rp.num_checked == Net::num_params);
  CHECK(rp.max_rel_error < 1e-6);
  const auto rx = check_input_gradient(loss_input, x, dx);
  INFO("worst input " << rx.worst_index);
  CHECK(rx.max_rel_error < 1e-6);
}

}  // namespace

TEST_CASE("Mlp compile-time sizes and parameter layout", "[nn][mlp]") {
  using Net = Mlp<4, 64, 64, 2>;
  static_assert(std::is_same_v<Net::Scalar, float>);
  static_assert(std::is_same_v<Net::Activation, Tanh>);
  static_assert(Net::in_dim == 4 && Net::out_dim == 2 && Net::num_layers == 3);
  static_assert(Net::num_params == (4 * 64 + 64) + (64 * 64 + 64) + (64 * 2 + 2));
  static_assert(Net::param_offset(1) == 4 * 64 + 64);
  static_assert(std::is_same_v<Net::Layer<2>, Dense<float, 64, 2>>);
  static_assert(BasicMlp<double, Relu, 7, 1>::num_layers == 1);
  Net net;
  CHECK(net.params().size() == Net::num_params);
  CHECK(net.grads().size() == Net::num_params);
  CHECK(net.params().isZero());
  CHECK(net.layer<0>().weight().data() == net.params().data());
  CHECK(net.layer<1>().weight().data() == net.params().data() + Net::param_offset(1));
  CHECK(net.layer<2>().bias().data() == net.params().data() + Net::param_offset(2) + 64 * 2);
  CHECK(net.layer<2>().bias_grad().data() == net.grads().data() + Net::num_params - 2);
}

TEST_CASE("Tanh Mlp gradients match finite differences", "[nn][mlp]") {
  BasicMlp<double, Tanh, 3, 8, 8, 2> net;
  Rng rng(21);
  net.init_orthogonal(rng);
  net.params() += 0.1 * normal_matrix(net.num_params, 1, rng);  // non-zero biases too
  check_mlp_gradients(net, 22);
}

TEST_CASE("Relu Mlp gradients match finite differences", "[nn][mlp]") {
  BasicMlp<double, Relu, 3, 8, 8, 2> net;
  Rng rng(23);
  net.init_orthogonal(rng);
  net.params() += 0.1 * normal_matrix(net.num_params, 1, rng);
  check_mlp_gradients(net, 24);
}

TEST_CASE("A single-layer (linear) Mlp has the gradients of its Dense layer", "[nn][mlp]") {
  BasicMlp<double, Tanh, 4, 3> net;
  Rng rng(25);
  net.params() = normal_matrix(net.num_params, 1, rng);
  check_mlp_gradients(net, 26);
}

TEST_CASE("Gradients flow through chained networks", "[nn][mlp]") {
  using MapNet = BasicMlp<double, Tanh, 2, 6, 3>;
  using Policy = BasicMlp<double, Tanh, 3, 8, 2>;
  Rng rng(31);
  MapNet map(rng);
  Policy policy(rng, std::sqrt(2.0), 0.5);
  const Eigen::MatrixXd x = normal_matrix(2, 5, rng);
  const Eigen::MatrixXd c = normal_matrix(2, 5, rng);

  const Eigen::MatrixXd& z = map.forward(x);
  const Eigen::MatrixXd y = policy.forward(z);
  const Eigen::MatrixXd& dz = policy.backward(2.0 * c.cwiseProduct(y));
  const Eigen::MatrixXd dx = map.backward(dz);

  const auto loss_map = [&](const Eigen::VectorXd& p) {
    MapNet m = map;
    m.params() = p;
    Policy q = policy;
    return weighted_square_loss(q.forward(m.forward(x)), c);
  };
  const auto r = check_gradient(loss_map, map.params(), map.grads());
  CHECK(r.max_rel_error < 1e-6);
  const auto loss_x = [&](const Eigen::MatrixXd& in) {
    MapNet m = map;
    Policy q = policy;
    return weighted_square_loss(q.forward(m.forward(in)), c);
  };
  CHECK(check_input_gradient(loss_x, x, dx).max_rel_error < 1e-6);
}

TEST_CASE("Batched and single-sample forward agree, for any input layout", "[nn][mlp]") {
  using Net = BasicMlp<double, Tanh, 3, 16, 2>;
  Rng rng(41);
  Net net(rng, std::sqrt(2.0), 1.0);
  const Eigen::MatrixXd x = normal_matrix(3, 7, rng);
  const Eigen::MatrixXd y = net.forward(x);
  REQUIRE(y.rows() == 2);
  REQUIRE(y.cols() == 7);
  CHECK(net.batch_size() == 7);
  for (Index j = 0; j < x.cols(); ++j) {
    const Net::Output yj = net.forward(x.col(j));
    CHECK(yj.isApprox(y.col(j), 1e-13));
  }
  const Batch<double, 3> x_row = x;  // row-major batch, as environments store them
  CHECK(net.forward(x_row).isApprox(y, 1e-13));
  CHECK(net.forward(2.0 * x - x).isApprox(y, 1e-13));  // an expression
  const Eigen::VectorXd dyn = x.col(3);
  CHECK(net.forward(dyn).isApprox(y.col(3), 1e-13));
  CHECK(net.output().isApprox(y, 1e-13));
}

TEST_CASE("backward accumulates into grads() and checks the batch", "[nn][mlp]") {
  using Net = BasicMlp<double, Tanh, 3, 8, 2>;
  Rng rng(51);
  Net net(rng);
  const Eigen::MatrixXd x = normal_matrix(3, 4, rng);
  const Eigen::MatrixXd d = normal_matrix(2, 4, rng);
  CHECK_THROWS_AS(net.backward(d), std::invalid_argument);  // no forward yet
  net.forward(x);
  net.backward(d);
  const Eigen::VectorXd once = net.grads();
  REQUIRE(once.norm() > 0.0);
  net.backward(d);
  CHECK(net.grads().isApprox(2.0 * once, 1e-14));
  net.zero_grad();
  CHECK(net.grads().isZero(0.0));
  CHECK_THROWS_AS(net.backward(Eigen::MatrixXd::Ones(2, 3)), std::invalid_argument);
  CHECK_THROWS_AS(net.forward(Eigen::MatrixXd::Ones(4, 3)), std::invalid_argument);
}

TEST_CASE("backward_input and backward_params are backward's input and parameter gradients bit for bit",
          "[nn][mlp]") {
  using Net = Mlp<5, 64, 64, 3>;
  Rng rng(52);
  Net net(rng);
  // Batches below, at and across the chunk size of the batched passes.
  for (const Index B : {Index(1), Index(37), Index(256), Index(1000)}) {
    CAPTURE(B);
    const Eigen::MatrixXf x = normal_matrix(5, B, rng).cast<float>();
    const Eigen::MatrixXf d = normal_matrix(3, B, rng).cast<float>();
    const Eigen::VectorXf start = normal_matrix(Net::num_params, 1, rng).cast<float>();
    Net full = net, input = net, params = net;
    full.grads() = start;  // backward and backward_params accumulate onto the same gradient
    full.forward(x);
    const Eigen::MatrixXf dx = full.backward(d);

    // backward_input: the same input gradient, grads() untouched.
    input.forward(x);
    input.grads().setConstant(7.0f);
    const Eigen::MatrixXf only = input.backward_input(d);
    CHECK((only.array() == dx.array()).all());
    CHECK((input.input_grad().array() == dx.array()).all());
    CHECK((input.grads().array() == 7.0f).all());
    CHECK_THROWS_AS(input.backward_input(Eigen::MatrixXf::Ones(3, B + 1)), std::invalid_argument);
    CHECK_THROWS_AS(input.backward_input(Eigen::MatrixXf::Ones(2, B)), std::invalid_argument);

    // backward_params: the same accumulated parameter gradient.
    params.grads() = start;
    params.forward(x);
    params.backward_params(d);
    CHECK((params.grads().array() == full.grads().array()).all());
    CHECK_FALSE((params.grads().array() == start.array()).all());
    CHECK_THROWS_AS(params.backward_params(Eigen::MatrixXf::Ones(3, B + 1)), std::invalid_argument);
  }
}

TEST_CASE("init_orthogonal gives gain-scaled orthogonal weights and zero biases", "[nn][mlp][init]") {
  BasicMlp<double, Tanh, 3, 8, 8, 2> net;
  Rng rng(61);
  net.params().setOnes();
  net.init_orthogonal(rng, std::sqrt(2.0), 0.01);
  const Eigen::MatrixXd w0 = net.layer<0>().weight();  // 8 x 3, tall: orthogonal columns
  const Eigen::MatrixXd w1 = net.layer<1>().weight();  // 8 x 8, square
  const Eigen::MatrixXd w2 = net.layer<2>().weight();  // 2 x 8, wide: orthogonal rows
  CHECK((w0.transpose() * w0).isApprox(2.0 * Eigen::MatrixXd::Identity(3, 3), 1e-12));
  CHECK((w1 * w1.transpose()).isApprox(2.0 * Eigen::MatrixXd::Identity(8, 8), 1e-12));
  CHECK((w1.transpose() * w1).isApprox(2.0 * Eigen::MatrixXd::Identity(8, 8), 1e-12));
  CHECK((w2 * w2.transpose()).isApprox(1e-4 * Eigen::MatrixXd::Identity(2, 2), 1e-12));
  CHECK(net.layer<0>().bias().isZero(0.0));
  CHECK(net.layer<1>().bias().isZero(0.0));
  CHECK(net.layer<2>().bias().isZero(0.0));
  // The weights are not trivially structured (e.g. a signed identity).
  CHECK(w1.cwiseAbs().maxCoeff() < 0.99 * std::sqrt(2.0));

  // float, with the default gains (sqrt(2) hidden, 1 output).
  Mlp<4, 64, 64, 2> f;
  Rng rng_f(62);
  f.init_orthogonal(rng_f);
  const Eigen::MatrixXf v = f.layer<1>().weight();
  CHECK((v * v.transpose()).isApprox(2.0f * Eigen::MatrixXf::Identity(64, 64), 1e-4f));
  const Eigen::MatrixXf u = f.layer<2>().weight();
  CHECK((u * u.transpose()).isApprox(Eigen::MatrixXf::Identity(2, 2), 1e-5f));
  CHECK_THROWS_AS(f.init_orthogonal(rng_f, std::nanf("")), std::invalid_argument);
}

TEST_CASE("init_orthogonal is deterministic given the seed", "[nn][mlp][init]") {
  using Net = BasicMlp<double, Tanh, 3, 8, 8, 2>;
  Rng a(71), b(71), c(72);
  Net na(a), nb(b), nc(c);
  CHECK(na.params() == nb.params());
  CHECK(a == b);  // the streams advanced identically
  CHECK((na.params() - nc.params()).cwiseAbs().maxCoeff() > 1e-3);
}

TEST_CASE("Copies are deep and their layers view their own buffers", "[nn][mlp]") {
  using Net = BasicMlp<double, Tanh, 3, 8, 2>;
  Rng rng(81);
  Net original(rng);
  const Eigen::MatrixXd x = normal_matrix(3, 4, rng);
  const Eigen::MatrixXd y0 = original.forward(x);
  const Eigen::VectorXd p0 = original.params();

  Net copy = original;
  CHECK(copy.params() == original.params());
  CHECK(copy.layer<0>().weight().data() == copy.params().data());
  CHECK(copy.layer<1>().weight().data() != original.layer<1>().weight().data());
  CHECK(copy.layer<1>().bias_grad().data() == copy.grads().data() + Net::param_offset(1) + 16);
  copy.layer<1>().bias()(0) += 1.0;      // through the copy's layer view
  copy.params()[Net::num_params - 1] += 1.0;  // through the copy's flat buffer (last bias)
  CHECK(original.params() == p0);
  const Eigen::MatrixXd y_copy = copy.forward(x);
  CHECK((y_copy.array() - y0.array() - 1.0).abs().maxCoeff() < 1e-12);
  CHECK(original.forward(x) == y0);
  copy.backward(Eigen::MatrixXd::Ones(2, 4));
  CHECK(original.grads().isZero(0.0));
  CHECK(copy.grads().norm() > 0.0);

  Net assigned;
  assigned = copy;
  CHECK(assigned.layer<1>().weight().data() == assigned.params().data() + Net::param_offset(1));
  CHECK(assigned.forward(x) == y_copy);

  Net moved(std::move(assigned));
  CHECK(moved.layer<0>().weight().data() == moved.params().data());
  CHECK(moved.forward(x) == y_copy);
  Net move_assigned;
  move_assigned = std::move(moved);
  CHECK(move_assigned.layer<1>().bias().data() ==
        move_assigned.params().data() + Net::param_offset(1) + 16);
  CHECK(move_assigned.forward(x) == y_copy);
  moved = original;  // a moved-from network can be assigned to
  CHECK(moved.forward(x) == y0);
}
