// Must not compile: a learned Mapping<PlanarArm<2>, PlanarArm<4>> used with a 3-joint Push environment.
#include <armxfer/env/scripted.hpp>
#include <armxfer/transfer/mapping.hpp>
#include <armxfer/transfer/transferred.hpp>

using namespace armxfer;

static_assert(check_transferred_for<Transferred<ScriptedPush<PlanarArm<2>>, Mapping<PlanarArm<2>, PlanarArm<4>>>,
                                    Env<PlanarArm<3>, Task<Push>>>());

int main() {}
