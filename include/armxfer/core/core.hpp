#pragma once
/// @file
/// @brief The core layer: types, random streams, errors, math, concepts.
#include <armxfer/core/concepts.hpp>
#include <armxfer/core/error.hpp>
#include <armxfer/core/math.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>
