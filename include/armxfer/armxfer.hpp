#pragma once
/// @file
/// @brief Umbrella header: includes every layer of armxfer.
///
/// Include this for everything, or the individual headers (`<armxfer/core/random.hpp>`, ...) to
/// keep compile times down. Each layer with a folder umbrella header (`<layer>/<layer>.hpp`) is
/// included through it; core, which has none, header by header.
#include <armxfer/core/concepts.hpp>
#include <armxfer/core/error.hpp>
#include <armxfer/core/math.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/core/reflect.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/kinematics/kinematics.hpp>
