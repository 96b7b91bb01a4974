#pragma once
/// @file
/// @brief The UNN policy network (see transfer/unn.hpp for the architecture, freezing and the
/// critic): the `UnnModule` concept, `UnnNet<Encoder, TaskModule, Decoder, Dof, TaskDim>`
/// (`encoder -> task module -> decoder` over one flat parameter buffer `[encoder | task module |
/// decoder]`, a `DifferentiableNet` on column-wise batches, input `Dof + TaskDim` entries: the
/// joint block `q / pi` then the task block; output `Dof` joint increments), the default network
/// `StandardUnn`, and the `UnnNetwork` concept. Disagreeing module sizes do not compile
/// (unn/size_checks.hpp).
#include <armxfer/core/error.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/nn/activation.hpp>
#include <armxfer/nn/mlp.hpp>
#include <armxfer/rl/gaussian_policy.hpp>
#include <armxfer/transfer/unn/concepts.hpp>
#include <armxfer/transfer/unn/size_checks.hpp>

#include <Eigen/Core>
#include <array>
#include <concepts>
#include <cstddef>
#include <numbers>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace armxfer {

/// @brief A Universal Notice Network policy network: `encoder -> task module -> decoder` over
/// one flat parameter buffer (see the description of transfer/unn.hpp).
///
/// Batches are column-wise (`in_dim x B` in, `out_dim x B` out); the batched pass keeps every
/// module's activations for `backward`, and a forward/backward pair on a batch of unchanged size
/// allocates no heap memory. A copy is a deep copy (parameters, gradients, workspace, freeze
/// flags); the copy's modules view the copy's buffer.
///
/// @tparam Encoder the encoder, `Dof -> L` (a `UnnModule`, e.g. `BasicMlp<S, Tanh, Dof, 64, L>`).
/// @tparam TaskModule the shared task module, `L + TaskDim -> L'`.
/// @tparam Decoder the decoder, `L' + Dof -> Dof` (or `L' -> Dof`).
/// @tparam Dof the arm's joints (the joint block, and the action size).
/// @tparam TaskDim the task block's size (`Task<Reach>::task_dim`, `Task<Push>::task_dim`).
/// @tparam LatentActivation applied to the encoder's and the task module's outputs (`Tanh`).
template <UnnModule Encoder, UnnModule TaskModule, UnnModule Decoder, int Dof, int TaskDim,
          class LatentActivation = Tanh>
class UnnNet {
  static_assert(std::is_same_v<typename Encoder::Scalar, typename TaskModule::Scalar> &&
                    std::is_same_v<typename Encoder::Scalar, typename Decoder::Scalar>,
                "UnnNet: the encoder, the task module and the decoder must have the same Scalar type");
  static_assert(Dof > 0 && TaskDim > 0, "UnnNet: Dof and TaskDim must be positive");
  static_assert(ActivationFunction<LatentActivation>, "UnnNet: LatentActivation is not an activation tag");
  static_assert(detail::SizesAgreeUnnEncoderInDimVsDof<Encoder::in_dim, Dof>::value);
  static_assert(
      detail::SizesAgreeUnnTaskModuleInDimVsLatentPlusTaskDim<TaskModule::in_dim, Encoder::out_dim + TaskDim>::value);
  static_assert(
      detail::SizesAgreeUnnDecoderInDimVsTaskLatentOrTaskLatentPlusDof<Decoder::in_dim, TaskModule::out_dim, Dof>::value);
  static_assert(detail::SizesAgreeUnnDecoderOutDimVsDof<Decoder::out_dim, Dof>::value);

 public:
  /// @brief The floating-point type.
  using Scalar = typename Encoder::Scalar;
  /// @brief The encoder type.
  using encoder_type = Encoder;
  /// @brief The task module type.
  using task_module_type = TaskModule;
  /// @brief The decoder type.
  using decoder_type = Decoder;
  /// @brief The activation applied to the encoder's and the task module's outputs.
  using latent_activation = LatentActivation;

