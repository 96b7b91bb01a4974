// The umbrella header compiles on its own and exposes the public names other code relies on.
#include <armxfer/armxfer.hpp>

#include <catch2/catch.hpp>

TEST_CASE("the umbrella header exposes the public names", "[core]") {
  using namespace armxfer;
  static_assert(PlanarArm<2>::dof == 2);
  static_assert(Environment<Env<PlanarArm<3>, Task<Push>>>);
  static_assert(PolicyFor<GaussianPolicy<Mlp<5, 8, 3>>, Env<PlanarArm<3>, Task<Reach>>>);
  static_assert(!PolicyFor<GaussianPolicy<Mlp<4, 8, 2>>, Env<PlanarArm<3>, Task<Reach>>>);
  static_assert(std::is_same_v<PPO<GaussianPolicy<Mlp<4, 8, 2>>>::Config, PPOConfig>);
  static_assert(PolicyFor<Transferred<GaussianPolicy<Mlp<10, 8, 2>>, Mapping<PlanarArm<2>, PlanarArm<3>>>,
                          Env<PlanarArm<3>, Task<Push>>>);
  static_assert(PolicyFor<Transferred<GaussianPolicy<Mlp<10, 8, 2>>, AnalyticMapping<PlanarArm<2>, PlanarArm<3>>>,
                          Env<PlanarArm<3>, Task<Push>>>);
  static_assert(DifferentiableNet<TransferChainNet<Mlp<10, 8, 2>, NaiveMapping<PlanarArm<2>, PlanarArm<3>>>>);
  CHECK(bootstrap_ci(std::vector<double>{1.0, 2.0, 3.0}).n == 3);
  VecEnv<Env<PlanarArm<2>, Task<Reach>>> v(3);
  CHECK(v.reset(0).cols() == 3);
}
