#pragma once
/// @file
/// @brief The Universal Notice Network baseline (Mounsif et al. 2019, "Universal Notice Network:
/// Transferable Knowledge Among Agents"): a modular policy network
/// `encoder_i -> shared task module -> decoder_i`, its transfer to another arm (copy the task
/// module, fresh robot-specific modules, task module frozen), and the latent-space alignment of
/// LS-UNN (Mounsif et al. 2020) on aligned trajectory pairs (`align_unn`).
///
/// ## The network (`UnnNet`)
/// An observation is the joint block `q / pi` (`Dof` entries) followed by the task block
/// (`TaskDim` entries: end effector, target, ball, ..., the same physical quantities for every
/// arm). With `phi` the latent activation (`Tanh` by default):
/// - **encoder** (robot-specific): `z = phi(E(q))`, `Dof -> L`;
/// - **task module** (shared, morphology-independent): `z' = phi(T([z, task]))`, `L + TaskDim -> L'`;
/// - **decoder** (robot-specific): `mu = D([z', q])`, `L' + Dof -> Dof` joint increments (the
///   action mean of a `GaussianPolicy`). The decoder sees the joints again because a redundant
///   arm's joint increments for one task-space intent depend on its configuration; a decoder whose
///   input is `L'` alone (`latent' only`) is also accepted, chosen by its `in_dim` at compile time
///   (`UnnNet::decoder_sees_joints`).
///
/// The three modules are `BasicMlp`s (any type with `BasicMlp`'s layer interface, `UnnModule`),
/// but their parameters live in ONE flat buffer owned by the `UnnNet`, `[encoder | task module |
/// decoder]` (`params()`, `grads()`, the layout PPO, Adam and checkpoints expect): each module's
/// `Dense` layers are views into it (rebound on every copy and move). The modules' own buffers
/// are not used, so the modules are not exposed; use the segment views (`encoder_params()`,
/// `task_module_params()`, `decoder_params()`) and `encode`.
///
/// `UnnNet` models `DifferentiableNet`, so `GaussianPolicy<UnnNet<...>>` is trained by the
/// unchanged `PPO<Policy, Critic>`.
///
/// ## Freezing
/// `freeze_task_module(true)` (also `freeze_encoder`, `freeze_decoder`): `backward` still
/// propagates the gradient THROUGH a frozen module (to the encoder and to the returned input
/// gradient) but sets the frozen module's parameter gradient to zero. With PPO this leaves the
/// frozen parameters bit-identical: PPO sums the workers' (zero) gradients, the global-norm clip
/// only scales them (zero stays zero), and `Adam` has no weight decay, so with `m = v = 0` its
/// update of a zero-gradient entry is `lr * 0 / (0 + eps) = 0`. The one way a frozen entry can
/// still move is an Adam state with nonzero moments for it (an optimiser that trained the module
/// before it was frozen): start a fresh optimiser (a new `PPO`) after freezing. Freezing is a flag
/// of the network object: it is copied with it (so PPO's per-chunk worker copies honour it) but
/// it is not part of `params()`, so it is not stored in checkpoints; set it again after loading.
///
/// ## Value function
/// A UNN is a policy architecture; the critic is PPO's default, a plain
/// `BasicMlp<Scalar, Tanh, obs_dim, 64, 64, 1>` on the full observation, and it is trained from
/// scratch on the target arm (a fresh `PPO(config, policy)` makes a fresh critic): a value
/// function is specific to the arm's dynamics and is not transferred.
///
/// ## Compile-time checks
/// A composition whose sizes disagree does not compile; the `static_assert`s sit in
/// `detail::SizesAgreeUnn...<Got, Expected>` class templates, so the diagnostic prints both sizes.
#include <armxfer/core/error.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/env/task.hpp>
#include <armxfer/nn/activation.hpp>
#include <armxfer/nn/adam.hpp>
#include <armxfer/nn/mlp.hpp>
#include <armxfer/rl/gaussian_policy.hpp>
#include <armxfer/transfer/aligned.hpp>
#include <armxfer/transfer/alignment.hpp>

#include <boost/hana/adapt_struct.hpp>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <type_traits>
#include <utility>
#include <vector>

