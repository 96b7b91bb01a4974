#pragma once
/// @file
/// @brief Umbrella header: includes every layer of armxfer.
///
/// Include this for everything, or the individual headers (`<armxfer/env/vec_env.hpp>`, ...) to
/// keep compile times down. A program that links `armxfer::instances` (which defines
/// `ARMXFER_INSTANCES`) gets the library's compiled instantiations through this header: see
/// `<armxfer/instances.txx>`.
#include <armxfer/core/core.hpp>
#include <armxfer/core/parallel.hpp>
#include <armxfer/core/reflect.hpp>
#include <armxfer/kinematics/kinematics.hpp>
#include <armxfer/env/env.hpp>
#include <armxfer/env/render.hpp>
#include <armxfer/env/scripted.hpp>
#include <armxfer/env/vec_env.hpp>
#include <armxfer/eval/eval.hpp>
#include <armxfer/io/io.hpp>
#include <armxfer/nn/nn.hpp>
#include <armxfer/rl/checkpoint.hpp>
#include <armxfer/rl/evaluate.hpp>
#include <armxfer/rl/train.hpp>
#include <armxfer/transfer/transfer.hpp>
#ifdef ARMXFER_INSTANCES
#include <armxfer/instances.txx>
#endif
