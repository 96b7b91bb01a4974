// TransferChainNet (fine-tuning a transferred policy): gradients against finite differences,
// forward equal to Transferred::act, freezing, and PPO running on it unchanged.
#include <armxfer/core/random.hpp>
#include <armxfer/env/env.hpp>
#include <armxfer/env/vec_env.hpp>
#include <armxfer/nn/gradient_check.hpp>
#include <armxfer/nn/mlp.hpp>
#include <armxfer/rl/ppo.hpp>
#include <armxfer/transfer/analytic_mapping.hpp>
#include <armxfer/transfer/finetune.hpp>
#include <armxfer/transfer/mapping.hpp>
#include <armxfer/transfer/transferred.hpp>

#include <catch2/catch.hpp>

using namespace armxfer;

namespace {

using Arm2d = PlanarArm<2, double>;
using Arm3d = PlanarArm<3, double>;
using NetD = BasicMlp<double, Tanh, 4, 8, 2>;  // 2-DoF Reach: 2 joints + 2 task entries
using PolicyD = GaussianPolicy<NetD>;

PolicyD source_policy(std::uint64_t seed) {
  PolicyD p;
  Rng rng(seed);
  p.net.init_orthogonal(rng, 1.0, 0.5);
  Eigen::Matrix<double, 4, Eigen::Dynamic> data(4, 50);
  for (Index c = 0; c < 50; ++c)
    for (int i = 0; i < 4; ++i) data(i, c) = rng.uniform(-0.8, 0.8) + 0.1 * i;
  p.normalizer.update(data);
  p.log_std << -1.0, -1.4;
  return p;
}

Eigen::MatrixXd random_obs(Rng& rng, int rows, Index B, double joint_range) {
  Eigen::MatrixXd x(rows, B);
  for (Index c = 0; c < B; ++c)
    for (int i = 0; i < rows; ++i) x(i, c) = rng.uniform(-joint_range, joint_range);
  return x;
}

// sum(W .* chain(X)) and its gradient by backward, against finite differences in the parameters.
template <class Chain>
GradientCheckResult check_chain(Chain chain, const Eigen::MatrixXd& X, const Eigen::MatrixXd& W,
                                GradientCheckOptions opt = {}) {
  chain.zero_grad();
  chain.forward(X);
  chain.backward(W);
  const Eigen::VectorXd g = chain.grads();
  const Eigen::VectorXd p0 = chain.params();
  Chain probe = chain;
  auto loss = [&](const Eigen::VectorXd& p) {
    probe.params() = p;
    return probe.forward(X).cwiseProduct(W).sum();
  };
  return check_gradient(loss, p0, g, opt);
}

}  // namespace

TEST_CASE("TransferChainNet gradient through a learned mapping matches finite differences",
          "[transfer][finetune][gradient]") {
  using MapD = Mapping<Arm2d, Arm3d, 8>;
  for (bool conditioned : {true, false}) {
    MappingConfig cfg;
    cfg.seed = 5;
    cfg.conditioned_action = conditioned;
    MapD map(Arm2d::uniform(), Arm3d::uniform(), cfg);
    using Chain = TransferChainNet<NetD, MapD>;
    static_assert(Chain::learned && Chain::in_dim == 5 && Chain::out_dim == 3);
    static_assert(DifferentiableNet<Chain>);
    const Chain chain(source_policy(1), map);
    CHECK(chain.params().size() == NetD::num_params + MapD::JointNet::num_params + MapD::ActionNet::num_params);
    Rng rng(2);
    const Eigen::MatrixXd X = random_obs(rng, 5, 7, 0.5);
    const Eigen::MatrixXd W = random_obs(rng, 3, 7, 1.0);
    const auto r = check_chain(chain, X, W);
    INFO("conditioned " << conditioned << ": worst entry " << r.worst_index << " analytic " << r.worst_analytic
                        << " numeric " << r.worst_numeric << " rel " << r.max_rel_error);
    CHECK(r.passed(1e-5));
  }
}

