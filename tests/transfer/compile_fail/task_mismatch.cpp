// Must not compile: a Reach policy (task block of 2) transferred to a Push environment (task block of 8).
#include <armxfer/env/scripted.hpp>
#include <armxfer/transfer/analytic_mapping.hpp>
#include <armxfer/transfer/transferred.hpp>

using namespace armxfer;

static_assert(check_transferred_for<Transferred<ScriptedReach<PlanarArm<2>>, AnalyticMapping<PlanarArm<2>, PlanarArm<3>>>,
                                    Env<PlanarArm<3>, Task<Push>>>());

int main() {}
