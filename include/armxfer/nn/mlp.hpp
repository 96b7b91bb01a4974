#pragma once
/// @file
/// @brief `BasicMlp<Scalar, Activation, In, Hidden..., Out>` and `Mlp<In, Hidden..., Out>`: a
/// multilayer perceptron over one flat parameter buffer.
///
/// All parameters live in one contiguous vector (`params()`), all gradients in another
/// (`grads()`), so that Adam, gradient clipping, checkpointing and averaging are loops over one
/// array. The layers are `Dense` views into them, laid out one after the other, each as
/// `[W (Out x In, column-major), b]`.
///
/// The batched pass keeps every layer's activations in a workspace owned by the network (resized
/// only when the batch size changes), so `backward` needs only the output gradient, and a
/// forward/backward pair on a batch of unchanged size allocates no heap memory.
#include <array>
#include <armxfer/core/error.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/nn/activation.hpp>
#include <armxfer/nn/dense.hpp>
#include <cmath>
#include <cstddef>
#include <Eigen/Core>
#include <numbers>
#include <stdexcept>
#include <tuple>
#include <type_traits>
#include <utility>

namespace armxfer {

namespace detail {

/// Calls `f(std::integral_constant<std::size_t, I>{})` for I = 0, ..., N - 1, in order.
template <std::size_t N, class F>
constexpr void static_for(F&& f) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (f(std::integral_constant<std::size_t, I>{}), ...);
  }(std::make_index_sequence<N>{});
}

/// The tuple types of an MLP: its layers and its per-layer batch buffers.
template <class Scalar, class LayerSeq, class BufferSeq, int... Sizes>
struct MlpTypes;

template <class Scalar, std::size_t... L, std::size_t... B, int... Sizes>
struct MlpTypes<Scalar, std::index_sequence<L...>, std::index_sequence<B...>, Sizes...> {
  static constexpr std::array<int, sizeof...(Sizes)> sizes{Sizes...};
  using Layers = std::tuple<Dense<Scalar, sizes[L], sizes[L + 1]>...>;
  using Buffers = std::tuple<Eigen::Matrix<Scalar, sizes[B], Eigen::Dynamic>...>;
};

}  // namespace detail

/// @brief A multilayer perceptron `In -> Hidden... -> Out` with compile-time sizes.
///
/// Hidden layers apply `ActivationT`; the last layer is linear. Batches are column-wise
/// (`In x B` in, `Out x B` out). A copy is a deep copy (parameters, gradients and workspace);
/// the layer views of the copy point into the copy's own buffers.
///
/// @tparam ScalarT the floating-point type.
/// @tparam ActivationT the hidden activation (`Tanh`, `Relu`, `Identity`).
/// @tparam Sizes the layer widths `In, Hidden..., Out` (at least two, all positive).
template <class ScalarT, class ActivationT, int... Sizes>
class BasicMlp {
  static_assert(sizeof...(Sizes) >= 2, "BasicMlp needs at least two sizes: In, ..., Out");
  static_assert(((Sizes > 0) && ...), "BasicMlp: every layer size must be positive");
  static_assert(ActivationFunction<ActivationT>, "BasicMlp: not an activation tag");

  using Types = detail::MlpTypes<ScalarT, std::make_index_sequence<sizeof...(Sizes) - 1>,
                                 std::make_index_sequence<sizeof...(Sizes)>, Sizes...>;

 public:
  /// @brief The floating-point type.
  using Scalar = ScalarT;
  /// @brief The hidden activation.
  using Activation = ActivationT;

  /// @brief The layer widths `In, Hidden..., Out`.
  static constexpr std::array<int, sizeof...(Sizes)> sizes{Sizes...};
  /// @brief The number of `Dense` layers.
  static constexpr int num_layers = int(sizeof...(Sizes)) - 1;
  /// @brief The input dimension.
  static constexpr int in_dim = sizes.front();
  /// @brief The output dimension.
  static constexpr int out_dim = sizes.back();

