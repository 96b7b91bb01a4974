// The alignment tag of armxfer::instances (see ARMXFER_INSTANCES_ABI in <armxfer/instances.txx>).
#include <armxfer/instances.txx>

int armxfer::instances::ARMXFER_INSTANCES_ABI() { return EIGEN_MAX_STATIC_ALIGN_BYTES; }
