// UNN learning: a source UNN on 2-DoF Reach, aligned zero-shot transfer to 3-DoF Reach.
#include "unn_test_support.hpp"

namespace {
using namespace unn_test;
// The defaults but for 64-step rollouts, 4 epochs and no entropy bonus: the configuration the
// bounds below were measured at (the defaults' 256 steps x 6 epochs cost about 1.4 times as much
// per step).
PPOConfig measured_config() {
  PPOConfig cfg;
  cfg.n_steps = 64;
  cfg.epochs = 4;
  cfg.ent_coef = 0;
  return cfg;
}
// The source UNN of the learning tests, trained once (fixed seed and budget).
constexpr std::int64_t source_budget = 1'000'000;
const UnnTrainResult<GaussianPolicy<Unn2>>& trained_source() {
  static const UnnTrainResult<GaussianPolicy<Unn2>> r = [] {
    PPOConfig cfg = measured_config();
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
  // Bounds 0.05 below the values printed above (success over 200 episodes).
  CHECK(random_rate < 0.05);
  CHECK(stats.success_rate >= 0.90);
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
  PPOConfig pc = measured_config();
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
  // Bounds 0.05 below the lowest values printed above over the summation orders measured (success
  // over 200 episodes): this pipeline of three fits moves by up to 0.08 with the order of a sum.
  CHECK(before < 0.05);
  CHECK(zero_shot >= 0.62);
  CHECK(after >= 0.695);
}