  /// @brief The type of layer `I` (`Dense<Scalar, sizes[I], sizes[I + 1]>`).
  template <std::size_t I>
  using Layer = std::tuple_element_t<I, typename Types::Layers>;

  /// @brief The offset of layer `I`'s parameters in `params()` (`I = num_layers` gives the total).
  /// @param layer the layer index, `0 <= layer <= num_layers`.
  static constexpr Index param_offset(std::size_t layer) noexcept {
    Index offset = 0;
    for (std::size_t i = 0; i < layer; ++i) offset += Index(sizes[i]) * sizes[i + 1] + sizes[i + 1];
    return offset;
  }

  /// @brief The number of parameters (weights and biases of every layer).
  static constexpr int num_params = int(param_offset(std::size_t(num_layers)));

  /// @brief The flat parameter (or gradient) vector type.
  using ParamVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  /// @brief A mutable view of a flat buffer (it cannot be resized).
  using ParamMap = Eigen::Map<ParamVector>;
  /// @brief One input sample.
  using Input = Vector<Scalar, in_dim>;
  /// @brief One output sample.
  using Output = Vector<Scalar, out_dim>;
  /// @brief An input batch, `In x B`.
  using InputBatch = Eigen::Matrix<Scalar, in_dim, Eigen::Dynamic>;
  /// @brief An output batch, `Out x B`.
  using OutputBatch = Eigen::Matrix<Scalar, out_dim, Eigen::Dynamic>;

  /// @brief A network with all parameters and gradients zero (call `init_orthogonal`).
  BasicMlp() : params_(ParamVector::Zero(num_params)), grads_(ParamVector::Zero(num_params)) {
    bind();
  }

  /// @brief A network with orthogonal initial weights and zero biases (see `init_orthogonal`).
  /// @param rng the random stream.
  /// @param hidden_gain the gain of the hidden layers.
  /// @param output_gain the gain of the last layer.
  explicit BasicMlp(Rng& rng, Scalar hidden_gain = std::numbers::sqrt2_v<Scalar>,
                    Scalar output_gain = Scalar(1))
      : BasicMlp() {
    init_orthogonal(rng, hidden_gain, output_gain);
  }

  /// @brief A deep copy; the copy's layers view the copy's buffers.
  /// @param other the network copied.
  BasicMlp(const BasicMlp& other)
      : params_(other.params_),
        grads_(other.grads_),
        activations_(other.activations_),
        gradients_(other.gradients_),
        batch_(other.batch_) {
    bind();
  }

  /// @brief Takes over `other`'s buffers; `other` may then only be assigned to or destroyed.
  /// @param other the network moved from.
  BasicMlp(BasicMlp&& other) noexcept
      : params_(std::move(other.params_)),
        grads_(std::move(other.grads_)),
        activations_(std::move(other.activations_)),
        gradients_(std::move(other.gradients_)),
        batch_(other.batch_) {
    bind();
    other.bind();
    other.batch_ = -1;
  }

  /// @brief Deep copy assignment; the layers keep viewing this network's buffers.
  /// @param other the network copied.
  BasicMlp& operator=(const BasicMlp& other) {
    if (this != &other) {
      params_ = other.params_;
      grads_ = other.grads_;
      activations_ = other.activations_;
      gradients_ = other.gradients_;
      batch_ = other.batch_;
      bind();
    }
    return *this;
  }

  /// @brief Move assignment; `other` may then only be assigned to or destroyed.
  /// @param other the network moved from.
  BasicMlp& operator=(BasicMlp&& other) noexcept {
    if (this != &other) {
      params_ = std::move(other.params_);
      grads_ = std::move(other.grads_);
      activations_ = std::move(other.activations_);
      gradients_ = std::move(other.gradients_);
      batch_ = other.batch_;
      bind();
      other.bind();
      other.batch_ = -1;
    }
    return *this;
  }

  /// @brief Destroys the network and its buffers.
  ~BasicMlp() = default;

