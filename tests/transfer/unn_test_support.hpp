// Shared by the UNN tests (split into small translation units: one PPO instantiation set each,
// so they compile in parallel).
#pragma once
#include <armxfer/core/reflect.hpp>
#include <armxfer/env/scripted.hpp>
#include <armxfer/nn/gradient_check.hpp>
#include <armxfer/rl/evaluate.hpp>
#include <armxfer/rl/ppo.hpp>
#include <armxfer/transfer/transfer.hpp>
#include <armxfer/transfer/unn_train.hpp>

#include <catch2/catch.hpp>
#include <cstdio>

using namespace armxfer;

namespace unn_test {

using Arm2 = PlanarArm<2>;
using Arm3 = PlanarArm<3>;
using Reach2 = Env<Arm2, Task<Reach>>;
using Reach3 = Env<Arm3, Task<Reach>>;
using Push3 = Env<Arm3, Task<Push>>;

using Unn2 = StandardUnn<2, Task<Reach>::task_dim>;
using Unn3 = StandardUnn<3, Task<Reach>::task_dim>;

// Double-precision nets for the gradient checks: small widths, a joint-conditioned decoder and a
// latent-only one.
using UnnD = StandardUnn<3, 2, 5, 7, double>;
using UnnLatentOnlyD = UnnNet<BasicMlp<double, Tanh, 3, 6, 4>, BasicMlp<double, Tanh, 6, 6, 5>,
                              BasicMlp<double, Tanh, 5, 6, 3>, 3, 2>;

template <class Net>
inline Net random_net(std::uint64_t seed) {
  Rng rng(seed);
  Net net;
  net.init_orthogonal(rng, 1.0, 1.0);
  // Nonzero biases, so their gradients are exercised too.
  for (Index i = 0; i < net.params().size(); ++i)
    if (net.params()[i] == 0.0) net.params()[i] = rng.uniform(-0.2, 0.2);
  return net;
}

inline Eigen::MatrixXd random_matrix(Rng& rng, Index rows, Index cols, double scale = 1.0) {
  Eigen::MatrixXd m(rows, cols);
  for (Index j = 0; j < cols; ++j)
    for (Index i = 0; i < rows; ++i) m(i, j) = rng.uniform(-scale, scale);
  return m;
}

// Checks the parameter and input gradients of L = sum(W .* net(x)) + sum(V .* latent(x)).
template <class Net>
void check_net_gradients(std::uint64_t seed, bool freeze_task) {
  Rng rng(seed);
  Net net = random_net<Net>(seed + 100);
  net.freeze_task_module(freeze_task);
  const Eigen::MatrixXd x = random_matrix(rng, Net::in_dim, 6);
  const Eigen::MatrixXd w = random_matrix(rng, Net::out_dim, 6);
  const Eigen::MatrixXd v = random_matrix(rng, Net::latent_dim, 6);
  net.zero_grad();
  net.forward(x);
  const Eigen::MatrixXd dx = net.backward(w, v);
  const Eigen::VectorXd g = net.grads();
  Net probe = net;
  auto loss_p = [&](const Eigen::VectorXd& p) {
    probe.params() = p;
    const Eigen::MatrixXd out = probe.forward(x);
    return (w.array() * out.array()).sum() + (v.array() * Eigen::MatrixXd(probe.latent()).array()).sum();
  };
  Eigen::VectorXd expected = g;
  if (freeze_task) {
    // The analytic gradient of a frozen module is zero; the finite differences are not: compare
    // the other segments with the full gradient, and the frozen one with zero.
    CHECK(net.task_module_grads().cwiseAbs().maxCoeff() == 0.0);
    Net full = net;
    full.freeze_task_module(false);
    full.zero_grad();
    full.forward(x);
    full.backward(w, v);
    expected = full.grads();
    CHECK(expected.segment(Net::task_module_offset, Net::num_task_module_params).cwiseAbs().maxCoeff() > 0.0);
    CHECK(g.segment(0, Net::num_encoder_params) == expected.segment(0, Net::num_encoder_params));
    CHECK(g.segment(Net::decoder_offset, Net::num_decoder_params) ==
          expected.segment(Net::decoder_offset, Net::num_decoder_params));
  }
  const auto rp = check_gradient(loss_p, Eigen::VectorXd(net.params()), expected);
  INFO("params: max rel " << rp.max_rel_error << " at " << rp.worst_index << " (analytic " << rp.worst_analytic
                          << ", numeric " << rp.worst_numeric << ")");
  CHECK(rp.passed(1e-5));
  auto loss_x = [&](const Eigen::MatrixXd& xx) {
    probe.params() = net.params();
    const Eigen::MatrixXd out = probe.forward(xx);
    return (w.array() * out.array()).sum() + (v.array() * Eigen::MatrixXd(probe.latent()).array()).sum();
  };
  const auto rx = check_input_gradient(loss_x, x, dx);
  INFO("input: max rel " << rx.max_rel_error << " at " << rx.worst_index);
  CHECK(rx.passed(1e-5));
}

// Small PPO settings for a few iterations.
inline PPOConfig tiny_ppo(int iterations) {
  PPOConfig cfg;
  cfg.num_envs = 16;
  cfg.n_steps = 32;
  cfg.minibatch_size = 128;
  cfg.total_timesteps = 16 * 32 * iterations;
  cfg.threads = 1;
  cfg.seed = 3;
  return cfg;
}

}  // namespace unn_test