namespace armxfer {

namespace detail {

/// Fails to compile, printing both sizes, unless the encoder's in_dim (Got) equals the arm's
/// dof (Expected): the encoder reads the joint block.
template <int Got, int Expected>
struct SizesAgreeUnnEncoderInDimVsDof {
  static_assert(Got == Expected,
                "UnnNet: size mismatch: the encoder's in_dim (Got) differs from Dof (Expected), the joint block it "
                "reads; see SizesAgreeUnnEncoderInDimVsDof<Got, Expected>");
  static constexpr bool value = Got == Expected;  ///< True when the sizes agree.
};

/// Fails to compile, printing both sizes, unless the task module's in_dim (Got) equals the
/// encoder's out_dim plus TaskDim (Expected): the task module reads `[latent, task block]`.
template <int Got, int Expected>
struct SizesAgreeUnnTaskModuleInDimVsLatentPlusTaskDim {
  static_assert(Got == Expected,
                "UnnNet: size mismatch: the task module's in_dim (Got) differs from the encoder's out_dim + TaskDim "
                "(Expected); see SizesAgreeUnnTaskModuleInDimVsLatentPlusTaskDim<Got, Expected>");
  static constexpr bool value = Got == Expected;  ///< True when the sizes agree.
};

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

/// Fails to compile, printing both sizes, unless the decoder's out_dim (Got) equals Dof
/// (Expected): the decoder outputs one increment per joint.
template <int Got, int Expected>
struct SizesAgreeUnnDecoderOutDimVsDof {
  static_assert(Got == Expected,
                "UnnNet: size mismatch: the decoder's out_dim (Got) differs from Dof (Expected), one increment per "
                "joint; see SizesAgreeUnnDecoderOutDimVsDof<Got, Expected>");
  static constexpr bool value = Got == Expected;  ///< True when the sizes agree.
};

/// Fails to compile, printing both sizes, unless a UNN's dof (Got) equals the dataset arm's
/// (Expected), in `align_unn`.
template <int Got, int Expected>
struct SizesAgreeUnnDofVsDatasetDof {
  static_assert(Got == Expected,
                "align_unn: size mismatch: a UNN's dof (Got) differs from the dof of its arm in the AlignedDataset "
                "(Expected); see SizesAgreeUnnDofVsDatasetDof<Got, Expected>");
  static constexpr bool value = Got == Expected;  ///< True when the sizes agree.
};

/// Fails to compile, printing both sizes, unless a UNN's task_dim (Got) equals the dataset's
/// (Expected, `Task<Reach>::task_dim`), in `align_unn`.
template <int Got, int Expected>
struct SizesAgreeUnnTaskDimVsDatasetTaskDim {
  static_assert(Got == Expected,
                "align_unn: size mismatch: a UNN's task_dim (Got) differs from the AlignedDataset's Reach task block "
                "(Expected); see SizesAgreeUnnTaskDimVsDatasetTaskDim<Got, Expected>");
  static constexpr bool value = Got == Expected;  ///< True when the sizes agree.
};

/// Fails to compile, printing both sizes, unless the target UNN's latent size (Got) equals the
/// source UNN's (Expected), in `align_unn` and `make_unn_target`.
template <int Got, int Expected>
struct SizesAgreeUnnTargetLatentVsSourceLatent {
  static_assert(Got == Expected,
                "UNN transfer: size mismatch: the target encoder's latent size (Got) differs from the source "
                "encoder's (Expected); see SizesAgreeUnnTargetLatentVsSourceLatent<Got, Expected>");
  static constexpr bool value = Got == Expected;  ///< True when the sizes agree.
};

/// Fails to compile, printing both sizes, unless the target UNN's task_dim (Got) equals the
/// source UNN's (Expected): a shared task module reads the same task block.
template <int Got, int Expected>
struct SizesAgreeUnnTargetTaskDimVsSourceTaskDim {
  static_assert(Got == Expected,
                "UNN transfer: size mismatch: the target's task_dim (Got) differs from the source's (Expected); see "
                "SizesAgreeUnnTargetTaskDimVsSourceTaskDim<Got, Expected>");
  static constexpr bool value = Got == Expected;  ///< True when the sizes agree.
};

}  // namespace detail

/// @brief A module of a `UnnNet`: a `DifferentiableNet` with `BasicMlp`'s layer interface
/// (`num_layers`, `num_params`, `param_offset(i)`, `layer<I>()` with `rebind`, and
/// `init_orthogonal(rng, hidden_gain, output_gain)`), so that its layers can view the
/// `UnnNet`'s flat buffer. Every `BasicMlp` models it.
template <class M>
concept UnnModule = DifferentiableNet<M> && requires(M& m, Rng& rng, typename M::Scalar* p) {
  { M::num_layers } -> std::convertible_to<int>;
  { M::num_params } -> std::convertible_to<int>;
  { M::param_offset(std::size_t(0)) } -> std::convertible_to<Index>;
  m.template layer<0>().rebind(p, p);
  m.init_orthogonal(rng, typename M::Scalar(1), typename M::Scalar(1));
};

/// @brief A Universal Notice Network policy network: `encoder -> task module -> decoder` over
/// one flat parameter buffer (see this file's description).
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

/// @brief Whether `N` is a `UnnNet` (has the encoder/task-module/decoder structure).
template <class N>
concept UnnNetwork = DifferentiableNet<N> && requires(N& n, const N& cn) {
  typename N::encoder_type;
  typename N::task_module_type;
  typename N::decoder_type;
  typename N::latent_activation;
  { N::dof } -> std::convertible_to<int>;
  { N::task_dim } -> std::convertible_to<int>;
  n.freeze_task_module(true);
  cn.task_module_params();
};

// ---- transfer between arms ------------------------------------------------------------------

/// @brief The target network of a UNN transfer: the task module copied from `source`, a fresh
/// encoder and decoder (orthogonal, from `seed`), and the task module frozen.
///
/// Both networks must share the task module's type, the task block and the latent activation
/// (checked at compile time, naming the sizes).
/// @tparam TargetNet the target arm's `UnnNet` type.
/// @param source the trained source network.
/// @param seed the seed of the fresh encoder and decoder (streams `derive_seed(seed, 21)` and `22`).
/// @param hidden_gain the gain of the fresh modules' hidden layers.
/// @param output_gain the gain of the decoder's last layer (0.01, PPO's policy-head gain, so the
///        untrained target starts with actions near 0).
template <UnnNetwork TargetNet, UnnNetwork SourceNet>
[[nodiscard]] TargetNet make_unn_target(const SourceNet& source, std::uint64_t seed,
                                        typename TargetNet::Scalar hidden_gain =
                                            std::numbers::sqrt2_v<typename TargetNet::Scalar>,
                                        typename TargetNet::Scalar output_gain = typename TargetNet::Scalar(0.01)) {
  static_assert(detail::SizesAgreeUnnTargetTaskDimVsSourceTaskDim<TargetNet::task_dim, SourceNet::task_dim>::value);
  static_assert(detail::SizesAgreeUnnTargetLatentVsSourceLatent<TargetNet::latent_dim, SourceNet::latent_dim>::value);
  static_assert(std::is_same_v<typename TargetNet::task_module_type, typename SourceNet::task_module_type>,
                "make_unn_target: the target and the source must have the same task module type");
  static_assert(std::is_same_v<typename TargetNet::latent_activation, typename SourceNet::latent_activation>,
                "make_unn_target: the target and the source must have the same latent activation");
  TargetNet t;
  Rng re(derive_seed(seed, 21)), rd(derive_seed(seed, 22));
  t.init_encoder(re, hidden_gain);
  t.init_decoder(rd, hidden_gain, output_gain);
  t.task_module_params() = source.task_module_params();
  t.freeze_task_module(true);
  return t;
}

/// @brief A UNN made of the encoder and decoder of `bases` and the task module of `task`, with
/// the task module frozen and the others not: e.g. the target arm's base modules, aligned on
/// Reach (`align_unn`), with the source's Push task module.
/// @param bases the network whose encoder and decoder are copied.
/// @param task the network whose task module is copied.
/// @return `UnnNet<bases' encoder, task's task module, bases' decoder, bases' dof, task's task_dim>`.
template <UnnNetwork BasesNet, UnnNetwork TaskNet>
[[nodiscard]] auto compose_unn(const BasesNet& bases, const TaskNet& task) {
  static_assert(std::is_same_v<typename BasesNet::latent_activation, typename TaskNet::latent_activation>,
                "compose_unn: both networks must have the same latent activation");
  UnnNet<typename BasesNet::encoder_type, typename TaskNet::task_module_type, typename BasesNet::decoder_type,
         BasesNet::dof, TaskNet::task_dim, typename BasesNet::latent_activation>
      out;
  out.encoder_params() = bases.encoder_params();
  out.decoder_params() = bases.decoder_params();
  out.task_module_params() = task.task_module_params();
  out.freeze_task_module(true);
  return out;
}

/// @brief The target policy of a UNN transfer: `make_unn_target<TargetNet>(source.net, seed)`
/// as the mean network, `log_std = init_log_std`, and the observation normaliser carried over
/// for the shared part.
///
/// When `source` normalises its input (`normalize_input`) and has seen data, the target's
/// normaliser gets the source's statistics for the task block (so the frozen task module sees
/// its inputs scaled as in training) and mean 0, variance 1 for the joint block, at the source's
/// count (PPO's updates then move the joint statistics towards the target arm's, slowly at a
/// large count). Without a normaliser on the source, the target normalises nothing either.
/// @param source the trained source policy.
/// @param seed the seed of the fresh encoder and decoder.
/// @param init_log_std the initial log standard deviation (PPO's default `init_log_std`).
template <UnnNetwork TargetNet, UnnNetwork SourceNet>
[[nodiscard]] GaussianPolicy<TargetNet> make_unn_target_policy(const GaussianPolicy<SourceNet>& source,
                                                               std::uint64_t seed, double init_log_std = -0.5) {
  GaussianPolicy<TargetNet> p;
  p.net = make_unn_target<TargetNet>(source.net, seed);
  p.log_std.setConstant(typename TargetNet::Scalar(init_log_std));
  p.normalize_input = source.normalize_input;
  if (source.normalize_input && source.normalizer.count() > 0) {
    constexpr int T = TargetNet::task_dim, Nd = TargetNet::dof;
    Eigen::Matrix<double, TargetNet::in_dim, 1> mean, m2;
    const double count = source.normalizer.count();
    mean.template head<Nd>().setZero();
    m2.template head<Nd>().setConstant(count);  // variance m2 / count = 1
    mean.template tail<T>() = source.normalizer.mean().template tail<T>();
    m2.template tail<T>() = source.normalizer.m2().template tail<T>();
    p.normalizer.set_moments(mean, m2, count);
  }
  return p;
}

// ---- latent alignment (LS-UNN) ----------------------------------------------------------------

/// @brief Training settings of `align_unn` (reflected: `to_text`, `to_json`, `set_field`).
struct UnnAlignConfig {
  int epochs = 150;                  ///< Passes over the training pairs.
  int batch_size = 256;              ///< Pairs per Adam step.
  double learning_rate = 3e-3;       ///< Adam step size at the start.
  double final_lr_fraction = 0.05;   ///< The step size decays linearly to this fraction of `learning_rate`.
  double w_latent = 1.0;             ///< Weight of the latent term `|z_t - z_s|^2`.
  double w_action = 1.0;             ///< Weight of the action term `|mu_t - a_dst|^2` (0 = latent only).
  double validation_fraction = 0.2;  ///< Fraction of the episodes held out for validation.
  double max_grad_norm = 1.0;        ///< Gradient-norm clip of each step (0 = off).
  std::uint64_t seed = 0;            ///< Seed of the split and the shuffling.

