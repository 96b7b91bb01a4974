#pragma once
/// @file
/// @brief The kinematics layer.
#include <armxfer/kinematics/planar_arm.hpp>
