// LS-UNN latent alignment (align_unn) on recorded aligned pairs.
#include "unn_test_support.hpp"

using namespace unn_test;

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
  // Ratios within 25% of the printed ones: latent 0.144, action 0.594 (the scripted controller's
  // near bang-bang increments are hard to regress), total 0.361.
  CHECK(rep.validation.latent < 1.25 * 0.144 * rep.initial_validation.latent);
  CHECK(rep.validation.action < 1.25 * 0.594 * rep.initial_validation.action);
  CHECK(rep.validation.total < 1.25 * 0.361 * rep.initial_validation.total);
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