  /// @brief The arm's joints.
  static constexpr int dof = Dof;
  /// @brief The task block's size.
  static constexpr int task_dim = TaskDim;
  /// @brief The input (observation) size, `Dof + TaskDim`.
  static constexpr int in_dim = Dof + TaskDim;
  /// @brief The output (action) size, `Dof`.
  static constexpr int out_dim = Dof;
  /// @brief The encoder's latent size `L`.
  static constexpr int latent_dim = Encoder::out_dim;
  /// @brief The task module's output size `L'`.
  static constexpr int task_latent_dim = TaskModule::out_dim;
  /// @brief Whether the decoder reads `[z', q]` (true) or `z'` alone (false).
  static constexpr bool decoder_sees_joints = Decoder::in_dim == task_latent_dim + Dof;

  /// @brief The encoder's number of parameters.
  static constexpr int num_encoder_params = Encoder::num_params;
  /// @brief The task module's number of parameters.
  static constexpr int num_task_module_params = TaskModule::num_params;
  /// @brief The decoder's number of parameters.
  static constexpr int num_decoder_params = Decoder::num_params;
  /// @brief The number of parameters of the whole network.
  static constexpr int num_params = num_encoder_params + num_task_module_params + num_decoder_params;
  /// @brief Offset of the encoder's parameters in `params()`.
  static constexpr Index encoder_offset = 0;
  /// @brief Offset of the task module's parameters in `params()`.
  static constexpr Index task_module_offset = num_encoder_params;
  /// @brief Offset of the decoder's parameters in `params()`.
  static constexpr Index decoder_offset = Index(num_encoder_params) + num_task_module_params;

  /// @brief The flat parameter (or gradient) vector type.
  using ParamVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  /// @brief A mutable view of a flat buffer or of a module's segment of it (cannot be resized).
  using ParamMap = Eigen::Map<ParamVector>;
  /// @brief A read-only view of a module's segment.
  using ConstParamMap = Eigen::Map<const ParamVector>;
  /// @brief One input sample (an observation).
  using Input = Vector<Scalar, in_dim>;
  /// @brief One output sample (an action mean).
  using Output = Vector<Scalar, out_dim>;
  /// @brief One joint block.
  using Joints = Vector<Scalar, Dof>;
  /// @brief One latent vector `z`.
  using Latent = Vector<Scalar, latent_dim>;
  /// @brief An input batch, `in_dim x B`.
  using InputBatch = Eigen::Matrix<Scalar, in_dim, Eigen::Dynamic>;
  /// @brief An output batch, `out_dim x B`.
  using OutputBatch = Eigen::Matrix<Scalar, out_dim, Eigen::Dynamic>;
  /// @brief A latent batch, `latent_dim x B`.
  using LatentBatch = Eigen::Matrix<Scalar, latent_dim, Eigen::Dynamic>;

  /// @brief A network with all parameters and gradients zero and nothing frozen (call
  /// `init_orthogonal`).
  UnnNet() : params_(ParamVector::Zero(num_params)), grads_(ParamVector::Zero(num_params)) { bind(); }

  /// @brief A network with orthogonal initial weights (see `init_orthogonal`).
  /// @param rng the random stream.
  /// @param hidden_gain the gain of every layer but the decoder's last.
  /// @param output_gain the gain of the decoder's last layer.
  explicit UnnNet(Rng& rng, Scalar hidden_gain = std::numbers::sqrt2_v<Scalar>, Scalar output_gain = Scalar(1))
      : UnnNet() {
    init_orthogonal(rng, hidden_gain, output_gain);
  }

  /// @brief A deep copy; the copy's modules view the copy's buffer.
  /// @param other the network copied.
  UnnNet(const UnnNet& other)
      : params_(other.params_),
        grads_(other.grads_),
        enc_(other.enc_),
        task_(other.task_),
        dec_(other.dec_),
        tin_(other.tin_),
        din_(other.din_),
        gz_(other.gz_),
        gz2_(other.gz2_),
        dx_(other.dx_),
        batch_(other.batch_),
        frozen_(other.frozen_) {
    bind();
  }

