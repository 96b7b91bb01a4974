// Must compile (control for the UNN compile-failure tests): well-formed UNNs, their transfer
// helpers and their use as PPO policies, with the same flags and include paths.
#include <armxfer/transfer/transfer.hpp>
#include <armxfer/transfer/unn_train.hpp>

using namespace armxfer;

static_assert(DifferentiableNet<StandardUnn<2, 2>>);
static_assert(PolicyFor<GaussianPolicy<StandardUnn<3, 8>>, Env<PlanarArm<3>, Task<Push>>>);
// A decoder that reads the task module's output only (no joints).
static_assert(!UnnNet<BasicMlp<float, Tanh, 2, 8, 4>, BasicMlp<float, Tanh, 6, 8, 4>, BasicMlp<float, Tanh, 4, 8, 2>, 2,
                      2>::decoder_sees_joints);

int main() {
  GaussianPolicy<StandardUnn<2, 2>> src;
  auto dst = make_unn_target_policy<StandardUnn<3, 2>>(src, 1);
  PPO<GaussianPolicy<StandardUnn<3, 2>>> ppo(PPOConfig{}, dst);
  static_cast<void>(ppo);
}
