#pragma once
/// @file
/// @brief The kinematics layer: `PlanarArm<N, Scalar>` and the formulas every higher layer uses
/// (forward kinematics and its derivatives, angle wrapping, the damped pseudo-inverse, joint
/// locking at the limits, the null-space box fit).
#include <armxfer/kinematics/angles.hpp>
#include <armxfer/kinematics/box_fit.hpp>
#include <armxfer/kinematics/damped_inverse.hpp>
#include <armxfer/kinematics/forward.hpp>
#include <armxfer/kinematics/joint_limits.hpp>
#include <armxfer/kinematics/planar_arm.hpp>