  /// @brief Takes over `other`'s buffers; `other` may then only be assigned to or destroyed.
  /// @param other the network moved from.
  UnnNet(UnnNet&& other) noexcept
      : params_(std::move(other.params_)),
        grads_(std::move(other.grads_)),
        enc_(std::move(other.enc_)),
        task_(std::move(other.task_)),
        dec_(std::move(other.dec_)),
        tin_(std::move(other.tin_)),
        din_(std::move(other.din_)),
        gz_(std::move(other.gz_)),
        gz2_(std::move(other.gz2_)),
        dx_(std::move(other.dx_)),
        batch_(other.batch_),
        frozen_(other.frozen_) {
    bind();
    other.bind();
    other.batch_ = -1;
  }

  /// @brief Deep copy assignment; the modules keep viewing this network's buffer.
  /// @param other the network copied.
  UnnNet& operator=(const UnnNet& other) {
    if (this != &other) {
      params_ = other.params_;
      grads_ = other.grads_;
      enc_ = other.enc_;
      task_ = other.task_;
      dec_ = other.dec_;
      tin_ = other.tin_;
      din_ = other.din_;
      gz_ = other.gz_;
      gz2_ = other.gz2_;
      dx_ = other.dx_;
      batch_ = other.batch_;
      frozen_ = other.frozen_;
      bind();
    }
    return *this;
  }

  /// @brief Move assignment; `other` may then only be assigned to or destroyed.
  /// @param other the network moved from.
  UnnNet& operator=(UnnNet&& other) noexcept {
    if (this != &other) {
      params_ = std::move(other.params_);
      grads_ = std::move(other.grads_);
      enc_ = std::move(other.enc_);
      task_ = std::move(other.task_);
      dec_ = std::move(other.dec_);
      tin_ = std::move(other.tin_);
      din_ = std::move(other.din_);
      gz_ = std::move(other.gz_);
      gz2_ = std::move(other.gz2_);
      dx_ = std::move(other.dx_);
      batch_ = other.batch_;
      frozen_ = other.frozen_;
      bind();
      other.bind();
      other.batch_ = -1;
    }
    return *this;
  }

  /// @brief Destroys the network and its buffers.
  ~UnnNet() = default;

  // ---- parameters ---------------------------------------------------------------------------

  /// @brief All parameters `[encoder | task module | decoder]`, one contiguous vector of
  /// `num_params` entries (a view: assign to it, do not resize it).
  [[nodiscard]] ParamMap params() noexcept { return ParamMap(params_.data(), num_params); }
  /// @brief All parameters (read-only).
  [[nodiscard]] const ParamVector& params() const noexcept { return params_; }
  /// @brief All accumulated gradients, same layout as `params()` (a view).
  [[nodiscard]] ParamMap grads() noexcept { return ParamMap(grads_.data(), num_params); }
  /// @brief All accumulated gradients (read-only).
  [[nodiscard]] const ParamVector& grads() const noexcept { return grads_; }
  /// @brief Sets every accumulated gradient to zero.
  void zero_grad() noexcept { grads_.setZero(); }

  /// @brief The encoder's parameters, a view of its segment of `params()`.
  [[nodiscard]] ParamMap encoder_params() noexcept { return segment(params_, encoder_offset, num_encoder_params); }
  /// @brief The encoder's parameters (read-only).
  [[nodiscard]] ConstParamMap encoder_params() const noexcept {
    return csegment(params_, encoder_offset, num_encoder_params);
  }
  /// @brief The task module's parameters, a view of its segment of `params()`.
  [[nodiscard]] ParamMap task_module_params() noexcept {
    return segment(params_, task_module_offset, num_task_module_params);
  }
  /// @brief The task module's parameters (read-only).
  [[nodiscard]] ConstParamMap task_module_params() const noexcept {
    return csegment(params_, task_module_offset, num_task_module_params);
  }
  /// @brief The decoder's parameters, a view of its segment of `params()`.
  [[nodiscard]] ParamMap decoder_params() noexcept { return segment(params_, decoder_offset, num_decoder_params); }
  /// @brief The decoder's parameters (read-only).
  [[nodiscard]] ConstParamMap decoder_params() const noexcept {
    return csegment(params_, decoder_offset, num_decoder_params);
  }
  /// @brief The encoder's accumulated gradient (read-only view of its segment of `grads()`).
  [[nodiscard]] ConstParamMap encoder_grads() const noexcept {
    return csegment(grads_, encoder_offset, num_encoder_params);
  }
  /// @brief The task module's accumulated gradient (read-only view).
  [[nodiscard]] ConstParamMap task_module_grads() const noexcept {
    return csegment(grads_, task_module_offset, num_task_module_params);
  }
  /// @brief The decoder's accumulated gradient (read-only view).
  [[nodiscard]] ConstParamMap decoder_grads() const noexcept {
    return csegment(grads_, decoder_offset, num_decoder_params);
  }

