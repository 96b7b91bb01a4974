// The UNN baseline: the composed network's gradients, freezing under PPO, a source UNN learning
// 2-DoF Reach, the transfer helpers and LS-UNN latent alignment.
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

namespace {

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

template <class Net>
Net random_net(std::uint64_t seed) {
  Rng rng(seed);
  Net net;
  net.init_orthogonal(rng, 1.0, 1.0);
  // Nonzero biases, so their gradients are exercised too.
  for (Index i = 0; i < net.params().size(); ++i)
    if (net.params()[i] == 0.0) net.params()[i] = rng.uniform(-0.2, 0.2);
  return net;
}

Eigen::MatrixXd random_matrix(Rng& rng, Index rows, Index cols, double scale = 1.0) {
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
PPOConfig tiny_ppo(int iterations) {
  PPOConfig cfg;
  cfg.num_envs = 16;
  cfg.n_steps = 32;
  cfg.minibatch_size = 128;
  cfg.total_timesteps = 16 * 32 * iterations;
  cfg.threads = 1;
  cfg.seed = 3;
  return cfg;
}

// The source UNN of the learning tests, trained once (fixed seed and budget).
constexpr std::int64_t source_budget = 1'000'000;
const UnnTrainResult<GaussianPolicy<Unn2>>& trained_source() {
  static const UnnTrainResult<GaussianPolicy<Unn2>> r = [] {
    PPOConfig cfg;  // defaults, but for the budget
    cfg.total_timesteps = source_budget;
    cfg.seed = 1;
    TrainOptions opt;
    opt.eval_every = source_budget;
    opt.eval_episodes = 200;
    opt.progress = false;
    return train_unn_source<Unn2>(Reach2{}, cfg, opt);
  }();
  return r;
}

}  // namespace

TEST_CASE("UnnNet gradients (parameters and inputs, with a latent term) match finite differences", "[unn]") {
  check_net_gradients<UnnD>(1, false);
  check_net_gradients<UnnLatentOnlyD>(2, false);
}

TEST_CASE("UnnNet with a frozen task module: zero gradient there, the others unchanged and correct", "[unn]") {
  check_net_gradients<UnnD>(3, true);
  check_net_gradients<UnnLatentOnlyD>(4, true);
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

TEST_CASE("UnnNet: batched and single-sample passes agree; copies and moves keep their own buffers", "[unn]") {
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

TEST_CASE("PPO with a frozen task module leaves it bit-identical and trains the encoder and decoder", "[unn]") {
  using Critic = BasicMlp<float, Tanh, Reach3::obs_dim, 16, 16, 1>;
  const PPOConfig cfg = tiny_ppo(3);
  for (const bool frozen : {true, false}) {
    auto policy = PPO<GaussianPolicy<Unn3>, Critic>::fresh_policy(cfg);
    policy.net.freeze_task_module(frozen);
    const Eigen::VectorXf before = policy.net.params();
    PPO<GaussianPolicy<Unn3>, Critic> ppo(cfg, policy);
    VecEnv<Reach3> env(cfg.num_envs);
    ppo.learn(env);
    const auto& net = ppo.policy().net;
    INFO("task module frozen: " << frozen);
    CHECK(net.task_module_frozen() == frozen);
    const bool task_same =
        (net.task_module_params().array() == before.segment(Unn3::task_module_offset, Unn3::num_task_module_params).array()).all();
    CHECK(task_same == frozen);
    CHECK_FALSE((net.encoder_params().array() == before.segment(0, Unn3::num_encoder_params).array()).all());
    CHECK_FALSE((net.decoder_params().array() == before.segment(Unn3::decoder_offset, Unn3::num_decoder_params).array()).all());
    CHECK(net.params().allFinite());
  }
  // Freezing the base modules instead: they stay, the task module moves.
  auto policy = PPO<GaussianPolicy<Unn3>, Critic>::fresh_policy(cfg);
  policy.net.freeze_encoder(true);
  policy.net.freeze_decoder(true);
  const Eigen::VectorXf before = policy.net.params();
  PPO<GaussianPolicy<Unn3>, Critic> ppo(cfg, policy);
  VecEnv<Reach3> env(cfg.num_envs);
  ppo.learn(env);
  const auto& net = ppo.policy().net;
  CHECK((net.encoder_params().array() == before.segment(0, Unn3::num_encoder_params).array()).all());
  CHECK((net.decoder_params().array() == before.segment(Unn3::decoder_offset, Unn3::num_decoder_params).array()).all());
  CHECK_FALSE((net.task_module_params().array() ==
               before.segment(Unn3::task_module_offset, Unn3::num_task_module_params).array()).all());
}

TEST_CASE("make_unn_target copies and freezes the task module; compose_unn combines modules", "[unn]") {
  Rng rng(8);
  GaussianPolicy<Unn2> src;
  src.net.init_orthogonal(rng, std::numbers::sqrt2_v<float>, 0.01f);
  Eigen::Matrix<float, 4, Eigen::Dynamic> data = Eigen::Matrix<float, 4, Eigen::Dynamic>::Random(4, 50);
  data.row(2) = data.row(2) * 0.3f + Eigen::Matrix<float, 1, Eigen::Dynamic>::Constant(50, 0.2f);
  src.normalizer.update(data);
  const auto dst = make_unn_target_policy<Unn3>(src, 42, -0.7);
  CHECK(dst.net.task_module_frozen());
  CHECK_FALSE(dst.net.encoder_frozen());
  CHECK(dst.net.task_module_params() == src.net.task_module_params());
  CHECK(dst.log_std.isApproxToConstant(-0.7f));
  CHECK(dst.normalize_input);
  CHECK(dst.normalizer.count() == src.normalizer.count());
  CHECK(dst.normalizer.mean().tail<2>() == src.normalizer.mean().tail<2>());
  CHECK(dst.normalizer.m2().tail<2>() == src.normalizer.m2().tail<2>());
  CHECK(dst.normalizer.mean().head<3>().isZero());
  CHECK(dst.normalizer.variance().head<3>().isApproxToConstant(1.0));
  // The fresh modules depend on the seed only.
  const auto again = make_unn_target_policy<Unn3>(src, 42);
  const auto other = make_unn_target_policy<Unn3>(src, 43);
  CHECK(again.net.params() == dst.net.params());
  CHECK_FALSE(other.net.encoder_params() == dst.net.encoder_params());
  CHECK_FALSE(other.net.decoder_params() == dst.net.decoder_params());
  CHECK(other.net.encoder_params().cwiseAbs().maxCoeff() > 0);

  // compose_unn: Reach bases of one net, the Push task module of another.
  Unn3 bases(rng);
  StandardUnn<3, Task<Push>::task_dim> push(rng);
  const auto mixed = compose_unn(bases, push);
  static_assert(std::is_same_v<std::remove_cvref_t<decltype(mixed)>, StandardUnn<3, Task<Push>::task_dim>>);
  CHECK(mixed.task_module_frozen());
  CHECK(mixed.encoder_params() == bases.encoder_params());
  CHECK(mixed.decoder_params() == bases.decoder_params());
  CHECK(mixed.task_module_params() == push.task_module_params());
  CHECK_FALSE(mixed.params() == push.params());
}

TEST_CASE("UnnAlignConfig is reflected and validated, naming the field", "[unn]") {
  UnnAlignConfig c;
  CHECK(to_text(c, "unn_align").find("unn_align.w_latent=1\n") != std::string::npos);
  CHECK(field_keys(c).size() == 9);
  set_field(c, "w_action", "0.5");
  CHECK(c.w_action == 0.5);
  UnnAlignConfig bad;
  bad.batch_size = 0;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("unn_align.batch_size"));
  bad = UnnAlignConfig{};
  bad.w_latent = 0;
  bad.w_action = 0;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("unn_align.w_latent"));
}

TEST_CASE("align_unn reduces the latent and action losses on held-out aligned pairs", "[unn]") {
  ScriptedReach<Arm2> p2;
  ScriptedReach<Arm3> p3;
  const AlignedDataset<2, 3> d = record_aligned(p2, p3, Reach2{}, Reach3{}, 100, 5);
  const IndexPairs pairs = align_by_time(d);
  Rng rng(9);
  GaussianPolicy<Unn2> src;  // an untrained source: its encoder is still a fixed nonlinear map
  src.net.init_orthogonal(rng, std::numbers::sqrt2_v<float>, 0.01f);
  src.normalize_input = false;
  auto dst = make_unn_target_policy<Unn3>(src, 4);
  const Eigen::VectorXf task_before = dst.net.task_module_params();
  dst.net.freeze_task_module(false);  // align_unn freezes it while it runs and restores the flag
  UnnAlignConfig cfg;
  cfg.epochs = 150;
  cfg.learning_rate = 2e-3;
  cfg.seed = 1;
  const UnnAlignReport rep = align_unn(dst, src, d, pairs, cfg);
  std::printf("align_unn (%lld train / %lld validation pairs, %lld steps, %.1f s): validation latent %.4f -> %.4f, "
              "action %.4f -> %.4f, total %.4f -> %.4f\n",
              (long long)rep.train_pairs, (long long)rep.validation_pairs, (long long)rep.steps, rep.seconds,
              rep.initial_validation.latent, rep.validation.latent, rep.initial_validation.action,
              rep.validation.action, rep.initial_validation.total, rep.validation.total);
  CHECK(rep.validation_pairs > 0);
  CHECK(rep.validation.latent_pairs > 0);
  CHECK(rep.validation.action_pairs > 0);
  // Measured (seed 1, 357 held-out pairs): latent 2.02 -> 0.29, action 1.88 -> 1.12 (the scripted
  // controller's near bang-bang increments are hard to regress), total 3.90 -> 1.41.
  CHECK(rep.validation.latent < 0.3 * rep.initial_validation.latent);
  CHECK(rep.validation.action < 0.8 * rep.initial_validation.action);
  CHECK(rep.validation.total < 0.5 * rep.initial_validation.total);
  CHECK(rep.train.total < rep.initial_train.total);
  CHECK(rep.loss_history.back() < rep.loss_history.front());
  CHECK((dst.net.task_module_params().array() == task_before.array()).all());
  CHECK_FALSE(dst.net.task_module_frozen());
  // measure_unn_alignment on all pairs: the masks leave out the pairs where only one arm has
  // finished (latent term) and the target arm's finished samples (action term).
  const auto all = measure_unn_alignment(dst, src, d, pairs);
  CHECK(all.pairs == Index(pairs.size()));
  CHECK(all.latent_pairs < all.pairs);
  CHECK(all.action_pairs < all.pairs);
  CHECK(all.total > 0);
  CHECK(all.total < rep.initial_train.total);
  // Inputs are checked.
  CHECK_THROWS_AS(align_unn(dst, src, d, IndexPairs{}, cfg), std::invalid_argument);
  CHECK_THROWS_AS(align_unn(dst, src, d, IndexPairs{{0, d.size()}}, cfg), std::invalid_argument);
}

TEST_CASE("A source UNN trained by PPO learns 2-DoF Reach (fixed seed and budget)", "[unn][learning]") {
  const auto& src = trained_source();
  const auto untrained = PPO<GaussianPolicy<Unn2>>::fresh_policy(PPOConfig{});
  const double random_rate = evaluate(untrained, Reach2{}, 200, 12345).success_rate;
  const auto stats = evaluate(src.policy, Reach2{}, 200, 12345);
  std::printf("source UNN, 2-DoF Reach, %lld steps: success %.3f (untrained %.3f), final distance %.3f\n",
              (long long)src.total_steps, stats.success_rate, random_rate, stats.mean_final_distance);
  CHECK(src.total_steps == source_budget - source_budget % (64 * 64));
  REQUIRE(src.curve.size() >= 2);
  CHECK(src.curve.back().eval.success_rate == stats.success_rate);
  // Measured (Release, seed 1, 1M steps): 0.885 (0.97 at 2M); the untrained policy: 0.005.
  CHECK(random_rate < 0.1);
  CHECK(stats.success_rate >= 0.6);
}

TEST_CASE("UNN transfer 2 -> 3 DoF Reach: aligned zero-shot and PPO with the task module frozen", "[unn][learning]") {
  const auto& src = trained_source();
  ScriptedReach<Arm3> p3;
  auto p2 = src.policy;
  // The source UNN and the 3-DoF scripted controller on the same 500 episodes.
  const AlignedDataset<2, 3> d = record_aligned(p2, p3, Reach2{}, Reach3{}, 500, 21);
  auto dst = make_unn_target_policy<Unn3>(src.policy, 7);
  const double before = evaluate(dst, Reach3{}, 200, 12345).success_rate;
  const UnnAlignReport rep = align_unn(dst, src.policy, d, align_by_time(d), UnnAlignConfig{});
  const double zero_shot = evaluate(dst, Reach3{}, 200, 12345).success_rate;
  // A short PPO run on the target with the task module frozen.
  PPOConfig pc;
  pc.total_timesteps = 200'000;
  pc.seed = 2;
  TrainOptions opt;
  opt.eval_every = pc.total_timesteps;
  opt.eval_episodes = 200;
  opt.progress = false;
  const auto tuned = train_unn_target(Reach3{}, dst, pc, opt);
  const double after = tuned.curve.back().eval.success_rate;
  std::printf("UNN 2 -> 3 Reach: unaligned %.3f, aligned zero-shot %.3f (validation total %.4f -> %.4f, %.1f s), "
              "after %lld PPO steps %.3f\n",
              before, zero_shot, rep.initial_validation.total, rep.validation.total, rep.seconds,
              (long long)tuned.total_steps, after);
  CHECK(tuned.policy.net.task_module_frozen());
  CHECK(tuned.policy.net.task_module_params() == src.policy.net.task_module_params());
  CHECK(rep.validation.total < rep.initial_validation.total);
  // Measured (Release): unaligned 0.005, aligned zero-shot 0.745.
  CHECK(zero_shot > before + 0.3);
  CHECK(zero_shot >= 0.5);
}
