// The UNN network: types and sizes, gradients (finite differences), copies and batched passes.
#include "unn_test_support.hpp"

using namespace unn_test;

static_assert(DifferentiableNet<Unn2>);
static_assert(UnnNetwork<Unn3>);
static_assert(PolicyFor<GaussianPolicy<Unn3>, Reach3>);
static_assert(PolicyFor<GaussianPolicy<StandardUnn<3, Task<Push>::task_dim>>, Push3>);
static_assert(!PolicyFor<GaussianPolicy<Unn2>, Reach3>);
static_assert(Unn3::in_dim == 5 && Unn3::out_dim == 3 && Unn3::latent_dim == 32 && Unn3::decoder_sees_joints);
static_assert(!UnnLatentOnlyD::decoder_sees_joints);
static_assert(Unn3::num_params == (3 * 64 + 64) + (64 * 32 + 32) + (34 * 64 + 64) + (64 * 32 + 32) +
                                      (35 * 64 + 64) + (64 * 3 + 3));
static_assert(Unn3::task_module_offset == Unn3::num_encoder_params &&
              Unn3::decoder_offset == Unn3::num_encoder_params + Unn3::num_task_module_params);
// The task module has the same type for every arm: it can be shared.
static_assert(std::is_same_v<Unn2::task_module_type, Unn3::task_module_type>);

TEST_CASE("UnnNet gradients (parameters and inputs, with a latent term) match finite differences", "[unn]") {
  check_net_gradients<UnnD>(1, false);
  check_net_gradients<UnnLatentOnlyD>(2, false);
}

TEST_CASE("UnnNet with a frozen task module: zero gradient there, the others unchanged and correct", "[unn]") {
  check_net_gradients<UnnD>(3, true);
  check_net_gradients<UnnLatentOnlyD>(4, true);
}

// One combination of frozen modules (bit i of `mask`: encoder, task module, decoder), through
// backward or backward_params, against `ref` (nothing frozen, after backward): the modules that
// train get ref's gradient bit for bit, the frozen ones zero, and backward's input gradient is
// ref's. Not inlined: one copy per network type, not one per combination.
template <class Net>
[[gnu::noinline]] void check_frozen_pass(const Net& net, const Net& ref, const Eigen::MatrixXd& x,
                                         const Eigen::MatrixXd& w, const Eigen::MatrixXd& dx_ref, int mask,
                                         bool params_only) {
  CAPTURE(mask, params_only);
  Net n = net;
  n.freeze_encoder((mask & 1) != 0);
  n.freeze_task_module((mask & 2) != 0);
  n.freeze_decoder((mask & 4) != 0);
  n.zero_grad();
  n.forward(x);
  if (params_only) {
    n.backward_params(w);
  } else {
    const Eigen::MatrixXd dx = n.backward(w);
    CHECK((dx.array() == dx_ref.array()).all());
  }
  const Index offsets[3] = {0, Net::task_module_offset, Net::decoder_offset};
  const Index sizes[3] = {Net::num_encoder_params, Net::num_task_module_params, Net::num_decoder_params};
  for (int m = 0; m < 3; ++m) {
    CAPTURE(m);
    const auto got = n.grads().segment(offsets[m], sizes[m]);
    if ((mask & (1 << m)) != 0) CHECK(got.isZero(0));
    else CHECK((got.array() == ref.grads().segment(offsets[m], sizes[m]).array()).all());
  }
}

template <class Net>
void check_frozen_passes(std::uint64_t seed) {
  Rng rng(seed);
  const Net net = random_net<Net>(seed + 100);
  const Eigen::MatrixXd x = random_matrix(rng, Net::in_dim, 300);  // across a chunk
  const Eigen::MatrixXd w = random_matrix(rng, Net::out_dim, 300);
  Net ref = net;
  ref.zero_grad();
  ref.forward(x);
  const Eigen::MatrixXd dx_ref = ref.backward(w);
  for (int mask = 0; mask < 8; ++mask)
    for (const bool params_only : {false, true}) check_frozen_pass(net, ref, x, w, dx_ref, mask, params_only);
}

TEST_CASE("UnnNet backward and backward_params with frozen modules: the training modules' gradients bit for bit",
          "[unn]") {
  check_frozen_passes<UnnD>(5);
  check_frozen_passes<UnnLatentOnlyD>(6);
}

