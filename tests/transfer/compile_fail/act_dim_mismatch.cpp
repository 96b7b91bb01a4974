// Must not compile: a policy for a 3-joint arm (act_dim 3) through a mapping whose source arm has 2 joints.
#include <armxfer/env/scripted.hpp>
#include <armxfer/transfer/analytic_mapping.hpp>
#include <armxfer/transfer/transferred.hpp>

using namespace armxfer;

int main() {
  Transferred<ScriptedReach<PlanarArm<3>>, AnalyticMapping<PlanarArm<2>, PlanarArm<4>>> t(
      ScriptedReach<PlanarArm<3>>{}, AnalyticMapping<PlanarArm<2>, PlanarArm<4>>{});
  static_cast<void>(t);
}
