#include "nn_test_support.hpp"

#include <armxfer/core/error.hpp>
#include <armxfer/nn/adam.hpp>
#include <armxfer/nn/mlp.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

using namespace armxfer;
using armxfer_test::normal_matrix;
using Catch::Matchers::Contains;

TEST_CASE("Adam::Config has PPO's defaults and is validated by name", "[nn][adam]") {
  const Adam<float>::Config c;
  CHECK(c.lr == Approx(3e-4f));
  CHECK(c.beta1 == Approx(0.9f));
  CHECK(c.beta2 == Approx(0.999f));
  CHECK(c.eps == Approx(1e-5f));
  CHECK_NOTHROW(Adam<float>(10));

  auto with = [](auto edit) {
    Adam<double>::Config cfg;
    edit(cfg);
    return cfg;
  };
  CHECK_THROWS_WITH(Adam<double>(3, with([](auto& x) { x.lr = 0.0; })), Contains("lr = 0"));
  CHECK_THROWS_WITH(Adam<double>(3, with([](auto& x) { x.lr = -1.0; })), Contains("lr = -1"));
  CHECK_THROWS_WITH(Adam<double>(3, with([](auto& x) { x.beta1 = 1.0; })), Contains("beta1 = 1"));
  CHECK_THROWS_WITH(Adam<double>(3, with([](auto& x) { x.beta2 = -0.5; })), Contains("beta2 = -0.5"));
  CHECK_THROWS_WITH(Adam<double>(3, with([](auto& x) { x.eps = 0.0; })), Contains("eps = 0"));
  CHECK_THROWS_AS(Adam<double>(3, with([](auto& x) { x.eps = std::nan(""); })), std::invalid_argument);
  CHECK_THROWS_AS(Adam<double>(-1), std::invalid_argument);
}

TEST_CASE("Adam's bias-corrected first step moves each parameter by about lr * sign(g)", "[nn][adam]") {
  Rng rng(91);
  const Index n = 50;
  const Eigen::VectorXd p0 = normal_matrix(n, 1, rng);
  Eigen::VectorXd g = normal_matrix(n, 1, rng);
  g = g.unaryExpr([](double v) { return v < 0 ? v - 0.1 : v + 0.1; });  // |g| >= 0.1 >> eps
  Adam<double> adam(n);
  Eigen::VectorXd p = p0;
  adam.step(p, g);
  CHECK(adam.t() == 1);
  const double lr = adam.config().lr;
  for (Index i = 0; i < n; ++i) {
    REQUIRE(p[i] - p0[i] == Approx(-lr * (g[i] > 0 ? 1.0 : -1.0)).epsilon(2e-4));
  }
  CHECK(adam.m().isApprox(0.1 * g, 1e-12));
  CHECK(adam.v().isApprox(0.001 * g.cwiseAbs2(), 1e-12));
  CHECK(adam.bias_correction1() == Approx(0.1));
  CHECK(adam.bias_correction2() == Approx(0.001));
}

TEST_CASE("Adam minimises an ill-conditioned quadratic (annealed lr override)", "[nn][adam]") {
  Rng rng(92);
  const Index n = 20;
  const Eigen::VectorXd a = (normal_matrix(n, 1, rng).array().abs() * 10.0 + 0.1).matrix();
  const Eigen::VectorXd target = normal_matrix(n, 1, rng);
  const auto f = [&](const Eigen::VectorXd& p) {
    return 0.5 * (a.array() * (p - target).array().square()).sum();
  };
  Eigen::VectorXd p = Eigen::VectorXd::Zero(n);
  const double f0 = f(p);
  Adam<double> adam(n);
  const int steps = 3000;
  for (int t = 0; t < steps; ++t) {
    const Eigen::VectorXd g = a.cwiseProduct(p - target);
    adam.step(p, g, 0.05 * (1.0 - double(t) / steps));
  }
  CHECK(f(p) < 1e-6 * f0);
  CHECK((p - target).cwiseAbs().maxCoeff() < 1e-3);
}

