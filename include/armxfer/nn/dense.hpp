#pragma once
/// @file
/// @brief `Dense<Scalar, In, Out>`: an affine layer `y = W x + b` viewing external buffers.
///
/// Batches are column-wise: an input batch is `In x B`, one column per sample; the output is
/// `Out x B`. The layer owns no memory: its weight (`Out x In`, column-major) and bias (`Out`) are
/// `Eigen::Map` views into a flat parameter buffer owned by the caller, laid out as
/// `[W (column-major), b]`, and their gradients are views of the same layout into a flat gradient
/// buffer. Copying a `Dense` copies the views, not the numbers.
///
/// Products over a batch are Eigen matrix products (`.noalias()`; GEMM, or for skinny shapes
/// Eigen's lazy or matrix-vector products, which are faster there), issued in tiles small enough
/// that Eigen's packing buffers stay on the stack: a forward or backward pass allocates no heap
/// memory whatever the batch size.
#include <algorithm>
#include <type_traits>
#include <armxfer/core/types.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/nn/activation.hpp>
#include <armxfer/nn/init.hpp>
#include <Eigen/Core>

namespace armxfer {

namespace detail {

/// Largest number of elements of one of Eigen's GEMM packing buffers that we let a product need:
/// half of Eigen's stack-allocation limit, so that the buffers are `alloca`ed, never `malloc`ed.
template <class Scalar>
inline constexpr Index gemm_tile_elements =
    std::max<Index>(Index(EIGEN_STACK_ALLOCATION_LIMIT) / (2 * Index(sizeof(Scalar))), 256);

/// Dimensions at or below which a product is not handed to Eigen's GEMM, which is slow for
/// skinny shapes: a depth this small uses the coefficient-based (lazy) product, this few rows or
/// columns one matrix-vector product per row or column. Measured on AVX-512 (float, 64-wide
/// layers): 1.3x to 5x faster than GEMM for the input, output and gradient products of
/// low-dimensional layers.
inline constexpr Index skinny_product_dim = 4;

/// Whether a compile-time dimension may be at most `skinny_product_dim` at run time.
constexpr bool may_be_skinny(int compile_time_dim) noexcept {
  return compile_time_dim == Eigen::Dynamic || compile_time_dim <= skinny_product_dim;
}

/// `dst (+)= lhs * rhs` by the coefficient-based (lazy) product, for a depth of at most
/// `skinny_product_dim`.
template <bool Accumulate, class Dst, class Lhs, class Rhs>
void lazy_product(Dst&& dst, const Lhs& lhs, const Rhs& rhs) {
  if constexpr (Accumulate) {
    dst.noalias() += lhs.lazyProduct(rhs);
  } else {
    dst.noalias() = lhs.lazyProduct(rhs);
  }
}

/// `dst (+)= lhs * rhs` for one tile, with the kernel chosen by its shape. `SkinnyM`, `SkinnyK`
/// and `SkinnyN`: whether the rows, the depth and the columns may be at most
/// `skinny_product_dim` (from the untiled operands' compile-time sizes); kernels that can never
/// be chosen are not instantiated.
template <bool Accumulate, bool SkinnyM, bool SkinnyK, bool SkinnyN, class Dst, class Lhs, class Rhs>
void product_kernel(Dst&& dst, const Lhs& lhs, const Rhs& rhs) {
  const Index m = lhs.rows();
  const Index k = lhs.cols();
  const Index n = rhs.cols();
  if constexpr (SkinnyK) {
    if (k <= skinny_product_dim) {
      lazy_product<Accumulate>(dst, lhs, rhs);
      return;
    }
  }
  if constexpr (SkinnyM) {
    if (m <= skinny_product_dim) {
      for (Index i = 0; i < m; ++i) {
        if constexpr (Accumulate) {
          dst.row(i).noalias() += lhs.row(i) * rhs;
        } else {
          dst.row(i).noalias() = lhs.row(i) * rhs;
        }
      }
      return;
    }
  }
  if constexpr (SkinnyN) {
    if (n <= skinny_product_dim) {
      for (Index j = 0; j < n; ++j) {
        if constexpr (Accumulate) {
          dst.col(j).noalias() += lhs * rhs.col(j);
        } else {
          dst.col(j).noalias() = lhs * rhs.col(j);
        }
      }
      return;
    }
  }
  if constexpr (Accumulate) {
    dst.noalias() += lhs * rhs;
  } else {
    dst.noalias() = lhs * rhs;
  }
}

/// The number of batch columns a layer processes at a time, so that one chunk of its input,
/// output and gradients stays in cache between the steps of a pass.
inline constexpr Index batch_chunk = 256;

/// Calls `f(first_column, num_columns)` for consecutive chunks of at most `batch_chunk` columns
/// covering `cols` columns.
template <class F>
void for_each_chunk(Index cols, F&& f) {
  for (Index j0 = 0; j0 < cols; j0 += batch_chunk) f(j0, std::min(batch_chunk, cols - j0));
}

/// Whether `Xpr` is stored in memory with unit inner stride (a matrix, a map, a block or a
/// transpose of one), so that `view` can show it as a strided map.
template <class Xpr>
inline constexpr bool viewable =
    (int(Eigen::internal::traits<Xpr>::Flags) & Eigen::DirectAccessBit) != 0 && Xpr::InnerStrideAtCompileTime == 1;

/// The compile-time size a `view` gives to a dimension of compile-time size `n`: Eigen picks a
/// product's kernel by whether each size is 1, small (below `EIGEN_CACHEFRIENDLY_PRODUCT_THRESHOLD`)
/// or large (or dynamic), so small sizes are kept and large ones become `Eigen::Dynamic`.
constexpr int view_size(int n) noexcept {
  return n != Eigen::Dynamic && n < EIGEN_CACHEFRIENDLY_PRODUCT_THRESHOLD ? n : Eigen::Dynamic;
}

/// The same memory as the `viewable` expression `x` (read-only where `x` is), as a strided map in
/// `x`'s storage order whose compile-time sizes are `view_size` of `x`'s, except the product's
/// depth (`KeepRows`, `KeepCols`), which keeps its own: it fixes the order in which Eigen sums a
/// dot product (what a product with one row and one column at run time becomes). The products of
/// `tiled_product` run on such views, so that layers of different shapes share Eigen's kernels.
template <bool KeepRows, bool KeepCols, class Xpr>
auto view(Xpr& x) {
  using Plain = std::remove_const_t<Xpr>;
  constexpr int rows = KeepRows ? int(Plain::RowsAtCompileTime) : view_size(Plain::RowsAtCompileTime);
  constexpr int cols = KeepCols ? int(Plain::ColsAtCompileTime) : view_size(Plain::ColsAtCompileTime);
  // Eigen stores a compile-time row vector row-major and a column vector column-major.
  constexpr int order = (rows == 1 && cols != 1)   ? Eigen::RowMajor
                        : (cols == 1 && rows != 1) ? Eigen::ColMajor
                        : (int(Plain::Flags) & Eigen::RowMajorBit) ? Eigen::RowMajor
                                                                   : Eigen::ColMajor;
  using Matrix = Eigen::Matrix<typename Plain::Scalar, rows, cols, order>;
  constexpr bool read_only =
      std::is_const_v<Xpr> || (int(Eigen::internal::traits<Plain>::Flags) & Eigen::LvalueBit) == 0;
  using Map = Eigen::Map<std::conditional_t<read_only, const Matrix, Matrix>, 0, Eigen::OuterStride<>>;
  return Map(x.data(), x.rows(), x.cols(), Eigen::OuterStride<>(x.outerStride()));
}

/// Calls `kernel(accumulate, dst_tile, lhs_tile, rhs_tile)` (`accumulate` a `std::bool_constant`)
/// for the sub-products of `dst (+)= lhs * rhs` whose depth times rows and depth times columns are
/// at most `gemm_tile_elements`: one call with the whole operands when they fit.
template <bool Accumulate, class Dst, class Lhs, class Rhs, class Kernel>
void for_each_tile(Dst& dst, const Lhs& lhs, const Rhs& rhs, Kernel&& kernel) {
  constexpr Index budget = gemm_tile_elements<typename Dst::Scalar>;
  const Index m = lhs.rows();
  const Index k = lhs.cols();
  const Index n = rhs.cols();
  const Index kt = std::min<Index>(k, 256);
  const Index mt = std::max<Index>(1, std::min<Index>(m, budget / kt));
  const Index nt = std::max<Index>(1, std::min<Index>(n, budget / kt));
  if (kt == k && mt == m && nt == n) {  // one product: the common case for small layers
    kernel(std::bool_constant<Accumulate>{}, dst, lhs, rhs);
    return;
  }
  for (Index k0 = 0; k0 < k; k0 += kt) {
    const Index kk = std::min(kt, k - k0);
    for (Index j0 = 0; j0 < n; j0 += nt) {
      const Index nn = std::min(nt, n - j0);
      for (Index i0 = 0; i0 < m; i0 += mt) {
        const Index mm = std::min(mt, m - i0);
        auto d = dst.block(i0, j0, mm, nn);
        if (Accumulate || k0 > 0) {
          kernel(std::true_type{}, d, lhs.block(i0, k0, mm, kk), rhs.block(k0, j0, kk, nn));
        } else {
          kernel(std::false_type{}, d, lhs.block(i0, k0, mm, kk), rhs.block(k0, j0, kk, nn));
        }
      }
    }
  }
}

/// `tiled_product`'s tiles and kernels on the operands' own (compile-time sized) types, without
/// the views: its path for operands that are not in memory or a compile-time column, and the
/// reference its views are tested against bit for bit.
template <bool Accumulate, class Dst, class Lhs, class Rhs>
void typed_tiled_product(Dst& dst, const Lhs& lhs, const Rhs& rhs) {
  [[maybe_unused]] constexpr bool sm = may_be_skinny(Lhs::RowsAtCompileTime);  // GCC sees no use in
  [[maybe_unused]] constexpr bool sk = may_be_skinny(Lhs::ColsAtCompileTime);  // a lambda's template
  [[maybe_unused]] constexpr bool sn = may_be_skinny(Rhs::ColsAtCompileTime);  // arguments
  for_each_tile<Accumulate>(dst, lhs, rhs, [](auto acc, auto& d, const auto& l, const auto& r) {
    product_kernel<decltype(acc)::value, sm, sk, sn>(d, l, r);
  });
}

/// `dst (+)= lhs * rhs`, split into sub-products (`for_each_tile`) that bound Eigen's packing
/// buffers (`kc * mc`, `kc * nc`) and matrix-vector temporaries, so that they stay on the stack.
/// With `Accumulate` false, `dst` is overwritten. `dst` must already have its final size and must
/// not alias `lhs` or `rhs`.
///
/// Compile time: where all three operands are in memory (matrices, maps, blocks, transposes) and
/// `rhs` is not a compile-time column, the matrix-vector and matrix-matrix products run on
/// `view`s, which keep only the sizes that choose Eigen's kernels and the order of its sums (the
/// depth, and sizes below 8), so layers of different shapes share Eigen's kernels. Eigen's
/// blocking and loops depend on the run-time sizes, so the numbers are the same bit for bit as on
/// the operands' own types (tested). The lazy product keeps the operands' own types: its unrolled
/// sums depend on more than the depth.
template <bool Accumulate, class Dst, class Lhs, class Rhs>
void tiled_product(Dst& dst, const Lhs& lhs, const Rhs& rhs) {
  const Index m = lhs.rows();
  const Index k = lhs.cols();
  const Index n = rhs.cols();
  if (m == 0 || n == 0) return;
  if (k == 0) {
    if constexpr (!Accumulate) dst.setZero();
    return;
  }
  if constexpr (Rhs::ColsAtCompileTime != 1 && viewable<Dst> && viewable<Lhs> && viewable<Rhs>) {
    constexpr bool sm = may_be_skinny(Lhs::RowsAtCompileTime);
    constexpr bool sn = may_be_skinny(Rhs::ColsAtCompileTime);
    if constexpr (may_be_skinny(Lhs::ColsAtCompileTime)) {
      if (k <= skinny_product_dim) {
        for_each_tile<Accumulate>(dst, lhs, rhs, [](auto acc, auto& d, const auto& l, const auto& r) {
          lazy_product<decltype(acc)::value>(d, l, r);
        });
        return;
      }
    }
    auto dst_view = view<false, false>(dst);
    for_each_tile<Accumulate>(dst_view, view<false, true>(lhs), view<true, false>(rhs),
                              [](auto acc, auto& d, const auto& l, const auto& r) {
                                // A tile's block has run-time sizes, as on the operands' own types.
                                product_kernel<decltype(acc)::value, sm, false, sn>(
                                    view<false, false>(d), view<false, true>(l), view<true, false>(r));
                              });
  } else {
    typed_tiled_product<Accumulate>(dst, lhs, rhs);
  }
}

}  // namespace detail

/// @brief An affine layer `y = W x + b` with `W` of size `Out x In`, over external buffers.
///
/// @tparam ScalarT the floating-point type.
/// @tparam In the input dimension.
/// @tparam Out the output dimension.
template <class ScalarT, int In, int Out>
class Dense {
  static_assert(In > 0 && Out > 0, "Dense: In and Out must be positive");

