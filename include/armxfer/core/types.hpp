#pragma once
/// @file
/// @brief Scalar and size aliases, and the constants every layer uses.
#include <Eigen/Core>
#include <cstdint>
#include <numbers>

namespace armxfer {

/// Eigen's signed index type, used for every runtime size (batch sizes, buffer lengths).
using Index = Eigen::Index;

/// pi in the requested scalar type.
template <class Scalar>
inline constexpr Scalar pi_v = std::numbers::pi_v<Scalar>;

/// A column vector of compile-time length `N`.
template <class Scalar, int N>
using Vector = Eigen::Matrix<Scalar, N, 1>;

/// A batch of `Rows`-vectors, one column per sample. Row-major storage, so each row (one
/// coordinate across the whole batch) is contiguous and vectorizes across samples.
template <class Scalar, int Rows>
using Batch = Eigen::Matrix<Scalar, Rows, Eigen::Dynamic, Eigen::RowMajor>;

/// A batch of scalars (one per sample), stored contiguously.
template <class Scalar>
using BatchScalar = Eigen::Array<Scalar, 1, Eigen::Dynamic>;

}  // namespace armxfer