  /// @brief Throws `std::invalid_argument` naming the first bad field (`unn_align.<field>`).
  void validate() const {
    require(epochs > 0, "unn_align.epochs", epochs, "must be > 0");
    require(batch_size > 0, "unn_align.batch_size", batch_size, "must be > 0");
    require_positive("unn_align.learning_rate", learning_rate);
    require(std::isfinite(final_lr_fraction) && final_lr_fraction >= 0 && final_lr_fraction <= 1,
            "unn_align.final_lr_fraction", final_lr_fraction, "must be in [0, 1]");
    require_non_negative("unn_align.w_latent", w_latent);
    require_non_negative("unn_align.w_action", w_action);
    require(w_latent + w_action > 0, "unn_align.w_latent + w_action", w_latent + w_action, "must be > 0");
    require(std::isfinite(validation_fraction) && validation_fraction >= 0 && validation_fraction < 1,
            "unn_align.validation_fraction", validation_fraction, "must be in [0, 1)");
    require_non_negative("unn_align.max_grad_norm", max_grad_norm);
  }
};

}  // namespace armxfer

BOOST_HANA_ADAPT_STRUCT(armxfer::UnnAlignConfig, epochs, batch_size, learning_rate, final_lr_fraction, w_latent,
                        w_action, validation_fraction, max_grad_norm, seed);