  // ---- freezing -----------------------------------------------------------------------------

  /// @brief Freezes (or unfreezes) the encoder: `backward` leaves its gradient zero.
  /// @param frozen true to freeze.
  void freeze_encoder(bool frozen = true) noexcept { frozen_[0] = frozen; }
  /// @brief Freezes (or unfreezes) the task module: `backward` leaves its gradient zero (the
  /// gradient still flows through it to the encoder).
  /// @param frozen true to freeze.
  void freeze_task_module(bool frozen = true) noexcept { frozen_[1] = frozen; }
  /// @brief Freezes (or unfreezes) the decoder: `backward` leaves its gradient zero.
  /// @param frozen true to freeze.
  void freeze_decoder(bool frozen = true) noexcept { frozen_[2] = frozen; }
  /// @brief Whether the encoder is frozen.
  [[nodiscard]] bool encoder_frozen() const noexcept { return frozen_[0]; }
  /// @brief Whether the task module is frozen.
  [[nodiscard]] bool task_module_frozen() const noexcept { return frozen_[1]; }
  /// @brief Whether the decoder is frozen.
  [[nodiscard]] bool decoder_frozen() const noexcept { return frozen_[2]; }

  // ---- initialisation -----------------------------------------------------------------------

  /// @brief Orthogonal weights and zero biases for the three modules, in the order encoder,
  /// task module, decoder, from `rng` (ignores the freeze flags). PPO's fresh policy calls it
  /// with `(sqrt(2), 0.01)`.
  /// @param rng the random stream; the same state gives the same parameters.
  /// @param hidden_gain the gain of every layer but the decoder's last (the encoder's and the
  ///        task module's last layers feed the latent activation, so they count as hidden).
  /// @param output_gain the gain of the decoder's last layer.
  void init_orthogonal(Rng& rng, Scalar hidden_gain = std::numbers::sqrt2_v<Scalar>, Scalar output_gain = Scalar(1)) {
    init_encoder(rng, hidden_gain);
    init_task_module(rng, hidden_gain);
    init_decoder(rng, hidden_gain, output_gain);
  }
  /// @brief Orthogonal weights (all layers scaled by `gain`) and zero biases for the encoder.
  /// @param rng the random stream.
  /// @param gain the gain of every encoder layer.
  void init_encoder(Rng& rng, Scalar gain = std::numbers::sqrt2_v<Scalar>) { enc_.init_orthogonal(rng, gain, gain); }
  /// @brief Orthogonal weights (all layers scaled by `gain`) and zero biases for the task module.
  /// @param rng the random stream.
  /// @param gain the gain of every task-module layer.
  void init_task_module(Rng& rng, Scalar gain = std::numbers::sqrt2_v<Scalar>) {
    task_.init_orthogonal(rng, gain, gain);
  }
  /// @brief Orthogonal weights and zero biases for the decoder.
  /// @param rng the random stream.
  /// @param hidden_gain the gain of the decoder's hidden layers.
  /// @param output_gain the gain of its last layer (0.01 for a policy head).
  void init_decoder(Rng& rng, Scalar hidden_gain = std::numbers::sqrt2_v<Scalar>, Scalar output_gain = Scalar(1)) {
    dec_.init_orthogonal(rng, hidden_gain, output_gain);
  }