  /// @brief All parameters, one contiguous vector of length `num_params` (a view: assign to it,
  /// do not resize it).
  [[nodiscard]] ParamMap params() noexcept { return ParamMap(params_.data(), num_params); }
  /// @brief All parameters (read-only).
  [[nodiscard]] const ParamVector& params() const noexcept { return params_; }
  /// @brief All accumulated gradients, same layout as `params()` (a view).
  [[nodiscard]] ParamMap grads() noexcept { return ParamMap(grads_.data(), num_params); }
  /// @brief All accumulated gradients (read-only).
  [[nodiscard]] const ParamVector& grads() const noexcept { return grads_; }
  /// @brief Sets every accumulated gradient to zero.
  void zero_grad() noexcept { grads_.setZero(); }

  /// @brief Layer `I`, a `Dense` view into `params()` and `grads()`.
  template <std::size_t I>
  [[nodiscard]] Layer<I>& layer() noexcept {
    return std::get<I>(layers_);
  }
  /// @brief Layer `I` (read-only).
  template <std::size_t I>
  [[nodiscard]] const Layer<I>& layer() const noexcept {
    return std::get<I>(layers_);
  }

  /// @brief Orthogonal weights (scaled by `hidden_gain` for the hidden layers, `output_gain` for
  /// the last one) and zero biases, layer by layer from `rng` (Huang et al. 2022, "The 37
  /// implementation details of PPO": `sqrt(2)` hidden, `0.01` policy head, `1` value head).
  /// @param rng the random stream; the same state gives the same parameters.
  /// @param hidden_gain the gain of the hidden layers.
  /// @param output_gain the gain of the last layer.
  void init_orthogonal(Rng& rng, Scalar hidden_gain = std::numbers::sqrt2_v<Scalar>,
                       Scalar output_gain = Scalar(1)) {
    require(std::isfinite(static_cast<double>(hidden_gain)), "hidden_gain", hidden_gain,
            "must be finite");
    require(std::isfinite(static_cast<double>(output_gain)), "output_gain", output_gain,
            "must be finite");
    detail::static_for<num_layers>([&](auto i) {
      constexpr std::size_t I = decltype(i)::value;
      std::get<I>(layers_).init_orthogonal(rng, I + 1 < std::size_t(num_layers) ? hidden_gain : output_gain);
    });
  }

  /// @brief The batched forward pass; keeps every layer's activations for `backward`.
  ///
  /// One matrix product per layer, bias added column-wise, activation applied in place. No heap
  /// allocation unless the batch size differs from the previous call's.
  /// @param x the input batch, `In x B` (any storage order or expression).
  /// @return the output batch, `Out x B`, valid until the next batched forward.
  template <class Derived>
    requires(Derived::ColsAtCompileTime != 1)
  const OutputBatch& forward(const Eigen::MatrixBase<Derived>& x) {
    static_assert(Derived::RowsAtCompileTime == Eigen::Dynamic || Derived::RowsAtCompileTime == in_dim,
                  "BasicMlp::forward: the input batch must have in_dim rows");
    if (x.rows() != in_dim) {
      throw std::invalid_argument(concat("x.rows() = ", x.rows(), ": must equal in_dim = ", in_dim));
    }
    resize_workspace(x.cols());
    std::get<0>(activations_) = x;
    detail::static_for<num_layers>([&](auto i) {
      constexpr std::size_t I = decltype(i)::value;
      using Act = std::conditional_t<I + 1 < std::size_t(num_layers), Activation, Identity>;
      std::get<I>(layers_).template forward<Act>(std::get<I>(activations_),
                                                  std::get<I + 1>(activations_));
    });
    return output();
  }

  /// @brief The single-sample forward pass (fixed-size temporaries, no allocation, no workspace:
  /// it cannot be followed by `backward`).
  /// @param x one input, a vector of `in_dim` entries.
  /// @return the output, `out_dim` entries.
  template <class Derived>
    requires(Derived::ColsAtCompileTime == 1)
  [[nodiscard]] Output forward(const Eigen::MatrixBase<Derived>& x) const {
    return forward_one<0>(Input(x));
  }

