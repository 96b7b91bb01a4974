// The alignment tag of armxfer::instances (see <armxfer/instances_abi.hpp>).
#include <armxfer/instances_abi.hpp>

int armxfer::instances::ARMXFER_INSTANCES_ABI() { return EIGEN_MAX_STATIC_ALIGN_BYTES; }