namespace armxfer {

/// @brief The alignment losses of a target UNN against a source UNN on a set of aligned pairs
/// (see `measure_unn_alignment`); NaN where no pair counts.
struct UnnAlignLosses {
  Index pairs = 0;         ///< Pairs measured.
  Index latent_pairs = 0;  ///< Pairs in the latent term (both arms running, or both finished).
  Index action_pairs = 0;  ///< Pairs in the action term (the target arm running).
  double latent = std::numeric_limits<double>::quiet_NaN();  ///< Mean `|z_t - z_s|^2` over the latent pairs.
  double action = std::numeric_limits<double>::quiet_NaN();  ///< Mean `|mu_t - a_dst|^2` over the action pairs.
  double total = std::numeric_limits<double>::quiet_NaN();   ///< `w_latent * latent + w_action * action` (a term with no pair counts 0).
};

/// @brief What `align_unn` did, and the losses before and after.
struct UnnAlignReport {
  int epochs = 0;                 ///< Epochs run.
  Index train_pairs = 0;          ///< Training pairs.
  Index validation_pairs = 0;     ///< Held-out pairs.
  Index steps = 0;                ///< Adam steps.
  double train_loss = std::numeric_limits<double>::quiet_NaN();  ///< Mean loss over the last epoch's batches.
  std::vector<double> loss_history;  ///< Mean training loss of every epoch.
  double seconds = 0;             ///< Wall-clock training time.
  UnnAlignLosses initial_train;       ///< Losses on the training pairs before training.
  UnnAlignLosses train;               ///< Losses on the training pairs after training.
  UnnAlignLosses initial_validation;  ///< Losses on the held-out pairs before training (NaN when none are held out).
  UnnAlignLosses validation;          ///< Losses on the held-out pairs after training.
};

namespace detail {

/// Checks the compile-time shapes of `align_unn` / `measure_unn_alignment`.
template <class TargetNet, class SourceNet, int N, int M, class Scalar>
constexpr bool check_unn_alignment() {
  static_assert(SizesAgreeUnnDofVsDatasetDof<SourceNet::dof, N>::value);
  static_assert(SizesAgreeUnnDofVsDatasetDof<TargetNet::dof, M>::value);
  static_assert(SizesAgreeUnnTaskDimVsDatasetTaskDim<SourceNet::task_dim, Task<Reach>::task_dim>::value);
  static_assert(SizesAgreeUnnTaskDimVsDatasetTaskDim<TargetNet::task_dim, Task<Reach>::task_dim>::value);
  static_assert(SizesAgreeUnnTargetLatentVsSourceLatent<TargetNet::latent_dim, SourceNet::latent_dim>::value);
  static_assert(std::is_same_v<typename TargetNet::Scalar, Scalar> && std::is_same_v<typename SourceNet::Scalar, Scalar>,
                "align_unn: both UNNs must have the dataset's scalar type");
  return true;
}

/// The columns of the pairs, as the two policies see them.
template <class TargetNet, int N, int M, class Scalar>
struct UnnAlignData {
  Eigen::Matrix<Scalar, TargetNet::in_dim, Eigen::Dynamic> x;             // target inputs (normalised)
  Eigen::Matrix<Scalar, TargetNet::latent_dim, Eigen::Dynamic> z_src;     // source latents
  Eigen::Matrix<Scalar, M, Eigen::Dynamic> a_dst;                          // target actions
  Eigen::Array<Scalar, 1, Eigen::Dynamic> m_latent, m_action;              // masks