TEST_CASE("TransferChainNet gradient through a learned mapping with refine_action matches finite differences",
          "[transfer][finetune][gradient]") {
  // The refinement E a0 + F mu is differentiated with E and F held at the refined T_s output, as
  // the T_s refinement is: exact for the source policy's and T_a's parameters, which are what is
  // checked here (T_s's block moves E and F too).
  using MapD = Mapping<Arm2d, Arm3d, 8>;
  MappingConfig cfg;
  cfg.seed = 5;
  cfg.refine_action = true;
  using Chain = TransferChainNet<NetD, MapD>;
  Chain chain(source_policy(1), MapD(Arm2d::uniform(), Arm3d::uniform(), cfg));
  Rng rng(2);
  const Eigen::MatrixXd X = random_obs(rng, 5, 7, 0.5);  // joints within +-pi/2: no joint at a limit
  const Eigen::MatrixXd W = random_obs(rng, 3, 7, 1.0);
  chain.zero_grad();
  const Eigen::MatrixXd out = chain.forward(X);
  chain.backward(W);
  const Index np = NetD::num_params, nts = MapD::JointNet::num_params, nta = MapD::ActionNet::num_params;
  const Eigen::VectorXd g = chain.grads();
  const Eigen::VectorXd p0 = chain.params();
  Eigen::VectorXd sub(np + nta), g_sub(np + nta);
  sub << p0.head(np), p0.tail(nta);
  g_sub << g.head(np), g.tail(nta);
  Chain probe = chain;
  auto loss = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd full = p0;
    full.head(np) = p.head(np);
    full.tail(nta) = p.tail(nta);
    probe.params() = full;
    return probe.forward(X).cwiseProduct(W).sum();
  };
  const auto r = check_gradient(loss, sub, g_sub);
  INFO("worst entry " << r.worst_index << " analytic " << r.worst_analytic << " numeric " << r.worst_numeric << " rel "
                      << r.max_rel_error);
  CHECK(r.passed(1e-5));
  CHECK(g.segment(np, nts).norm() > 0);  // T_s still gets its (partial) gradient
  // The refinement is on: the chain's output is not the plain network's.
  MapD plain_map = chain.mapping();
  plain_map.set_refine_action(false);
  Chain plain(source_policy(1), plain_map);
  CHECK((plain.forward(X) - out).norm() > 1e-3);
}

TEST_CASE("A frozen block's gradient is skipped, the others' are unchanged bit for bit", "[transfer][finetune]") {
  using MapD = Mapping<Arm2d, Arm3d, 8>;
  MappingConfig cfg;
  cfg.seed = 6;
  cfg.conditioned_action = true;
  using Chain = TransferChainNet<NetD, MapD>;
  const Chain chain(source_policy(2), MapD(Arm2d::uniform(), Arm3d::uniform(), cfg));
  Rng rng(9);
  const Eigen::MatrixXd X = random_obs(rng, 5, 300, 0.7);
  const Eigen::MatrixXd W = random_obs(rng, 3, 300, 1.0);
  auto grads_with = [&](bool freeze_policy, bool freeze_mapping) {
    Chain c = chain;
    c.freeze_policy(freeze_policy);
    c.freeze_mapping(freeze_mapping);
    c.zero_grad();
    c.forward(X);
    c.backward(W);
    return Eigen::VectorXd(c.grads());
  };
  const Index np = NetD::num_params;
  const Eigen::VectorXd all = grads_with(false, false);
  REQUIRE(all.head(np).norm() > 0);
  REQUIRE(all.tail(all.size() - np).norm() > 0);
  const Eigen::VectorXd policy_only = grads_with(false, true);
  CHECK((policy_only.head(np).array() == all.head(np).array()).all());
  CHECK(policy_only.tail(all.size() - np).isZero(0));
  const Eigen::VectorXd mapping_only = grads_with(true, false);
  CHECK(mapping_only.head(np).isZero(0));
  CHECK((mapping_only.tail(all.size() - np).array() == all.tail(all.size() - np).array()).all());
  CHECK(grads_with(true, true).isZero(0));
}

TEST_CASE("TransferChainNet gradient through fixed mappings matches finite differences",
          "[transfer][finetune][gradient]") {
  Rng rng(4);
  const Eigen::MatrixXd X = random_obs(rng, 5, 6, 0.6);
  const Eigen::MatrixXd W = random_obs(rng, 3, 6, 1.0);
  {
    using Chain = TransferChainNet<NetD, NaiveMapping<Arm2d, Arm3d>>;
    static_assert(!Chain::learned && Chain::num_params == NetD::num_params);
    const auto r = check_chain(Chain(source_policy(3), {}), X, W);
    INFO("naive: rel " << r.max_rel_error);
    CHECK(r.passed(1e-5));
  }
  {
    // Through T_a's exact Jacobian (AnalyticMapping::map_action's optional output).
    using Chain = TransferChainNet<NetD, AnalyticMapping<Arm2d, Arm3d>>;
    const auto r = check_chain(Chain(source_policy(3), AnalyticMapping<Arm2d, Arm3d>()), X, W);
    INFO("analytic: rel " << r.max_rel_error << " worst " << r.worst_analytic << " vs " << r.worst_numeric);
    CHECK(r.passed(1e-5));
  }
}

