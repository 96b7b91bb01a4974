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
/// Every product goes through one kernel on run-time shapes (`detail::gemm`), so that all layer
/// shapes share one instantiation of Eigen's products per scalar: compile-time sizes stay in the
/// layer's types and checks, not in the kernels. The kernel uses GEMM, or for skinny shapes
/// Eigen's lazy or matrix-vector products, which are faster there, issued in tiles small enough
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

/// @brief The revision of the order in which `Dense`'s products sum: networks of another revision
/// compute the same functions with other rounding, so cached results carry it in their keys.
/// 1: kernels on each layer's compile-time shapes; 2: one kernel on run-time shapes.
inline constexpr int dense_kernel_revision = 2;

namespace detail {

/// Largest number of elements of one of Eigen's GEMM packing buffers that we let a product need:
/// half of Eigen's stack-allocation limit, so that the buffers are `alloca`ed, never `malloc`ed.
template <class Scalar>
inline constexpr Index gemm_tile_elements =
    std::max<Index>(Index(EIGEN_STACK_ALLOCATION_LIMIT) / (2 * Index(sizeof(Scalar))), 256);

/// Dimensions at or below which a product is not handed to Eigen's GEMM, which is slow for
/// skinny shapes: a depth this small uses the coefficient-based (lazy) product, this few rows or
/// columns one matrix-vector product per row or column.
inline constexpr Index skinny_product_dim = 4;
static_assert(skinny_product_dim == 4, "lazy_product dispatches depths 1 to 4");

/// The number of batch columns a layer processes at a time, so that one chunk of its input,
/// output and gradients stays in cache between the steps of a pass.
inline constexpr Index batch_chunk = 256;

/// Calls `f(first_column, num_columns)` for consecutive chunks of at most `batch_chunk` columns
/// covering `cols` columns.
template <class F>
void for_each_chunk(Index cols, F&& f) {
  for (Index j0 = 0; j0 < cols; j0 += batch_chunk) f(j0, std::min(batch_chunk, cols - j0));
}

/// A read-only matrix in memory with run-time sizes, unit inner stride and storage `Order`: the
/// operand type of `gemm`.
template <class Scalar, int Order>
using ConstMatrixView =
    Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic, Order>, 0, Eigen::OuterStride<>>;

/// A writable column-major matrix in memory with run-time sizes: the result type of `gemm`.
template <class Scalar>
using MatrixView = Eigen::Map<Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>, 0, Eigen::OuterStride<>>;

/// Whether `Xpr` is stored in memory with unit inner stride (a matrix, a map, a block or a
/// transpose of one), so that it can be seen as a `ConstMatrixView`.
template <class Xpr>
inline constexpr bool viewable =
    (int(Eigen::internal::traits<Xpr>::Flags) & Eigen::DirectAccessBit) != 0 && Xpr::InnerStrideAtCompileTime == 1;

/// The storage order of the `viewable` expression `Xpr`.
template <class Xpr>
inline constexpr int storage_order = (int(Xpr::Flags) & Eigen::RowMajorBit) ? Eigen::RowMajor : Eigen::ColMajor;

/// The `viewable` expression `x` as a read-only matrix with run-time sizes (the same memory).
template <class Xpr>
ConstMatrixView<typename Xpr::Scalar, storage_order<Xpr>> const_view(const Xpr& x) {
  static_assert(viewable<Xpr>, "const_view: the expression is not stored in memory with unit inner stride");
  return {x.data(), x.rows(), x.cols(), Eigen::OuterStride<>(x.outerStride())};
}

/// `to += product` (`Accumulate`) or `to = product`, without a temporary (`to` must not alias the
/// product's operands).
template <bool Accumulate, class To, class Product>
void assign_product(To&& to, const Product& product) {
  if constexpr (Accumulate) {
    to.noalias() += product;
  } else {
    to.noalias() = product;
  }
}

/// `dst (+)= lhs * rhs` by the coefficient-based (lazy) product for a depth `K` known at compile
/// time, so that its sums unroll.
template <int K, class Acc, class Dst, class Lhs, class Rhs>
void lazy_product_of_depth(Acc, Dst& dst, const Lhs& lhs, const Rhs& rhs) {
  using Scalar = typename Lhs::Scalar;
  using LhsK = Eigen::Map<const Eigen::Matrix<Scalar, Eigen::Dynamic, K>, 0, Eigen::OuterStride<>>;
  using RhsK = Eigen::Map<const Eigen::Matrix<Scalar, K, Eigen::Dynamic>, 0, Eigen::OuterStride<>>;
  const LhsK l(lhs.data(), lhs.rows(), K, Eigen::OuterStride<>(lhs.outerStride()));
  const RhsK r(rhs.data(), K, rhs.cols(), Eigen::OuterStride<>(rhs.outerStride()));
  assign_product<Acc::value>(dst, l.lazyProduct(r));
}

/// `dst (+)= lhs * rhs` (`Acc`: whether to accumulate) by the lazy product, for a depth of at
/// most `skinny_product_dim`: `lhs` column-major (a transposed weight is first copied into a
/// column-major buffer on the stack, a block of rows at a time, since the lazy product vectorizes
/// only along a column-major left operand), `rhs` column-major (else copied the same way).
template <class Acc, class Dst, class Lhs, class Rhs>
void lazy_product(Acc acc, Dst& dst, const Lhs& lhs, const Rhs& rhs) {
  using Scalar = typename Lhs::Scalar;
  using ColMajor = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  constexpr Index block = 256;
  if constexpr (int(Lhs::Flags) & Eigen::RowMajorBit) {
    alignas(64) Scalar buffer[block * skinny_product_dim];
    for (Index i0 = 0; i0 < lhs.rows(); i0 += block) {
      const Index rows = std::min(block, lhs.rows() - i0);
      Eigen::Map<ColMajor, Eigen::Aligned64> l(buffer, rows, lhs.cols());
      l = lhs.middleRows(i0, rows);
      auto d = dst.middleRows(i0, rows);
      lazy_product(acc, d, l, rhs);
    }
  } else if constexpr (int(Rhs::Flags) & Eigen::RowMajorBit) {
    alignas(64) Scalar buffer[block * skinny_product_dim];
    for (Index j0 = 0; j0 < rhs.cols(); j0 += block) {
      const Index cols = std::min(block, rhs.cols() - j0);
      Eigen::Map<ColMajor, Eigen::Aligned64> r(buffer, rhs.rows(), cols);
      r = rhs.middleCols(j0, cols);
      auto d = dst.middleCols(j0, cols);
      lazy_product(acc, d, lhs, r);
    }
  } else {
    switch (lhs.cols()) {
      case 1: lazy_product_of_depth<1>(acc, dst, lhs, rhs); break;
      case 2: lazy_product_of_depth<2>(acc, dst, lhs, rhs); break;
      case 3: lazy_product_of_depth<3>(acc, dst, lhs, rhs); break;
      default: lazy_product_of_depth<4>(acc, dst, lhs, rhs); break;
    }
  }
}

/// `dst = lhs * rhs` (`accumulate` false) or `dst += lhs * rhs` (true), for matrices of any
/// shape in memory: one instantiation per scalar and pair of storage orders serves every layer.
///
/// The product is issued in tiles whose depth times rows and depth times columns are at most
/// `gemm_tile_elements`, so that Eigen's packing buffers and matrix-vector temporaries stay on
/// the stack: no heap allocation. Each tile goes to the lazy product if its depth is at most
/// `skinny_product_dim`, to one matrix-vector product per row or per column if it has that few
/// rows or columns, and to Eigen's GEMM otherwise. `dst` must have `lhs.rows()` rows and
/// `rhs.cols()` columns and must not alias `lhs` or `rhs`.
template <class Scalar, int LhsOrder, int RhsOrder>
void gemm(bool accumulate, MatrixView<Scalar> dst, const ConstMatrixView<Scalar, LhsOrder>& lhs,
          const ConstMatrixView<Scalar, RhsOrder>& rhs) {
  const Index m = lhs.rows();
  const Index k = lhs.cols();
  const Index n = rhs.cols();
  eigen_assert(rhs.rows() == k && dst.rows() == m && dst.cols() == n);
  if (m == 0 || n == 0) return;
  if (k == 0) {
    if (!accumulate) dst.setZero();
    return;
  }
  const auto tile = [](auto acc, auto&& d, const auto& l, const auto& r) {
    constexpr bool A = decltype(acc)::value;
    if (l.cols() <= skinny_product_dim) {
      lazy_product(acc, d, l, r);
    } else if (l.rows() <= skinny_product_dim) {
      for (Index i = 0; i < l.rows(); ++i) assign_product<A>(d.row(i), l.row(i) * r);
    } else if (r.cols() <= skinny_product_dim) {
      for (Index j = 0; j < r.cols(); ++j) assign_product<A>(d.col(j), l * r.col(j));
    } else {
      assign_product<A>(d, l * r);
    }
  };
  constexpr Index budget = gemm_tile_elements<Scalar>;
  const Index kt = std::min<Index>(k, 256);
  const Index mt = std::max<Index>(1, std::min<Index>(m, budget / kt));
  const Index nt = std::max<Index>(1, std::min<Index>(n, budget / kt));
  for (Index k0 = 0; k0 < k; k0 += kt) {
    const Index kk = std::min(kt, k - k0);
    for (Index j0 = 0; j0 < n; j0 += nt) {
      const Index nn = std::min(nt, n - j0);
      for (Index i0 = 0; i0 < m; i0 += mt) {
        const Index mm = std::min(mt, m - i0);
        auto d = dst.block(i0, j0, mm, nn);
        const auto l = lhs.block(i0, k0, mm, kk);
        const auto r = rhs.block(k0, j0, kk, nn);
        if (accumulate || k0 > 0) {
          tile(std::true_type{}, d, l, r);
        } else {
          tile(std::false_type{}, d, l, r);
        }
      }
    }
  }
}

/// `dst (+)= lhs * rhs` for one sample through a layer: `lhs` a weight of compile-time size,
/// `rhs` a vector. Eigen's fixed-size kernels, unrolled for small layers, are faster here than
/// `gemm`'s and cheap to compile: the lazy product for at most `skinny_product_dim` inputs, one
/// inner product per row for that few outputs, a matrix-vector product otherwise.
template <bool Accumulate, class Dst, class Lhs, class Rhs>
void vector_product(Dst&& dst, const Lhs& lhs, const Rhs& rhs) {
  if constexpr (Lhs::ColsAtCompileTime <= skinny_product_dim) {
    assign_product<Accumulate>(dst, lhs.lazyProduct(rhs));
  } else if constexpr (Lhs::RowsAtCompileTime <= skinny_product_dim) {
    for (Index i = 0; i < lhs.rows(); ++i) assign_product<Accumulate>(dst.row(i), lhs.row(i) * rhs);
  } else {
    assign_product<Accumulate>(dst, lhs * rhs);
  }
}

/// `dst (+)= lhs * rhs` for Eigen expressions: `dst` a writable matrix or block, `lhs` and `rhs`
/// in memory (matrices, maps, blocks, transposes of them) or else evaluated into a temporary first
/// (which allocates). With `Accumulate` false, `dst` is overwritten. Batches go to `gemm`, except
/// where a layer's weight (`lhs` of compile-time size) meets one sample (`vector_product`) or has
/// at most `skinny_product_dim` columns: then the lazy product on the weight's own sizes, whose
/// sums unroll.
template <bool Accumulate, class Dst, class Lhs, class Rhs>
void product(Dst&& dst, const Lhs& lhs, const Rhs& rhs) {
  using D = std::remove_reference_t<Dst>;
  using Scalar = typename D::Scalar;
  constexpr bool weight = Lhs::RowsAtCompileTime != Eigen::Dynamic && Lhs::ColsAtCompileTime != Eigen::Dynamic;
  static_assert(viewable<D>, "product: the result must be a matrix in memory with unit inner stride");
  if constexpr (weight && Rhs::ColsAtCompileTime == 1) {
    vector_product<Accumulate>(dst, lhs, rhs);
  } else if constexpr (!viewable<Lhs>) {
    product<Accumulate>(dst, typename Lhs::PlainObject(lhs), rhs);
  } else if constexpr (!viewable<Rhs>) {
    product<Accumulate>(dst, lhs, typename Rhs::PlainObject(rhs));
  } else if constexpr (storage_order<D> == Eigen::RowMajor) {
    auto dst_t = dst.transpose();  // dst^T = rhs^T lhs^T, column-major
    product<Accumulate>(dst_t, rhs.transpose(), lhs.transpose());
  } else {
    if constexpr (weight) {
      if (rhs.cols() == 1) {
        vector_product<Accumulate>(dst.col(0), lhs, rhs.col(0));
        return;
      }
      if constexpr (Lhs::ColsAtCompileTime <= skinny_product_dim && storage_order<Lhs> == Eigen::ColMajor &&
                    storage_order<Rhs> == Eigen::ColMajor) {
        assign_product<Accumulate>(dst, lhs.lazyProduct(rhs));
        return;
      }
    }
    gemm<Scalar, storage_order<Lhs>, storage_order<Rhs>>(
        Accumulate, MatrixView<Scalar>(dst.data(), dst.rows(), dst.cols(), Eigen::OuterStride<>(dst.outerStride())),
        const_view(lhs), const_view(rhs));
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
    detail::product<true>(dw, dy.derived(), x.derived().transpose());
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
    detail::product<false>(out, weight().transpose(), dy.derived());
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
    detail::product<false>(y, weight(), x);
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