  template <class SourceNet>
  void gather(const GaussianPolicy<TargetNet>& target, const GaussianPolicy<SourceNet>& source,
              const AlignedDataset<N, M, Scalar>& d, const IndexPairs& pairs) {
    const Index n = static_cast<Index>(pairs.size());
    x.resize(TargetNet::in_dim, n);
    z_src.resize(TargetNet::latent_dim, n);
    a_dst.resize(M, n);
    m_latent.resize(n);
    m_action.resize(n);
    for (Index c = 0; c < n; ++c) {
      const Index i = pairs[std::size_t(c)].src, j = pairs[std::size_t(c)].dst;
      x.col(c) = target.input(Vector<Scalar, M + Task<Reach>::task_dim>(d.dst_obs.col(j)));
      const Vector<Scalar, N + Task<Reach>::task_dim> xs = source.input(Vector<Scalar, N + Task<Reach>::task_dim>(d.src_obs.col(i)));
      z_src.col(c) = source.net.encode(Vector<Scalar, N>(xs.template head<N>()));
      a_dst.col(c) = d.dst_act.col(j);
      m_latent[c] = d.src_done[i] == d.dst_done[j] ? Scalar(1) : Scalar(0);
      m_action[c] = d.dst_done[j] ? Scalar(0) : Scalar(1);
    }
  }
};

/// Losses of `net` on gathered data (batched, on `net`'s workspace).
template <class TargetNet, int N, int M, class Scalar>
UnnAlignLosses unn_alignment_losses(TargetNet& net, const UnnAlignData<TargetNet, N, M, Scalar>& data, double w_latent,
                                    double w_action) {
  UnnAlignLosses out;
  const Index n = data.x.cols();
  out.pairs = n;
  double sl = 0, sa = 0, nl = 0, na = 0;
  constexpr Index chunk = 1024;
  for (Index c0 = 0; c0 < n; c0 += chunk) {
    const Index nb = std::min(chunk, n - c0);
    const auto& mu = net.forward(data.x.middleCols(c0, nb));
    const auto z = net.latent();
    for (Index c = 0; c < nb; ++c) {
      const double ml = data.m_latent[c0 + c], ma = data.m_action[c0 + c];
      sl += ml * double((z.col(c) - data.z_src.col(c0 + c)).squaredNorm());
      sa += ma * double((mu.col(c) - data.a_dst.col(c0 + c)).squaredNorm());
      nl += ml;
      na += ma;
    }
  }
  out.latent_pairs = Index(nl);
  out.action_pairs = Index(na);
  if (nl > 0) out.latent = sl / nl;
  if (na > 0) out.action = sa / na;
  if (n > 0) out.total = w_latent * (nl > 0 ? out.latent : 0.0) + w_action * (na > 0 ? out.action : 0.0);
  return out;
}

/// Throws `std::invalid_argument` unless every pair indexes into `d` and there is one.
template <int N, int M, class Scalar>
void check_unn_pairs(const AlignedDataset<N, M, Scalar>& d, const IndexPairs& pairs, const char* who) {
  require(!pairs.empty(), concat(who, ": pairs.size()"), pairs.size(), "must be > 0");
  for (const IndexPair& p : pairs)
    require(p.src >= 0 && p.src < d.size() && p.dst >= 0 && p.dst < d.size(), concat(who, ": pair"),
            concat(p.src, ",", p.dst), concat("indices must be in [0, ", d.size(), ")"));
}

}  // namespace detail

/// @brief The alignment losses of `target` against `source` on `pairs` of `d` (see `align_unn`
/// for the terms), with the policies' own normalisers applied (as `act` applies them).
/// @param target the target-arm UNN policy (arm `M` of the dataset).
/// @param source the source-arm UNN policy (arm `N`).
/// @param d the aligned Reach recordings.
/// @param pairs the correspondences (e.g. `align_by_time(d)`).
/// @param w_latent the latent term's weight in `total`.
/// @param w_action the action term's weight in `total`.
/// Throws `std::invalid_argument` for no pairs or a pair outside `d`.
template <UnnNetwork TargetNet, UnnNetwork SourceNet, int N, int M, class Scalar>
[[nodiscard]] UnnAlignLosses measure_unn_alignment(const GaussianPolicy<TargetNet>& target,
                                                   const GaussianPolicy<SourceNet>& source,
                                                   const AlignedDataset<N, M, Scalar>& d, const IndexPairs& pairs,
                                                   double w_latent = 1.0, double w_action = 1.0) {
  static_assert(detail::check_unn_alignment<TargetNet, SourceNet, N, M, Scalar>());
  detail::check_unn_pairs(d, pairs, "measure_unn_alignment");
  detail::UnnAlignData<TargetNet, N, M, Scalar> data;
  data.gather(target, source, d, pairs);
  TargetNet net = target.net;
  return detail::unn_alignment_losses(net, data, w_latent, w_action);
}

/// @brief LS-UNN latent alignment: trains the target UNN's encoder and decoder on aligned pairs
/// so that it acts on the target arm through the (frozen) task module, enabling zero-shot use.
///
/// For a pair (source sample i, target sample j) with inputs as the policies see them (their
/// normalisers applied, frozen), the loss of a batch is
/// - **latent** (`w_latent`): `|enc_t(q_dst) - enc_s(q_src)|^2` with `enc = phi(E(.))`, the
///   target encoder pulled onto the source encoder's latent of the corresponding source state,
///   over pairs where both arms are running or both have finished (`src_done == dst_done`: a
///   frozen arm's final state does not correspond to the other arm's later states);
/// - **action** (`w_action`): `|mu_t(obs_dst) - a_dst|^2`, the target UNN's action mean (through
///   its encoder, the frozen task module and its decoder) against the target arm's recorded
///   action, over pairs where the target arm is running (`dst_done == 0`). So the decoder learns
///   to turn the shared task module's output into the target arm's own joint increments (the
///   recorded ones come from a policy for the target arm on Reach, e.g. PPO or `ScriptedReach`;
///   the source's actions are not mapped, since joint increments of different arms are not
///   comparable without kinematics). Its gradient also reaches the encoder.
/// Each term is a mean over its pairs in the batch. The task module of `target` is frozen during
/// the alignment (its parameters stay bit-identical; the caller's freeze flags are restored
/// after); `source` is only read. Usually `target` is `make_unn_target_policy(source, seed)`.
///
/// Because the dataset is a Reach recording, both UNNs must be Reach UNNs (task_dim 2, checked at
/// compile time). To use aligned base modules on another task, combine them with that task's
/// module: `compose_unn(aligned_target.net, source_push.net)` (needs source UNNs for both tasks
/// that share their encoder and decoder).
///
/// Split, batches, Adam, decaying step size and clipping as `Mapping::fit`. Throws
/// `std::invalid_argument` for a bad config, no pairs or a pair outside `d`; `NumericalError`
/// when a loss becomes non-finite.
/// @param target the target policy, trained in place (its mean network's encoder and decoder).
/// @param source the source policy.
/// @param d the aligned Reach recordings (source arm `N`, target arm `M`).
/// @param pairs the correspondences (`align_by_time(d)`, `align_by_dtw(d)`, ...).
/// @param cfg the training settings.
/// @return the losses before and after, on the training and the held-out pairs.
template <UnnNetwork TargetNet, UnnNetwork SourceNet, int N, int M, class Scalar>
UnnAlignReport align_unn(GaussianPolicy<TargetNet>& target, const GaussianPolicy<SourceNet>& source,
                         const AlignedDataset<N, M, Scalar>& d, const IndexPairs& pairs, const UnnAlignConfig& cfg) {
  static_assert(detail::check_unn_alignment<TargetNet, SourceNet, N, M, Scalar>());
  cfg.validate();
  detail::check_unn_pairs(d, pairs, "align_unn");
  const auto t0 = std::chrono::steady_clock::now();
  IndexPairs train_pairs, valid_pairs;
  split_train_validation(d, pairs, cfg.validation_fraction, cfg.seed, train_pairs, valid_pairs);
  detail::UnnAlignData<TargetNet, N, M, Scalar> train, valid;
  train.gather(target, source, d, train_pairs);
  if (!valid_pairs.empty()) valid.gather(target, source, d, valid_pairs);

  TargetNet& net = target.net;
  const bool was_frozen = net.task_module_frozen();
  net.freeze_task_module(true);
  UnnAlignReport rep;
  rep.train_pairs = static_cast<Index>(train_pairs.size());
  rep.validation_pairs = static_cast<Index>(valid_pairs.size());
  {
    TargetNet probe = net;
    rep.initial_train = detail::unn_alignment_losses(probe, train, cfg.w_latent, cfg.w_action);
    if (!valid_pairs.empty()) rep.initial_validation = detail::unn_alignment_losses(probe, valid, cfg.w_latent, cfg.w_action);
  }

  constexpr int L = TargetNet::latent_dim;
  const Index n = train.x.cols();
  const Index bs = std::min<Index>(cfg.batch_size, n);
  const Index per_epoch = std::max<Index>(1, n / bs);
  const Index total = per_epoch * cfg.epochs;
  AdamConfig<Scalar> ac;
  ac.lr = Scalar(cfg.learning_rate);
  Adam<Scalar> opt(TargetNet::num_params, ac);
  std::vector<Index> order(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) order[std::size_t(i)] = i;
  Rng shuffle_rng(derive_seed(cfg.seed, 2));
  Eigen::Matrix<Scalar, TargetNet::in_dim, Eigen::Dynamic> xb(TargetNet::in_dim, bs);
  Eigen::Matrix<Scalar, L, Eigen::Dynamic> zb(L, bs), d_lat(L, bs);
  Eigen::Matrix<Scalar, M, Eigen::Dynamic> ab(M, bs), d_out(M, bs);
  Eigen::Array<Scalar, 1, Eigen::Dynamic> mlb(bs), mab(bs);
  Index step = 0;
  for (int epoch = 0; epoch < cfg.epochs; ++epoch) {
    for (Index i = n - 1; i > 0; --i) std::swap(order[std::size_t(i)], order[shuffle_rng.below(std::uint64_t(i + 1))]);
    double sum = 0;
    for (Index k = 0; k < per_epoch; ++k, ++step) {
      for (Index c = 0; c < bs; ++c) {
        const Index j = order[std::size_t(k * bs + c)];
        xb.col(c) = train.x.col(j);
        zb.col(c) = train.z_src.col(j);
        ab.col(c) = train.a_dst.col(j);
        mlb[c] = train.m_latent[j];
        mab[c] = train.m_action[j];
      }
      const double nl = std::max(1.0, double(mlb.sum())), na = std::max(1.0, double(mab.sum()));
      net.zero_grad();
      const auto& mu = net.forward(xb);
      const auto z = net.latent();
      d_lat = ((z - zb).array().rowwise() * mlb).matrix();
      d_out = ((mu - ab).array().rowwise() * mab).matrix();
      const double loss = cfg.w_latent * double(d_lat.squaredNorm()) / nl + cfg.w_action * double(d_out.squaredNorm()) / na;
      if (!std::isfinite(loss))
        throw NumericalError(concat("align_unn: non-finite loss ", loss, " at epoch ", epoch, ", step ", step));
      sum += loss;
      d_lat *= Scalar(2.0 * cfg.w_latent / nl);
      d_out *= Scalar(2.0 * cfg.w_action / na);
      net.backward(d_out, d_lat);
      if (cfg.max_grad_norm > 0) clip_grad_norm(net.grads(), cfg.max_grad_norm);
      const double frac = total > 1 ? double(step) / double(total - 1) : 0.0;
      const Scalar lr = Scalar(cfg.learning_rate * (1.0 - (1.0 - cfg.final_lr_fraction) * frac));
      opt.step(net.params(), net.grads(), lr);
    }
    rep.loss_history.push_back(sum / double(per_epoch));
  }
  net.zero_grad();
  rep.epochs = cfg.epochs;
  rep.steps = step;
  rep.train_loss = rep.loss_history.back();
  {
    TargetNet probe = net;
    rep.train = detail::unn_alignment_losses(probe, train, cfg.w_latent, cfg.w_action);
    if (!valid_pairs.empty()) rep.validation = detail::unn_alignment_losses(probe, valid, cfg.w_latent, cfg.w_action);
  }
  net.freeze_task_module(was_frozen);
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace armxfer