  // ---- passes -------------------------------------------------------------------------------

  /// @brief The batched forward pass; keeps every module's activations for `backward`.
  ///
  /// No heap allocation unless the batch size differs from the previous call's.
  /// @param x the input batch, `in_dim x B` (any storage order or expression).
  /// @return the output batch (action means), `out_dim x B`, valid until the next batched forward.
  template <class Derived>
    requires(Derived::ColsAtCompileTime != 1)
  const OutputBatch& forward(const Eigen::MatrixBase<Derived>& x) {
    static_assert(Derived::RowsAtCompileTime == Eigen::Dynamic || Derived::RowsAtCompileTime == in_dim,
                  "UnnNet::forward: the input batch must have in_dim rows");
    if (x.rows() != in_dim) throw std::invalid_argument(concat("x.rows() = ", x.rows(), ": must equal in_dim = ", in_dim));
    resize_workspace(x.cols());
    tin_.template topRows<latent_dim>() = enc_.forward(x.template topRows<Dof>());
    LatentActivation::forward(tin_.template topRows<latent_dim>());
    tin_.template bottomRows<TaskDim>() = x.template bottomRows<TaskDim>();
    din_.template topRows<task_latent_dim>() = task_.forward(tin_);
    LatentActivation::forward(din_.template topRows<task_latent_dim>());
    if constexpr (decoder_sees_joints) din_.template bottomRows<Dof>() = x.template topRows<Dof>();
    static_assert(std::is_same_v<std::remove_cvref_t<decltype(dec_.forward(din_))>, OutputBatch>,
                  "UnnNet: the decoder's batched forward must return an out_dim x Dynamic matrix");
    return dec_.forward(din_);
  }

  /// @brief The single-sample forward pass (fixed-size temporaries, no allocation, no workspace:
  /// it cannot be followed by `backward`).
  /// @param x one input, `in_dim` entries.
  /// @return the output, `out_dim` entries.
  template <class Derived>
    requires(Derived::ColsAtCompileTime == 1)
  [[nodiscard]] Output forward(const Eigen::MatrixBase<Derived>& x) const {
    const Input in(x);
    Vector<Scalar, TaskModule::in_dim> t;
    t.template head<latent_dim>() = encode(Joints(in.template head<Dof>()));
    t.template tail<TaskDim>() = in.template tail<TaskDim>();
    Vector<Scalar, Decoder::in_dim> d;
    d.template head<task_latent_dim>() = task_.forward(t);
    LatentActivation::forward(d.template head<task_latent_dim>());
    if constexpr (decoder_sees_joints) d.template tail<Dof>() = in.template head<Dof>();
    return dec_.forward(d);
  }

  /// @brief The latent `z = phi(E(q))` of one joint block (no allocation).
  /// @param q the joint block (as the network sees it, i.e. after the policy's normaliser).
  [[nodiscard]] Latent encode(const Joints& q) const {
    Latent z = enc_.forward(q);
    LatentActivation::forward(z);
    return z;
  }

  /// @brief The output of the last batched forward pass, `out_dim x B`.
  [[nodiscard]] const OutputBatch& output() const noexcept { return dec_.output(); }
  /// @brief The latents `z` of the last batched forward pass, `latent_dim x B`.
  [[nodiscard]] auto latent() const noexcept { return tin_.template topRows<latent_dim>(); }
  /// @brief The batch size of the last batched forward pass (`-1` before the first).
  [[nodiscard]] Index batch_size() const noexcept { return batch_; }

  /// @brief The batched backward pass after `forward` on the same batch: ACCUMULATES the
  /// parameter gradients of the modules that are not frozen (a frozen module's segment of
  /// `grads()` is set to zero) and returns the input gradient.
  /// @param d_out the gradient of the loss with respect to the output, `out_dim x B`.
  /// @return the gradient with respect to the input, `in_dim x B`, valid until the next backward.
  template <class Derived>
  const InputBatch& backward(const Eigen::MatrixBase<Derived>& d_out) {
    backward_impl<true>(d_out, static_cast<const LatentBatch*>(nullptr));
    return dx_;
  }

