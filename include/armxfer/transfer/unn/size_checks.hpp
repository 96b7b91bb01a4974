#pragma once
/// @file
/// @brief The compile-time shape diagnostics of the UNN baseline (see transfer/unn.hpp):
/// `detail::SizesAgreeUnn...<Got, Expected>` class templates whose `static_assert` fails, printing
/// both sizes, when a composition of encoder, task module and decoder (`UnnNet`), a UNN transfer
/// (`make_unn_target`) or an alignment (`align_unn`) has disagreeing sizes. Sizes are counts of
/// vector entries (joints, latent units, task-block entries). Each has `value == true` when the
/// sizes agree.
#include <armxfer/core/size_check.hpp>

namespace armxfer {

namespace detail {

// Fails to compile, printing both sizes, unless the encoder's in_dim (Got) equals the arm's
// dof (Expected): the encoder reads the joint block.
ARMXFER_SIZE_CHECK_EQUAL(SizesAgreeUnnEncoderInDimVsDof,
                         "UnnNet: size mismatch: the encoder's in_dim (Got) differs from Dof (Expected), the joint "
                         "block it reads");

// Fails to compile, printing both sizes, unless the task module's in_dim (Got) equals the
// encoder's out_dim plus TaskDim (Expected): the task module reads `[latent, task block]`.
ARMXFER_SIZE_CHECK_EQUAL(SizesAgreeUnnTaskModuleInDimVsLatentPlusTaskDim,
                         "UnnNet: size mismatch: the task module's in_dim (Got) differs from the encoder's out_dim "
                         "+ TaskDim (Expected)");

/// Fails to compile, printing the sizes, unless the decoder's in_dim (Got) is the task module's
/// out_dim (TaskLatent), or that plus Dof (the decoder also reads the joint block).
template <int Got, int TaskLatent, int Dof>
struct SizesAgreeUnnDecoderInDimVsTaskLatentOrTaskLatentPlusDof {
  static_assert(Got == TaskLatent || Got == TaskLatent + Dof,
                "UnnNet: size mismatch: the decoder's in_dim (Got) is neither the task module's out_dim (TaskLatent) "
                "nor TaskLatent + Dof; see SizesAgreeUnnDecoderInDimVsTaskLatentOrTaskLatentPlusDof<Got, TaskLatent, "
                "Dof>");
  static constexpr bool value = Got == TaskLatent || Got == TaskLatent + Dof;  ///< True when the sizes agree.
};

// Fails to compile, printing both sizes, unless the decoder's out_dim (Got) equals Dof
// (Expected): the decoder outputs one increment per joint.
ARMXFER_SIZE_CHECK_EQUAL(SizesAgreeUnnDecoderOutDimVsDof,
                         "UnnNet: size mismatch: the decoder's out_dim (Got) differs from Dof (Expected), one "
                         "increment per joint");

// Fails to compile, printing both sizes, unless a UNN's dof (Got) equals the dataset arm's
// (Expected), in `align_unn`.
ARMXFER_SIZE_CHECK_EQUAL(SizesAgreeUnnDofVsDatasetDof,
                         "align_unn: size mismatch: a UNN's dof (Got) differs from the dof of its arm in the "
                         "AlignedDataset (Expected)");

// Fails to compile, printing both sizes, unless a UNN's task_dim (Got) equals the dataset's
// (Expected, `Task<Reach>::task_dim`), in `align_unn`.
ARMXFER_SIZE_CHECK_EQUAL(SizesAgreeUnnTaskDimVsDatasetTaskDim,
                         "align_unn: size mismatch: a UNN's task_dim (Got) differs from the AlignedDataset's Reach "
                         "task block (Expected)");

// Fails to compile, printing both sizes, unless the target UNN's latent size (Got) equals the
// source UNN's (Expected), in `align_unn` and `make_unn_target`.
ARMXFER_SIZE_CHECK_EQUAL(SizesAgreeUnnTargetLatentVsSourceLatent,
                         "UNN transfer: size mismatch: the target encoder's latent size (Got) differs from the "
                         "source encoder's (Expected)");

// Fails to compile, printing both sizes, unless the target UNN's task_dim (Got) equals the
// source UNN's (Expected): a shared task module reads the same task block.
ARMXFER_SIZE_CHECK_EQUAL(SizesAgreeUnnTargetTaskDimVsSourceTaskDim,
                         "UNN transfer: size mismatch: the target's task_dim (Got) differs from the source's "
                         "(Expected)");

}  // namespace detail

}  // namespace armxfer