  /// @brief The Jacobian `d forward(x) / dx` (`out_dim x in_dim`) at one input, by forward-mode
  /// differentiation through the layers (fixed-size temporaries, no allocation, no workspace).
  /// @param x one input, a vector of `in_dim` entries.
  template <class Derived>
    requires(Derived::ColsAtCompileTime == 1)
  [[nodiscard]] Eigen::Matrix<Scalar, out_dim, in_dim> jacobian(const Eigen::MatrixBase<Derived>& x) const {
    return jacobian_one<0>(Input(x), Eigen::Matrix<Scalar, in_dim, in_dim>(Eigen::Matrix<Scalar, in_dim, in_dim>::Identity()));
  }

  /// @brief The output of the last batched forward pass, `Out x B`.
  [[nodiscard]] const OutputBatch& output() const noexcept {
    return std::get<num_layers>(activations_);
  }

  /// @brief The batch size of the last batched forward pass (`-1` before the first).
  [[nodiscard]] Index batch_size() const noexcept { return batch_; }

  /// @brief The batched backward pass after `forward` on the same batch: ACCUMULATES the
  /// parameter gradients into `grads()` and returns the input gradient.
  ///
  /// No heap allocation unless the batch size changed. Chain networks by passing the returned
  /// input gradient of one as the output gradient of the network that fed it.
  /// @param d_out the gradient of the loss with respect to the output, `Out x B`.
  /// @return the gradient of the loss with respect to the input, `In x B`, valid until the next
  ///         backward pass.
  template <class Derived>
  const InputBatch& backward(const Eigen::MatrixBase<Derived>& d_out) {
    return backward_pass<Pass::full>(d_out);
  }

  /// @brief The parameter gradients alone, after `forward` on the same batch: `backward` without
  /// the first layer's input gradient, for a network whose input is data (PPO's actor and
  /// critic). `grads()` gets the same values as from `backward`, bit for bit; `input_grad()` is
  /// left stale.
  /// @param d_out the gradient of the loss with respect to the output, `Out x B`.
  template <class Derived>
  void backward_params(const Eigen::MatrixBase<Derived>& d_out) {
    backward_pass<Pass::params>(d_out);
  }

  /// @brief The input gradient alone, after `forward` on the same batch: `backward` without the
  /// parameter gradients (`grads()` is left as it is), for a frozen network inside a chain. The
  /// result equals `backward`'s bit for bit, at about half the cost.
  /// @param d_out the gradient of the loss with respect to the output, `Out x B`.
  /// @return the gradient of the loss with respect to the input, `In x B`, valid until the next
  ///         backward pass.
  template <class Derived>
  const InputBatch& backward_input(const Eigen::MatrixBase<Derived>& d_out) {
    return backward_pass<Pass::input>(d_out);
  }

  /// @brief The input gradient of the last backward pass, `In x B`.
  [[nodiscard]] const InputBatch& input_grad() const noexcept { return std::get<0>(gradients_); }

 private:
  // What a backward pass computes: parameter and input gradients (`backward`), the input
  // gradient alone (`backward_input`), or the parameter gradients alone (`backward_params`).
  enum class Pass { full, input, params };