TEST_CASE("TransferChainNet computes what Transferred::act computes (batched and single)", "[transfer][finetune]") {
  using E3 = Env<PlanarArm<3>, Task<Push>>;
  using Net = Mlp<2 + Task<Push>::task_dim, 16, 16, 2>;
  GaussianPolicy<Net> policy;
  Rng rng(7);
  policy.net.init_orthogonal(rng, 1.0f, 1.0f);
  Eigen::MatrixXf data = random_obs(rng, Net::in_dim, 64, 1.0).cast<float>();
  policy.normalizer.update(data);
  MappingConfig cfg;
  cfg.seed = 9;
  cfg.refine_iterations = 2;
  const Mapping<PlanarArm<2>, PlanarArm<3>> learned(PlanarArm<2>::uniform(), PlanarArm<3>::uniform(), cfg);
  const Eigen::MatrixXf X = random_obs(rng, E3::obs_dim, 20, 0.9).cast<float>();
  auto compare = [&](const auto& map) {
    auto ft = make_finetune_policy(policy, map);
    const Transferred<GaussianPolicy<Net>, std::decay_t<decltype(map)>> zero_shot(policy, map);
    const auto& batch = ft.net.forward(X);
    double worst = 0;
    for (Index c = 0; c < X.cols(); ++c) {
      const E3::Observation o = X.col(c);
      const auto a = zero_shot.act(o);
      worst = std::max(worst, double((ft.act(o) - a).cwiseAbs().maxCoeff()));
      worst = std::max(worst, double((batch.col(c) - a).cwiseAbs().maxCoeff()));
    }
    return worst;
  };
  CHECK(compare(learned) < 1e-5);
  Mapping<PlanarArm<2>, PlanarArm<3>> refined = learned;
  refined.set_refine_action(true);
  CHECK(compare(refined) < 1e-5);
  CHECK(compare(AnalyticMapping<PlanarArm<2>, PlanarArm<3>>()) < 1e-5);
  CHECK(compare(NaiveMapping<PlanarArm<2>, PlanarArm<3>>()) < 1e-6);
  auto ft = make_finetune_policy(policy, learned);
  CHECK(ft.log_std[0] == Approx(policy.log_std.mean()));
  CHECK_FALSE(ft.normalize_input);
}

TEST_CASE("PPO fine-tunes the chain unchanged, and a frozen source policy or mapping stays bit-identical", "[transfer][finetune]") {
  using E3 = Env<PlanarArm<3>, Task<Reach>>;
  using Net = Mlp<4, 16, 16, 2>;
  using Critic = BasicMlp<float, Tanh, E3::obs_dim, 16, 16, 1>;
  GaussianPolicy<Net> policy;
  Rng rng(11);
  policy.net.init_orthogonal(rng, 1.0f, 1.0f);
  MappingConfig mc;
  mc.seed = 2;
  const Mapping<PlanarArm<2>, PlanarArm<3>, 16> map(PlanarArm<2>::uniform(), PlanarArm<3>::uniform(), mc);
  PPOConfig cfg;
  cfg.num_envs = 16;
  cfg.n_steps = 32;
  cfg.minibatch_size = 128;
  cfg.total_timesteps = 16 * 32 * 3;
  cfg.threads = 1;
  // (freeze source, freeze mapping): each frozen block stays bit-identical, each free one moves.
  for (auto [freeze_source, freeze_mapping] : {std::pair{true, false}, {false, false}, {false, true}}) {
    auto ft = make_finetune_policy(policy, map, freeze_source, freeze_mapping);
    using P = decltype(ft);
    const auto before = ft.net.params();
    PPO<P, Critic> ppo(cfg, ft);
    VecEnv<E3> env(cfg.num_envs);
    ppo.learn(env);
    const auto& after = ppo.policy().net.params();
    const Index np = Net::num_params;
    INFO("freeze source " << freeze_source << ", freeze mapping " << freeze_mapping);
    CHECK((after.head(np).array() == before.head(np).array()).all() == freeze_source);
    CHECK((after.tail(after.size() - np).array() == before.tail(before.size() - np).array()).all() == freeze_mapping);
    CHECK(after.allFinite());
  }
}