 public:
  /// @brief The floating-point type.
  using Scalar = ScalarT;
  /// @brief The input dimension.
  static constexpr int in_dim = In;
  /// @brief The output dimension.
  static constexpr int out_dim = Out;
  /// @brief The number of weights, `Out * In`.
  static constexpr int num_weights = In * Out;
  /// @brief The number of parameters, `Out * In + Out` (weights first, then biases).
  static constexpr int num_params = In * Out + Out;

  /// @brief The weight matrix type (`Out x In`, column-major; a single row is stored row-major,
  /// which is the same memory layout).
  using Weight = Eigen::Matrix<Scalar, Out, In>;
  /// @brief The bias vector type.
  using Bias = Vector<Scalar, Out>;
  /// @brief A mutable view of a weight matrix in a flat buffer.
  using WeightMap = Eigen::Map<Weight>;
  /// @brief A read-only view of a weight matrix in a flat buffer.
  using ConstWeightMap = Eigen::Map<const Weight>;
  /// @brief A mutable view of a bias vector in a flat buffer.
  using BiasMap = Eigen::Map<Bias>;
  /// @brief A read-only view of a bias vector in a flat buffer.
  using ConstBiasMap = Eigen::Map<const Bias>;
  /// @brief An output batch, `Out x B`.
  using OutputBatch = Eigen::Matrix<Scalar, Out, Eigen::Dynamic>;
  /// @brief An input batch, `In x B`.
  using InputBatch = Eigen::Matrix<Scalar, In, Eigen::Dynamic>;