  template <Pass P, class Derived>
  const InputBatch& backward_pass(const Eigen::MatrixBase<Derived>& d_out) {
    static_assert(Derived::RowsAtCompileTime == Eigen::Dynamic || Derived::RowsAtCompileTime == out_dim,
                  "BasicMlp::backward: the output gradient must have out_dim rows");
    if (d_out.rows() != out_dim || d_out.cols() != batch_) {
      throw std::invalid_argument(concat("d_out is ", d_out.rows(), " x ", d_out.cols(),
                                         ": must be out_dim x B = ", out_dim, " x ", batch_,
                                         " (the last forward's batch)"));
    }
    std::get<num_layers>(gradients_) = d_out;
    detail::static_for<num_layers>([&](auto r) {
      constexpr std::size_t I = std::size_t(num_layers) - 1 - decltype(r)::value;
      auto& delta = std::get<I + 1>(gradients_);  // dL/d(output of layer I), in place -> dL/dz
      const auto& y = std::get<I + 1>(activations_);
      const auto& x = std::get<I>(activations_);
      auto& dx = std::get<I>(gradients_);
      detail::for_each_chunk(batch_, [&](Index j0, Index nb) {  // one chunk stays in cache
        auto d = delta.middleCols(j0, nb);
        if constexpr (I + 1 < std::size_t(num_layers)) Activation::backward(y.middleCols(j0, nb), d);
        if constexpr (P == Pass::input) std::get<I>(layers_).input_grad(d, dx.middleCols(j0, nb));
        else if constexpr (P == Pass::params && I == 0) std::get<I>(layers_).accumulate_grads(x.middleCols(j0, nb), d);
        else std::get<I>(layers_).backward(x.middleCols(j0, nb), d, dx.middleCols(j0, nb));
      });
    });
    return std::get<0>(gradients_);
  }

  template <std::size_t I, int N>
  [[nodiscard]] Output forward_one(const Vector<Scalar, N>& h) const {
    if constexpr (I == std::size_t(num_layers)) {
      return h;
    } else {
      using Act = std::conditional_t<I + 1 < std::size_t(num_layers), Activation, Identity>;
      Vector<Scalar, sizes[I + 1]> next;
      std::get<I>(layers_).template forward<Act>(h, next);
      return forward_one<I + 1>(next);
    }
  }

  // Layer I onwards of `jacobian`: `h` is layer I's input, `J` its derivative in the network's input.
  template <std::size_t I, int N>
  [[nodiscard]] Eigen::Matrix<Scalar, out_dim, in_dim> jacobian_one(const Vector<Scalar, N>& h,
                                                                    const Eigen::Matrix<Scalar, N, in_dim>& J) const {
    if constexpr (I == std::size_t(num_layers)) {
      return J;
    } else {
      using Act = std::conditional_t<I + 1 < std::size_t(num_layers), Activation, Identity>;
      constexpr int W = sizes[I + 1];
      Vector<Scalar, W> next;
      std::get<I>(layers_).template forward<Act>(h, next);
      Vector<Scalar, W> slope = Vector<Scalar, W>::Ones();  // f'(z) from the activation's output
      Act::backward(next, slope);
      const Eigen::Matrix<Scalar, W, in_dim> G = slope.asDiagonal() * (std::get<I>(layers_).weight() * J);
      return jacobian_one<I + 1>(next, G);
    }
  }

  void resize_workspace(Index batch) {
    if (batch == batch_) return;
    detail::static_for<num_layers + 1>([&](auto i) {
      constexpr std::size_t I = decltype(i)::value;
      std::get<I>(activations_).resize(sizes[I], batch);
      std::get<I>(gradients_).resize(sizes[I], batch);
    });
    batch_ = batch;
  }

  void bind() noexcept {
    Scalar* p = params_.size() == num_params ? params_.data() : nullptr;
    Scalar* g = grads_.size() == num_params ? grads_.data() : nullptr;
    detail::static_for<num_layers>([&](auto i) {
      constexpr std::size_t I = decltype(i)::value;
      constexpr Index offset = param_offset(I);
      std::get<I>(layers_).rebind(p ? p + offset : nullptr, g ? g + offset : nullptr);
    });
  }

  ParamVector params_;
  ParamVector grads_;
  typename Types::Layers layers_{};
  typename Types::Buffers activations_{};  // a_0 = x, a_1, ..., a_L = output
  typename Types::Buffers gradients_{};    // dL/da_0 (returned), ..., dL/da_L = d_out
  Index batch_ = -1;
};

/// @brief The default network: float, tanh hidden layers (`Mlp<In, Hidden..., Out>`).
template <int... Sizes>
using Mlp = BasicMlp<float, Tanh, Sizes...>;

}  // namespace armxfer
