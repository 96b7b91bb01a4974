// The learned mapping's loss gradient against central finite differences, in double precision.
#include <armxfer/core/random.hpp>
#include <armxfer/nn/gradient_check.hpp>
#include <armxfer/transfer/mapping.hpp>

#include <catch2/catch.hpp>
#include <cstdio>

using namespace armxfer;

namespace {

using Arm2d = PlanarArm<2, double>;
using Arm3d = PlanarArm<3, double>;
using MapD = Mapping<Arm2d, Arm3d, 8>;

MapD::Batch random_batch(Rng& rng, Index B) {
  MapD::Batch b;
  b.resize(B);
  for (Index c = 0; c < B; ++c) {
    for (int i = 0; i < 2; ++i) b.src_joints(i, c) = rng.uniform(-0.3, 0.3);
    for (int i = 0; i < 3; ++i) b.dst_joints(i, c) = rng.uniform(-0.3, 0.3);
    for (int i = 0; i < 2; ++i) b.src_actions(i, c) = rng.uniform(-0.5, 0.5);
    for (int i = 0; i < 3; ++i) b.dst_actions(i, c) = rng.uniform(-0.5, 0.5);
    b.action_mask[c] = c % 3 == 2 ? 0.0 : 1.0;  // some pairs with a frozen arm
  }
  return b;
}

GradientCheckResult check(const MappingConfig& cfg, std::uint64_t seed, bool with_samples = false) {
  Rng rng(seed);
  MapD map(Arm2d::uniform(), Arm3d({0.5, 0.3, 0.2}), cfg);
  MapD::Batch batch = random_batch(rng, 6);
  if (with_samples) batch.pair_mask << 1, 0, 1, 1, 0, 0;  // three columns for the kinematic terms only
  map.loss_and_gradient(batch);
  const Eigen::VectorXd g = map.gradient();
  const Eigen::VectorXd p0 = map.parameters();
  MapD probe = map;
  auto loss = [&](const Eigen::VectorXd& p) {
    probe.set_parameters(p);
    return probe.loss(batch);
  };
  return check_gradient(loss, p0, g);
}

}  // namespace

TEST_CASE("Mapping loss gradient matches finite differences (all terms, conditioned and not)",
          "[transfer][mapping][gradient]") {
  MappingConfig all;
  all.w_pair = 1.0;
  all.w_cycle = 0.7;
  all.w_kinematic = 0.4;
  all.seed = 3;
  const auto r1 = check(all, 1);
  MappingConfig unconditioned = all;
  unconditioned.conditioned_action = false;
  const auto r2 = check(unconditioned, 2);
  MappingConfig kinematic_only = all;
  kinematic_only.w_pair = 0;
  kinematic_only.w_cycle = 0;
  const auto r3 = check(kinematic_only, 3);
  MappingConfig cycle_only = all;
  cycle_only.w_pair = 0;
  cycle_only.w_kinematic = 0;
  const auto r4 = check(cycle_only, 4);
  const auto r5 = check(all, 5, true);
  std::printf("Mapping gradient check (%ld parameters): max rel error %.2e / %.2e / %.2e / %.2e / %.2e (with samples)\n",
              long(MapD::num_params), r1.max_rel_error, r2.max_rel_error, r3.max_rel_error, r4.max_rel_error,
              r5.max_rel_error);
  INFO("worst entry " << r1.worst_index << ": analytic " << r1.worst_analytic << ", numeric " << r1.worst_numeric);
  CHECK(r1.passed(1e-5));
  CHECK(r2.passed(1e-5));
  CHECK(r3.passed(1e-5));
  CHECK(r4.passed(1e-5));
  CHECK(r5.passed(1e-5));
}

TEST_CASE("Mapping loss: columns with pair_mask 0 carry only the kinematic terms, and pair terms are means over pairs",
          "[transfer][mapping][gradient]") {
  MappingConfig cfg;
  cfg.w_cycle = 0.7;
  MapD map(Arm2d::uniform(), Arm3d({0.5, 0.3, 0.2}), cfg);  // w_kinematic = 0: pair and cycle terms only
  Rng rng(9);
  const MapD::Batch pairs = random_batch(rng, 6);
  const MapD::Batch extra = random_batch(rng, 4);
  MapD::Batch both;
  both.resize(10);
  both.src_joints << pairs.src_joints, extra.src_joints;
  both.dst_joints << pairs.dst_joints, extra.dst_joints;
  both.src_actions << pairs.src_actions, extra.src_actions;
  both.dst_actions << pairs.dst_actions, extra.dst_actions;
  both.action_mask << pairs.action_mask, extra.action_mask;
  both.pair_mask.tail(4).setZero();
  const double l_pairs = map.loss(pairs);
  CHECK(l_pairs > 0);
  CHECK(map.loss(both) == Approx(l_pairs).epsilon(1e-12));  // the 4 sample columns add nothing, and do not dilute
  both.pair_mask.setOnes();
  CHECK(map.loss(both) != Approx(l_pairs).epsilon(1e-6));  // as pairs they would count
  // With the kinematic terms on, the sample columns count (a mean over all 10 columns).
  cfg.w_kinematic = 0.5;
  MapD kin(Arm2d::uniform(), Arm3d({0.5, 0.3, 0.2}), cfg);
  both.pair_mask.tail(4).setZero();
  const double l_both = kin.loss(both);
  both.dst_joints.rightCols(4).setConstant(0.9);
  CHECK(kin.loss(both) != Approx(l_both).epsilon(1e-6));
  MapD::Batch bad = pairs;
  bad.pair_mask.resize(5);
  CHECK_THROWS_WITH(map.loss(bad), Catch::Contains("mask sizes"));
}

TEST_CASE("Mapping action terms ignore pairs with a frozen arm (mask 0)", "[transfer][mapping][gradient]") {
  MappingConfig cfg;
  cfg.w_cycle = 0;
  cfg.w_kinematic = 0.5;
  MapD map(Arm2d::uniform(), Arm3d::uniform(), cfg);
  Rng rng(8);
  const MapD::Batch b = random_batch(rng, 6);
  MapD::Batch changed = b;
  for (Index c = 0; c < 6; ++c)
    if (b.action_mask[c] == 0) {
      changed.dst_actions.col(c).setConstant(0.9);
      changed.src_actions.col(c).setConstant(-0.9);
    }
  CHECK(map.loss(changed) == Approx(map.loss(b)).epsilon(1e-12));
  CHECK(MapD::num_params == map.parameters().size());
  CHECK_THROWS_WITH(map.set_parameters(Eigen::VectorXd::Zero(3)), Catch::Contains("set_parameters"));
}