  /// @brief A layer viewing nothing; call `rebind` before use.
  Dense() = default;

  /// @brief A layer viewing `num_params` parameters at `params` and their gradients at `grads`.
  /// @param params the first of `num_params` parameters `[W (column-major), b]`.
  /// @param grads the first of `num_params` gradient entries, same layout.
  Dense(Scalar* params, Scalar* grads) noexcept : params_(params), grads_(grads) {}

  /// @brief Fills `W` with an orthogonal matrix scaled by `gain` and sets `b = 0`.
  /// @param rng the random stream (see `fill_orthogonal`).
  /// @param gain the scale of the orthogonal matrix.
  void init_orthogonal(Rng& rng, Scalar gain) {
    fill_orthogonal(weight(), rng, static_cast<double>(gain));
    bias().setZero();
  }

  /// @brief Points the views at new buffers.
  /// @param params the first of `num_params` parameters `[W (column-major), b]`.
  /// @param grads the first of `num_params` gradient entries, same layout.
  void rebind(Scalar* params, Scalar* grads) noexcept {
    params_ = params;
    grads_ = grads;
  }

  /// @brief The weight matrix `W`.
  [[nodiscard]] WeightMap weight() noexcept { return WeightMap(params_); }
  /// @brief The weight matrix `W` (read-only).
  [[nodiscard]] ConstWeightMap weight() const noexcept { return ConstWeightMap(params_); }
  /// @brief The bias `b`.
  [[nodiscard]] BiasMap bias() noexcept { return BiasMap(params_ + num_weights); }
  /// @brief The bias `b` (read-only).
  [[nodiscard]] ConstBiasMap bias() const noexcept { return ConstBiasMap(params_ + num_weights); }
  /// @brief The accumulated gradient `dL/dW`.
  [[nodiscard]] WeightMap weight_grad() noexcept { return WeightMap(grads_); }
  /// @brief The accumulated gradient `dL/dW` (read-only).
  [[nodiscard]] ConstWeightMap weight_grad() const noexcept { return ConstWeightMap(grads_); }
  /// @brief The accumulated gradient `dL/db`.
  [[nodiscard]] BiasMap bias_grad() noexcept { return BiasMap(grads_ + num_weights); }
  /// @brief The accumulated gradient `dL/db` (read-only).
  [[nodiscard]] ConstBiasMap bias_grad() const noexcept { return ConstBiasMap(grads_ + num_weights); }