  /// @brief `backward` without the input gradient (`input_grad()` is left stale): the same
  /// parameter gradients, bit for bit, skipping every pass that only the input gradient needs
  /// (with the encoder and decoder frozen, as on source Push, about half the work).
  /// @param d_out the gradient of the loss with respect to the output, `out_dim x B`.
  template <class Derived>
  void backward_params(const Eigen::MatrixBase<Derived>& d_out) {
    backward_impl<false>(d_out, static_cast<const LatentBatch*>(nullptr));
  }

  /// @brief `backward` for a loss that also depends on the latents `z` (`latent()`): `d_latent`
  /// is added to the gradient reaching `z` from the task module (used by `align_unn`).
  /// @param d_out the gradient with respect to the output, `out_dim x B`.
  /// @param d_latent the gradient with respect to `latent()`, `latent_dim x B`.
  /// @return the gradient with respect to the input, `in_dim x B`.
  template <class DerivedO, class DerivedL>
  const InputBatch& backward(const Eigen::MatrixBase<DerivedO>& d_out, const Eigen::MatrixBase<DerivedL>& d_latent) {
    if (d_latent.rows() != latent_dim || d_latent.cols() != batch_)
      throw std::invalid_argument(concat("UnnNet::backward: d_latent is ", d_latent.rows(), " x ", d_latent.cols(),
                                         ": must be latent_dim x B = ", latent_dim, " x ", batch_));
    backward_impl<true>(d_out, &d_latent);
    return dx_;
  }

  /// @brief The input gradient of the last backward pass, `in_dim x B`.
  [[nodiscard]] const InputBatch& input_grad() const noexcept { return dx_; }

 private:
  static ParamMap segment(ParamVector& v, Index offset, Index n) noexcept { return ParamMap(v.data() + offset, n); }
  static ConstParamMap csegment(const ParamVector& v, Index offset, Index n) noexcept {
    return ConstParamMap(v.data() + offset, n);
  }

  // One module's backward pass: its parameter gradients unless `frozen`, its input gradient
  // only when `need_input` (then returned; otherwise nullptr).
  template <class M, class G>
  static auto module_backward(M& m, const G& g, bool frozen, bool need_input) {
    using Result = std::remove_cvref_t<decltype(m.backward(g))>;
    const Result* dx = nullptr;
    if (need_input) dx = frozen ? &armxfer::backward_input(m, g) : &m.backward(g);
    else if (!frozen) armxfer::backward_params(m, g);
    return dx;
  }

  // The backward pass; the input gradient (into dx_) only when `NeedInput`. A module's input
  // gradient is computed only where something upstream uses it (a module that trains, or dx_),
  // so a frozen encoder costs nothing and a frozen decoder only its input gradient. The
  // gradients that are computed are the same, bit for bit, whatever is skipped.
  template <bool NeedInput, class DerivedO, class L>
  void backward_impl(const Eigen::MatrixBase<DerivedO>& d_out, const L* d_latent) {
    static_assert(DerivedO::RowsAtCompileTime == Eigen::Dynamic || DerivedO::RowsAtCompileTime == out_dim,
                  "UnnNet::backward: the output gradient must have out_dim rows");
    if (d_out.rows() != out_dim || d_out.cols() != batch_)
      throw std::invalid_argument(concat("d_out is ", d_out.rows(), " x ", d_out.cols(), ": must be out_dim x B = ",
                                         out_dim, " x ", batch_, " (the last forward's batch)"));
    const bool need_latent_grad = NeedInput || !frozen_[0];         // dL/dz: the encoder or dx_
    const bool need_task_latent_grad = need_latent_grad || !frozen_[1];  // dL/dz': the task module or above
    const auto* dd = module_backward(dec_, d_out, frozen_[2], need_task_latent_grad);
    if (dd) {
      gz2_ = dd->template topRows<task_latent_dim>();
      LatentActivation::backward(din_.template topRows<task_latent_dim>(), gz2_);
      const auto* dt = module_backward(task_, gz2_, frozen_[1], need_latent_grad);
      if (dt) {
        gz_ = dt->template topRows<latent_dim>();
        if (d_latent) gz_ += *d_latent;
        LatentActivation::backward(tin_.template topRows<latent_dim>(), gz_);
        [[maybe_unused]] const auto* de = module_backward(enc_, gz_, frozen_[0], NeedInput);
        if constexpr (NeedInput) {
          dx_.template topRows<Dof>() = *de;
          if constexpr (decoder_sees_joints) dx_.template topRows<Dof>() += dd->template bottomRows<Dof>();
          dx_.template bottomRows<TaskDim>() = dt->template bottomRows<TaskDim>();
        }
      }
    }
    if (frozen_[0]) segment(grads_, encoder_offset, num_encoder_params).setZero();
    if (frozen_[1]) segment(grads_, task_module_offset, num_task_module_params).setZero();
    if (frozen_[2]) segment(grads_, decoder_offset, num_decoder_params).setZero();
  }