TEST_CASE("UnnNet gradient through PPO's loss (Gaussian log-prob, clipped surrogate) matches finite differences",
          "[unn]") {
  using Critic = BasicMlp<double, Tanh, UnnD::in_dim, 8, 1>;
  Rng rng(5);
  UnnD actor = random_net<UnnD>(6);
  Critic critic(rng);
  const Index m = 8;
  const Eigen::MatrixXd obs = random_matrix(rng, UnnD::in_dim, m);
  const Vector<double, 3> log_std(-0.3, -0.6, -0.4);
  // Old log-probs near the current ones (ratios near 1, inside the clip range, so the loss is
  // smooth at this point), random actions and advantages.
  const Eigen::MatrixXd mu = actor.forward(obs);
  Eigen::MatrixXd actions = mu + random_matrix(rng, 3, m, 0.5);
  Eigen::Matrix<double, 1, Eigen::Dynamic> logp_old(m), adv(m), ret(m), value_old(m);
  for (Index i = 0; i < m; ++i) {
    logp_old[i] = gaussian_log_prob<double, 3>(actions.col(i), mu.col(i), log_std) + rng.uniform(-0.05, 0.05);
    adv[i] = rng.uniform(-1.0, 1.0);
    ret[i] = rng.uniform(-1.0, 1.0);
    value_old[i] = 0;
  }
  PPOConfig cfg;
  auto loss_of = [&](UnnD& a, Critic& c, Vector<double, 3>& lsg) {
    Eigen::Matrix<double, 3, Eigen::Dynamic> d_mean;
    Eigen::Matrix<double, 1, Eigen::Dynamic> d_value;
    const PpoLossTerms t =
        ppo_chunk_loss(a, log_std, lsg, c, obs, actions, logp_old, adv, ret, value_old, cfg, m, d_mean, d_value);
    return (t.policy_loss + cfg.vf_coef * t.value_loss) / double(m);
  };
  Vector<double, 3> lsg = Vector<double, 3>::Zero();
  actor.zero_grad();
  critic.zero_grad();
  loss_of(actor, critic, lsg);
  const Eigen::VectorXd g = actor.grads();
  CHECK(g.cwiseAbs().maxCoeff() > 0);
  UnnD probe = actor;
  Critic cprobe = critic;
  auto loss_p = [&](const Eigen::VectorXd& p) {
    probe.params() = p;
    Vector<double, 3> tmp = Vector<double, 3>::Zero();
    return loss_of(probe, cprobe, tmp);
  };
  const auto r = check_gradient(loss_p, Eigen::VectorXd(actor.params()), g);
  INFO("max rel " << r.max_rel_error << " at " << r.worst_index << " (analytic " << r.worst_analytic << ", numeric "
                  << r.worst_numeric << ")");
  CHECK(r.passed(1e-5));
}

TEST_CASE("UnnNet: batched and single-sample passes agree, and copies and moves keep their own buffers", "[unn]") {
  Rng rng(7);
  Unn3 net(rng, std::numbers::sqrt2_v<float>, 1.0f);
  Eigen::Matrix<float, 5, Eigen::Dynamic> x = Eigen::Matrix<float, 5, Eigen::Dynamic>::Random(5, 9);
  const Eigen::Matrix<float, 3, Eigen::Dynamic> y = net.forward(x);
  for (Index b = 0; b < x.cols(); ++b) {
    const Vector<float, 3> y1 = net.forward(Vector<float, 5>(x.col(b)));
    CHECK((y1 - y.col(b)).cwiseAbs().maxCoeff() < 1e-5f);
    const Vector<float, 32> z = net.encode(Vector<float, 3>(x.col(b).head<3>()));
    CHECK((z - net.latent().col(b)).cwiseAbs().maxCoeff() < 1e-5f);
  }
  Unn3 copy = net;
  copy.freeze_task_module(true);
  CHECK(copy.params() == net.params());
  CHECK(copy.forward(x) == y);
  copy.decoder_params().setZero();  // the copy's decoder views the copy's buffer only
  CHECK(copy.forward(x).cwiseAbs().maxCoeff() == 0.0f);
  CHECK(net.forward(x) == y);
  Unn3 moved = std::move(copy);
  CHECK(moved.task_module_frozen());
  CHECK(moved.forward(x).cwiseAbs().maxCoeff() == 0.0f);
  Unn3 assigned;
  assigned = net;
  CHECK(assigned.forward(x) == y);
  CHECK_FALSE(assigned.task_module_frozen());
  CHECK_THROWS_AS(net.backward(Eigen::Matrix<float, 3, Eigen::Dynamic>::Zero(3, 4)), std::invalid_argument);
}