  /// @brief The first parameter viewed.
  [[nodiscard]] Scalar* param_data() const noexcept { return params_; }
  /// @brief The first gradient entry viewed.
  [[nodiscard]] Scalar* grad_data() const noexcept { return grads_; }

  /// @brief `y = Act(W x + b)` over a batch, without allocating (`y` is resized if it is a
  /// matrix of the wrong size, which allocates).
  /// @tparam Act the activation applied in place to the result (default `Identity`).
  /// @param x the input batch, `In x B` (any storage order or expression).
  /// @param y the output batch, `Out x B` (a matrix or a writable block), must not alias `x`.
  template <class Act = Identity, class DerivedX, class DerivedY>
  void forward(const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedY>& y) const {
    check_rows<In>(x);
    auto& out = detail::writable(y);
    out.resize(Out, x.cols());
    if constexpr (DerivedX::ColsAtCompileTime != Eigen::Dynamic) {
      forward_chunk<Act>(x.derived(), out);
    } else {
      detail::for_each_chunk(x.cols(), [&](Index j0, Index nb) {
        forward_chunk<Act>(x.derived().middleCols(j0, nb), out.middleCols(j0, nb));
      });
    }
  }

  /// @brief `W x + b` over a batch, returned by value (allocates; see the two-argument overload).
  /// @param x the input batch, `In x B`.
  template <class DerivedX>
  [[nodiscard]] Eigen::Matrix<Scalar, Out, DerivedX::ColsAtCompileTime> forward(
      const Eigen::MatrixBase<DerivedX>& x) const {
    Eigen::Matrix<Scalar, Out, DerivedX::ColsAtCompileTime> y(Out, x.cols());
    forward(x, y);
    return y;
  }