  template <class M>
  static void rebind_module(M& m, Scalar* p, Scalar* g) noexcept {
    detail::static_for<std::size_t(M::num_layers)>([&](auto i) {
      constexpr std::size_t I = decltype(i)::value;
      constexpr Index offset = M::param_offset(I);
      m.template layer<I>().rebind(p ? p + offset : nullptr, g ? g + offset : nullptr);
    });
  }

  void bind() noexcept {
    Scalar* p = params_.size() == num_params ? params_.data() : nullptr;
    Scalar* g = grads_.size() == num_params ? grads_.data() : nullptr;
    rebind_module(enc_, p ? p + encoder_offset : nullptr, g ? g + encoder_offset : nullptr);
    rebind_module(task_, p ? p + task_module_offset : nullptr, g ? g + task_module_offset : nullptr);
    rebind_module(dec_, p ? p + decoder_offset : nullptr, g ? g + decoder_offset : nullptr);
  }

  void resize_workspace(Index batch) {
    if (batch == batch_) return;
    tin_.resize(TaskModule::in_dim, batch);
    din_.resize(Decoder::in_dim, batch);
    gz_.resize(latent_dim, batch);
    gz2_.resize(task_latent_dim, batch);
    dx_.resize(in_dim, batch);
    batch_ = batch;
  }

  ParamVector params_;
  ParamVector grads_;
  Encoder enc_;
  TaskModule task_;
  Decoder dec_;
  Eigen::Matrix<Scalar, TaskModule::in_dim, Eigen::Dynamic> tin_;  // [z | task block]
  Eigen::Matrix<Scalar, Decoder::in_dim, Eigen::Dynamic> din_;     // [z' | q] (or z')
  LatentBatch gz_;                                                 // dL/dz, then dL/d(E(q))
  Eigen::Matrix<Scalar, task_latent_dim, Eigen::Dynamic> gz2_;     // dL/dz', then dL/d(T(.))
  InputBatch dx_;
  Index batch_ = -1;
  std::array<bool, 3> frozen_{false, false, false};  // encoder, task module, decoder
};

/// @brief The standard UNN: encoder `Dof -> Hidden -> Latent`, task module
/// `Latent + TaskDim -> Hidden -> Latent`, decoder `Latent + Dof -> Hidden -> Dof`, tanh hidden
/// layers and tanh latents.
/// @tparam Dof the arm's joints.
/// @tparam TaskDim the task block's size.
/// @tparam Latent the latent size of both `z` and `z'`.
/// @tparam Hidden the hidden width of every module.
/// @tparam Scalar the floating-point type.
template <int Dof, int TaskDim, int Latent = 32, int Hidden = 64, class Scalar = float>
using StandardUnn = UnnNet<BasicMlp<Scalar, Tanh, Dof, Hidden, Latent>,
                           BasicMlp<Scalar, Tanh, Latent + TaskDim, Hidden, Latent>,
                           BasicMlp<Scalar, Tanh, Latent + Dof, Hidden, Dof>, Dof, TaskDim>;

}  // namespace armxfer
