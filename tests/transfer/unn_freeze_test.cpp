// UNN freezing under PPO, make_unn_target / compose_unn, UnnAlignConfig.
#include "unn_test_support.hpp"

using namespace unn_test;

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

TEST_CASE("make_unn_target copies and freezes the task module, and compose_unn combines modules", "[unn]") {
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
