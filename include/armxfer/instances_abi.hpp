#pragma once
/// \file
/// The alignment tag of `armxfer::instances`: Eigen lays its fixed-size types out by their
/// alignment, which the instruction set sets, so a program and the library must agree on it.
/// `<armxfer/instances.txx>` makes every program that uses the library reference the tag of its
/// own alignment; the library defines only the tag of the one it was built with.
#include <Eigen/Core>

/// Pastes `a`, `b`, `_` and `c` into one token.
#define ARMXFER_INSTANCES_CAT3_(a, b, c) a##b##_##c
/// `ARMXFER_INSTANCES_CAT3_` after the expansion of its arguments.
#define ARMXFER_INSTANCES_CAT3(a, b, c) ARMXFER_INSTANCES_CAT3_(a, b, c)
/// The name of the function that `armxfer::instances` defines for its Eigen alignment (static and
/// dynamic, in bytes): a program compiled for another instruction set lays Eigen's types out
/// differently, and fails to link on `built_with_eigen_align_16_16` (say) instead of crashing.
#define ARMXFER_INSTANCES_ABI                                                                        \
  ARMXFER_INSTANCES_CAT3(built_with_eigen_align_, EIGEN_MAX_STATIC_ALIGN_BYTES, EIGEN_MAX_ALIGN_BYTES)

namespace armxfer::instances {
/// Defined by the library for the alignment it was compiled with; returns that static alignment.
int ARMXFER_INSTANCES_ABI();
}  // namespace armxfer::instances
