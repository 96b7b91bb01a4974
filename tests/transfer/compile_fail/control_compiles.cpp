// Must compile (control for the compile-failure tests: same flags and include paths).
#include <armxfer/env/scripted.hpp>
#include <armxfer/transfer/transfer.hpp>

using namespace armxfer;

static_assert(check_transferred_for<Transferred<ScriptedPush<PlanarArm<2>>, Mapping<PlanarArm<2>, PlanarArm<4>>>,
                                    Env<PlanarArm<4>, Task<Push>>>());

int main() {
  auto t = make_transferred<Env<PlanarArm<3>, Task<Reach>>>(ScriptedReach<PlanarArm<2>>{},
                                                             AnalyticMapping<PlanarArm<2>, PlanarArm<3>>{});
  static_cast<void>(t);
}