  /// @brief Accumulates `dL/dW += dy x^T` and `dL/db += sum_columns(dy)`.
  /// @param x the input batch of the forward pass, `In x B`.
  /// @param dy the gradient with respect to the layer's (pre-activation) output, `Out x B`.
  template <class DerivedX, class DerivedG>
  void accumulate_grads(const Eigen::MatrixBase<DerivedX>& x,
                        const Eigen::MatrixBase<DerivedG>& dy) {
    check_rows<In>(x);
    check_rows<Out>(dy);
    eigen_assert(x.cols() == dy.cols());
    auto dw = weight_grad();
    detail::tiled_product<true>(dw, dy.derived(), x.derived().transpose());
    bias_grad() += dy.rowwise().sum();
  }

  /// @brief `dx = W^T dy`: the gradient with respect to the input (does not touch the
  /// accumulated gradients).
  /// @param dy the gradient with respect to the layer's (pre-activation) output, `Out x B`.
  /// @param dx the input gradient, `In x B` (resized if it is a matrix), must not alias `dy`.
  template <class DerivedG, class DerivedDX>
  void input_grad(const Eigen::MatrixBase<DerivedG>& dy,
                  const Eigen::MatrixBase<DerivedDX>& dx) const {
    check_rows<Out>(dy);
    auto& out = detail::writable(dx);
    out.resize(In, dy.cols());
    detail::tiled_product<false>(out, weight().transpose(), dy.derived());
  }

  /// @brief The backward pass: accumulates `dL/dW`, `dL/db` and writes `dx = W^T dy`.
  /// @param x the input batch of the forward pass, `In x B`.
  /// @param dy the gradient with respect to the layer's (pre-activation) output, `Out x B`.
  /// @param dx the input gradient, `In x B` (resized if it is a matrix).
  template <class DerivedX, class DerivedG, class DerivedDX>
  void backward(const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedG>& dy,
                const Eigen::MatrixBase<DerivedDX>& dx) {
    auto& out = detail::writable(dx);
    out.resize(In, dy.cols());
    eigen_assert(x.cols() == dy.cols());
    if constexpr (DerivedG::ColsAtCompileTime != Eigen::Dynamic) {
      accumulate_grads(x, dy);
      input_grad(dy, out);
    } else {
      detail::for_each_chunk(dy.cols(), [&](Index j0, Index nb) {  // dy's chunk stays in cache
        const auto dys = dy.derived().middleCols(j0, nb);
        accumulate_grads(x.derived().middleCols(j0, nb), dys);
        input_grad(dys, out.middleCols(j0, nb));
      });
    }
  }

  /// @brief The backward pass, returning `dx = W^T dy` by value (allocates).
  /// @param x the input batch of the forward pass, `In x B`.
  /// @param dy the gradient with respect to the layer's (pre-activation) output, `Out x B`.
  template <class DerivedX, class DerivedG>
  [[nodiscard]] Eigen::Matrix<Scalar, In, DerivedG::ColsAtCompileTime> backward(
      const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedG>& dy) {
    Eigen::Matrix<Scalar, In, DerivedG::ColsAtCompileTime> dx(In, dy.cols());
    backward(x, dy, dx);
    return dx;
  }

 private:
  template <class Act, class X, class Y>
  void forward_chunk(const X& x, Y&& y) const {
    detail::tiled_product<false>(y, weight(), x);
    y.colwise() += bias();
    Act::forward(y);
  }

  template <int Rows, class Derived>
  static void check_rows(const Eigen::MatrixBase<Derived>& m) {
    static_assert(Derived::RowsAtCompileTime == Eigen::Dynamic || Derived::RowsAtCompileTime == Rows,
                  "Dense: the batch has the wrong number of rows");
    eigen_assert(m.rows() == Rows);
    static_cast<void>(m);
  }

  Scalar* params_ = nullptr;
  Scalar* grads_ = nullptr;
};

}  // namespace armxfer
