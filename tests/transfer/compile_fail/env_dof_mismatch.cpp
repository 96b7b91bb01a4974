// Must not compile: a mapping <PlanarArm<2>, PlanarArm<4>> used with a 3-joint environment.
#include <armxfer/env/scripted.hpp>
#include <armxfer/transfer/analytic_mapping.hpp>
#include <armxfer/transfer/transferred.hpp>

using namespace armxfer;

int main() {
  auto t = make_transferred<Env<PlanarArm<3>, Task<Reach>>>(ScriptedReach<PlanarArm<2>>{},
                                                             AnalyticMapping<PlanarArm<2>, PlanarArm<4>>{});
  static_cast<void>(t);
}