TEST_CASE("Adam refuses non-finite gradients without changing anything", "[nn][adam]") {
  Adam<float> adam(3);
  Eigen::VectorXf p = Eigen::VectorXf::Ones(3);
  Eigen::VectorXf g(3);
  g << 1.0f, std::numeric_limits<float>::quiet_NaN(), 2.0f;
  CHECK_FALSE(all_finite(g));
  CHECK_THROWS_AS(adam.step(p, g), NumericalError);
  g[1] = std::numeric_limits<float>::infinity();
  CHECK_FALSE(all_finite(g));
  CHECK_THROWS_AS(adam.step(p, g), NumericalError);
  CHECK(p == Eigen::VectorXf::Ones(3));
  CHECK(adam.t() == 0);
  CHECK(adam.m().isZero(0.0f));
  CHECK(adam.v().isZero(0.0f));
  g[1] = 0.0f;
  CHECK(all_finite(g));
  CHECK_NOTHROW(adam.step(p, g));
  CHECK(adam.t() == 1);
  Eigen::VectorXf wrong = Eigen::VectorXf::Ones(4);
  CHECK_THROWS_AS(adam.step(wrong, wrong), std::invalid_argument);
}

TEST_CASE("Adam's state round-trips for checkpoints, and a zero lr only advances t", "[nn][adam]") {
  Rng rng(93);
  const Index n = 8;
  Adam<double> a(n);
  Eigen::VectorXd pa = normal_matrix(n, 1, rng);
  for (int t = 0; t < 3; ++t) a.step(pa, normal_matrix(n, 1, rng));
  Adam<double> b(n);
  b.set_state(a.m(), a.v(), a.t());
  CHECK(b.t() == 3);
  Eigen::VectorXd pb = pa;
  const Eigen::VectorXd g = normal_matrix(n, 1, rng);
  a.step(pa, g);
  b.step(pb, g);
  CHECK(pa == pb);
  CHECK(a.m() == b.m());
  CHECK(a.v() == b.v());

  const Eigen::VectorXd before = pa;
  a.step(pa, g, 0.0);
  CHECK(pa == before);
  CHECK(a.t() == 5);
  CHECK_THROWS_AS(b.set_state(a.m(), -a.v(), 1), std::invalid_argument);
  CHECK_THROWS_AS(b.set_state(a.m(), a.v(), -1), std::invalid_argument);
  a.reset();
  CHECK(a.t() == 0);
  CHECK(a.m().isZero(0.0));
}

TEST_CASE("Adam steps an Mlp through its flat buffers", "[nn][adam]") {
  Mlp<2, 4, 1> net;
  Rng rng(94);
  net.init_orthogonal(rng);
  const Eigen::VectorXf before = net.params();
  net.grads().setOnes();
  Adam<float> adam(net.num_params);
  adam.step(net.params(), net.grads());
  CHECK((net.params() - before).isApprox(Eigen::VectorXf::Constant(net.num_params, -3e-4f), 1e-3f));
}

TEST_CASE("clip_grad_norm returns the pre-clip norm and clips to max_norm", "[nn][adam]") {
  Eigen::VectorXf g(2);
  g << 3.0f, 4.0f;
  CHECK(clip_grad_norm(g, 10.0) == Approx(5.0));
  CHECK(g == Eigen::Vector2f(3.0f, 4.0f));
  CHECK(clip_grad_norm(g, 1.0) == Approx(5.0));
  CHECK(g.norm() == Approx(1.0f).epsilon(1e-5));
  CHECK(g[0] / g[1] == Approx(0.75f));
  CHECK_THROWS_AS(clip_grad_norm(g, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(clip_grad_norm(g, -1.0), std::invalid_argument);

  Eigen::VectorXd big = Eigen::VectorXd::Ones(10);
  CHECK(clip_grad_norm(big.head(4), 1.0) == Approx(2.0));  // a block: only it is clipped
  CHECK(big.head(4).norm() == Approx(1.0).epsilon(1e-5));
  CHECK(big.tail(6) == Eigen::VectorXd::Ones(6));

  Mlp<2, 4, 1> net;
  net.grads().setConstant(2.0f);
  const double n0 = clip_grad_norm(net.grads(), 0.5);
  CHECK(n0 == Approx(2.0 * std::sqrt(double(net.num_params))));
  CHECK(net.grads().norm() == Approx(0.5f).epsilon(1e-5));

  Eigen::VectorXf bad(2);
  bad << 1.0f, std::numeric_limits<float>::quiet_NaN();
  CHECK(std::isnan(clip_grad_norm(bad, 1.0)));
  CHECK(bad[0] == 1.0f);
}
