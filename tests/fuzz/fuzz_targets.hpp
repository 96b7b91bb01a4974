#pragma once
// The types the fuzz targets load: small instantiations of the library's templates (the parsing
// code is the same for every size), shared with make_seeds.cpp.
#include <armxfer/env/env.hpp>
#include <armxfer/env/push.hpp>
#include <armxfer/env/reach.hpp>
#include <armxfer/kinematics/planar_arm.hpp>
#include <armxfer/nn/mlp.hpp>
#include <armxfer/rl/gaussian_policy.hpp>
#include <armxfer/rl/ppo.hpp>
#include <armxfer/transfer/mapping.hpp>

namespace armxfer::fuzz {

using CheckpointEnv = Env<PlanarArm<2>, Task<Reach>>;
using CheckpointPolicy = GaussianPolicy<Mlp<CheckpointEnv::obs_dim, 8, CheckpointEnv::act_dim>>;
using CheckpointCritic = BasicMlp<float, Tanh, CheckpointEnv::obs_dim, 8, 1>;
using FuzzMapping = Mapping<PlanarArm<2>, PlanarArm<3>, 8>;

}  // namespace armxfer::fuzz
