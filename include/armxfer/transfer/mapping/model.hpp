#pragma once
/// @file
/// @brief `Mapping<SrcArm, DstArm>`: the learned, cycle-consistent mapping between two arms
/// (report III), fitted on aligned pairs: its networks, inference and parameters.
///
/// Four small tanh networks (two hidden layers of `Hidden` units), in the observation's
/// normalised units (joints `q / pi`, actions in [-1, 1]), with N source and M target joints:
/// | network | input | output |
/// | --- | --- | --- |
/// | `T_s` | M target joints | N source joints |
/// | `T_s^-1` | N source joints | M target joints |
/// | `T_a` | N source action entries, then M target joints (zeros unless `conditioned_action`) | M target action entries |
/// | `T_a^-1` | M target action entries, then N source joints (zeros unless `conditioned_action`) | N source action entries |
///
/// The loss is in `mapping/loss.hxx`, `fit` in `mapping/fit.hxx`, the file format in
/// `mapping/file.hxx`; `<armxfer/transfer/mapping.hpp>` includes them all.
#include <armxfer/core/error.hpp>
#include <armxfer/core/math.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/io/binary.hpp>
#include <armxfer/io/binary/shape_tag.hpp>
#include <armxfer/kinematics/angles.hpp>
#include <armxfer/kinematics/box_fit.hpp>
#include <armxfer/kinematics/damped_inverse.hpp>
#include <armxfer/kinematics/joint_limits.hpp>
#include <armxfer/kinematics/planar_arm.hpp>
#include <armxfer/nn/activation.hpp>
#include <armxfer/nn/adam.hpp>
#include <armxfer/nn/mlp.hpp>
#include <armxfer/transfer/aligned.hpp>
#include <armxfer/transfer/alignment.hpp>
#include <armxfer/transfer/arm_mapping.hpp>
#include <armxfer/transfer/differentiable_mapping.hpp>
#include <armxfer/transfer/mapping/config.hpp>
#include <armxfer/transfer/mapping/measure.hpp>

#include <Eigen/Core>
#include <Eigen/QR>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>

namespace armxfer {

namespace detail {

/// `MappingConfig::refine_action` at one state as the affine map it is once its active set (the
/// locked joints, the bounds that fix the null-space step) is known: the refined action (before
/// the box scaling) for the other arm's action `a` (N) and the network output `a0` (K) is
/// `E a0 + F a + c`.
template <class S, int K, int N>
struct ActionRefinementOf {
  Eigen::Matrix<S, K, K> E;  ///< d(refined action) / d a0.
  Eigen::Matrix<S, K, N> F;  ///< d(refined action) / d a.
  Vector<S, K> c;            ///< The constant part (non-zero when the null-space step stops at a box bound).
  /// `E a0 + F a + c`.
  [[nodiscard]] Vector<S, K> apply(const Vector<S, K>& a0, const Vector<S, N>& a) const { return E * a0 + F * a + c; }
};

}  // namespace detail

/// The learned mapping between a source arm (`SrcArm`, N joints) and a target arm (`DstArm`, M
/// joints); models `ArmMapping` and `InvertibleArmMapping`. See this file's description for the
/// networks and `mapping/loss.hxx` for the loss. `Hidden` is the width of both hidden layers of every network.
///
/// Use: construct with the two arms, `fit(dataset, pairs, config)`, then use it in a
/// `Transferred` policy; `save` / `load` for files. The scalar type is the arms' (use
/// `PlanarArm<N, double>` arms for a double-precision mapping, e.g. to check gradients).
template <class SrcArm, class DstArm, int Hidden = 64>
class Mapping {
  static_assert(std::is_same_v<typename SrcArm::scalar_type, typename DstArm::scalar_type>,
                "Mapping<SrcArm, DstArm>: both arms must use the same scalar type");
  static_assert(Hidden > 0, "Mapping<SrcArm, DstArm, Hidden>: Hidden must be > 0");

 public:
  using source_arm = SrcArm;                         ///< The arm the policy was trained on.
  using target_arm = DstArm;                         ///< The arm the policy is transferred to.
  using Scalar = typename DstArm::scalar_type;       ///< Scalar type.
  static constexpr int src_dof = SrcArm::dof;        ///< N.
  static constexpr int dst_dof = DstArm::dof;        ///< M.
  static constexpr int hidden = Hidden;              ///< Hidden width.
  using Config = MappingConfig;                      ///< Training settings.
  using Dataset = AlignedDataset<src_dof, dst_dof, Scalar>;  ///< Datasets it is fitted on.
  using JointNet = BasicMlp<Scalar, Tanh, dst_dof, Hidden, Hidden, src_dof>;               ///< `T_s`.
  using JointInverseNet = BasicMlp<Scalar, Tanh, src_dof, Hidden, Hidden, dst_dof>;        ///< `T_s^-1`.
  using ActionNet = BasicMlp<Scalar, Tanh, src_dof + dst_dof, Hidden, Hidden, dst_dof>;    ///< `T_a`.
  using ActionInverseNet = BasicMlp<Scalar, Tanh, dst_dof + src_dof, Hidden, Hidden, src_dof>;  ///< `T_a^-1`.
  using SrcJoints = Vector<Scalar, src_dof>;         ///< Normalised source joints.
  using DstJoints = Vector<Scalar, dst_dof>;         ///< Normalised target joints.
  using SrcAction = Vector<Scalar, src_dof>;         ///< Source action.
  using DstAction = Vector<Scalar, dst_dof>;         ///< Target action.
  using JointJacobian = Eigen::Matrix<Scalar, src_dof, dst_dof>;   ///< d T_s / d q_dst (normalised units).
  using ActionJacobian = Eigen::Matrix<Scalar, dst_dof, src_dof>;  ///< d T_a / d a_src at fixed joints.
  using ParamVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;  ///< All parameters, flat.
  /// Total number of parameters of the four networks.
  static constexpr Index num_params =
      Index(JointNet::num_params) + JointInverseNet::num_params + ActionNet::num_params + ActionInverseNet::num_params;

  /// A batch of aligned pairs, one column each, and optionally of unpaired samples for the
  /// kinematic terms (`pair_mask` 0): what the loss is computed on.
  struct Batch {
    Eigen::Matrix<Scalar, src_dof, Eigen::Dynamic> src_joints;   ///< s (normalised).
    Eigen::Matrix<Scalar, dst_dof, Eigen::Dynamic> dst_joints;   ///< s' (normalised).
    Eigen::Matrix<Scalar, src_dof, Eigen::Dynamic> src_actions;  ///< a.
    Eigen::Matrix<Scalar, dst_dof, Eigen::Dynamic> dst_actions;  ///< a'.
    Eigen::Array<Scalar, 1, Eigen::Dynamic> action_mask;         ///< m: 1 when both arms were running.
    /// 1 for an aligned pair, 0 for a column on which only the kinematic terms are evaluated.
    Eigen::Array<Scalar, 1, Eigen::Dynamic> pair_mask;

    /// Allocates `b` columns (`pair_mask` 1: all aligned pairs).
    void resize(Index b) {
      src_joints.resize(src_dof, b);
      dst_joints.resize(dst_dof, b);
      src_actions.resize(src_dof, b);
      dst_actions.resize(dst_dof, b);
      action_mask.resize(b);
      pair_mask.setOnes(b);
    }
    /// Number of pairs.
    [[nodiscard]] Index size() const noexcept { return src_joints.cols(); }
  };

  /// An untrained mapping between `src` and `dst` (defaults: equal links of reach 1), networks
  /// initialised from `config.seed`.
  explicit Mapping(SrcArm src = SrcArm::uniform(), DstArm dst = DstArm::uniform(), const Config& config = {})
      : src_(src), dst_(dst), config_(config) {
    config_.validate();
    initialize(config_.seed);
  }

  /// Orthogonal initialisation of the four networks from `seed` (one derived stream each).
  void initialize(std::uint64_t seed);

  // ---- inference (ArmMapping) ----------------------------------------------------------------

  /// `T_s`: source joints (normalised, wrapped to [-1, 1)) for target joints `q_dst` (normalised).
  /// `J` (optional): `d T_s / d q_dst`, the `T_s` network's input Jacobian (the wrap has slope 1);
  /// with `refine_iterations` > 0, that of the refined point to first order, as if the refinement
  /// converged onto the end-effector constraint: `J_s^+ (R_s / R_d) J_d + (I - J_s^+ J_s) dT_s/dq`
  /// (`J_s` at the refined point, `J_d` at `q_dst`, both in normalised units, `J_s^+` the
  /// pseudo-inverse). Not the derivative where the refinement stops short of the constraint or
  /// holds a joint at its limit.
  [[nodiscard]] SrcJoints map_joints(const DstJoints& q_dst, JointJacobian* J = nullptr) const {
    const SrcJoints out = refine(dst_, src_, q_dst, wrap_joints(ts_.forward(q_dst)));
    if (J) {
      *J = ts_.jacobian(q_dst);
      if (config_.refine_iterations > 0) {
        const Eigen::Matrix<Scalar, 2, src_dof> Js = src_.jacobian(out * pi_v<Scalar>);
        const Eigen::Matrix<Scalar, src_dof, 2> Jp = Js.completeOrthogonalDecomposition().pseudoInverse();
        *J = Jp * ((src_.reach() / dst_.reach()) * dst_.jacobian(q_dst * pi_v<Scalar>)) +
             (Eigen::Matrix<Scalar, src_dof, src_dof>::Identity() - Jp * Js) * *J;
      }
    }
    return out;
  }
  /// The inference-time refinement of `T_s`: `guess` (normalised source joints) after
  /// `config().refine_iterations` damped-least-squares steps towards the target arm's end effector
  /// at `q_dst`, in units of the reach (`guess` itself when that is 0). `map_joints(q)` is this
  /// applied to the wrapped `joint_net()` output.
  [[nodiscard]] SrcJoints refine_source_joints(const DstJoints& q_dst, const SrcJoints& guess) const {
    return refine(dst_, src_, q_dst, guess);
  }
  /// `T_s` near source joints `q_near` (normalised): the source configuration with the target
  /// arm's end effector at `q_dst` (in units of the reach) that damped least squares reaches from
  /// `q_near` (`IkOptions{}`), wrapped to [-1, 1). Kinematics only, no network: the step with which
  /// `Transferred` tracks a redundant source arm, as `AnalyticMapping::map_joints_near` does.
  [[nodiscard]] SrcJoints map_joints_near(const DstJoints& q_dst, const SrcJoints& q_near) const {
    const typename SrcArm::Point p = dst_.end_effector(q_dst * pi_v<Scalar>) * (src_.reach() / dst_.reach());
    return wrap_joints(SrcJoints(src_.inverse_kinematics_from(p, q_near * pi_v<Scalar>, IkOptions{}).q / pi_v<Scalar>));
  }
  /// `T_s^-1`: target joints (normalised, wrapped to [-1, 1)) for source joints `q_src` (normalised).
  [[nodiscard]] DstJoints unmap_joints(const SrcJoints& q_src) const {
    return refine(src_, dst_, q_src, wrap_joints(tsi_.forward(q_src)));
  }
  /// `T_a`: target action for source action `a_src` at target joints `q_dst`, scaled into [-1, 1]
  /// keeping its direction (with `refine_action`, refined at the source joints `map_joints(q_dst)`).
  /// `J` (optional): `d T_a / d a_src` at fixed `q_dst`: the `T_a` network's input Jacobian, with
  /// `refine_action` through its affine map `E a0 + F a + c` (active set held), then the box
  /// scaling's (`clip_to_unit_box`).
  [[nodiscard]] DstAction map_action(const SrcAction& a_src, const DstJoints& q_dst, ActionJacobian* J = nullptr) const {
    if (config_.refine_action) return map_action(a_src, q_dst, map_joints(q_dst), J);
    DstActionJacobianClip d_clip;
    const DstAction out = clip_to_unit_box<Scalar, dst_dof>(action_output(a_src, q_dst), J ? &d_clip : nullptr);
    if (J) *J = d_clip * action_input_jacobian(a_src, q_dst);
    return out;
  }
  /// `T_a` with the source joints `q_src = map_joints(q_dst)` already known (saves the `T_s` that
  /// `refine_action` needs; `q_src` is not read without it). `J`: as above.
  [[nodiscard]] DstAction map_action(const SrcAction& a_src, const DstJoints& q_dst, const SrcJoints& q_src,
                                     ActionJacobian* J = nullptr) const {
    const DstAction a0 = action_output(a_src, q_dst);
    DstActionJacobianClip d_clip;
    if (!config_.refine_action) {
      const DstAction out = clip_to_unit_box<Scalar, dst_dof>(a0, J ? &d_clip : nullptr);
      if (J) *J = d_clip * action_input_jacobian(a_src, q_dst);
      return out;
    }
    const ActionRefinement r = action_refinement(a_src, q_dst, q_src, a0);
    const DstAction out = clip_to_unit_box<Scalar, dst_dof>(r.apply(a0, a_src), J ? &d_clip : nullptr);
    if (J) *J = d_clip * (r.E * action_input_jacobian(a_src, q_dst) + r.F);
    return out;
  }
  /// `T_a^-1`: source action for target action `a_dst` at source joints `q_src`, scaled into [-1, 1]
  /// (with `refine_action`, refined at the target joints `unmap_joints(q_src)`).
  [[nodiscard]] SrcAction unmap_action(const DstAction& a_dst, const SrcJoints& q_src) const {
    Vector<Scalar, dst_dof + src_dof> x;
    x << a_dst, (config_.conditioned_action ? q_src : SrcJoints(SrcJoints::Zero()));
    const SrcAction a0 = tai_.forward(x);
    if (!config_.refine_action) return clip_to_unit_box<Scalar, src_dof>(a0);
    return clip_to_unit_box<Scalar, src_dof>(refinement(dst_, src_, a_dst, unmap_joints(q_src), q_src, a0).apply(a0, a_dst));
  }

  /// `MappingConfig::refine_action` at one state, as the affine map it is once its active set is
  /// known: the refined `T_a` output (before the box scaling) for source action `a_src` is
  /// `E a0 + F a_src + c` (`apply(a0, a_src)`), where `a0` is the `T_a` network's output at target
  /// joints `q_dst` and `q_src` the source joints (normalised) at which the source action is read.
  /// With `D` the identity without the locked joints' rows, `J` the target Jacobian without their
  /// columns, `J^+` its damped pseudo-inverse and `(G, c)` the null-space step that fits the box
  /// (`kinematics::null_space_box_fit`): `E = G (D - J^+ J)`, `F = (R_d / R_s) G J^+ J_s(pi q_src)`.
  /// The locked joints and the step's bounds depend on `a0` and `a_src`; the result holds for
  /// them (a fine-tuning chain differentiates through it with them fixed). Computed whatever
  /// `config().refine_action` says.
  using ActionRefinement = detail::ActionRefinementOf<Scalar, dst_dof, src_dof>;
  /// The `ActionRefinement` at target joints `q_dst`, source joints `q_src`, for source action
  /// `a_src` and `T_a` network output `a0`.
  [[nodiscard]] ActionRefinement action_refinement(const SrcAction& a_src, const DstJoints& q_dst, const SrcJoints& q_src,
                                                   const DstAction& a0) const {
    return refinement(src_, dst_, a_src, q_src, q_dst, a0);
  }

  /// `T_s` on a batch (M x B -> N x B), one matrix product per layer; the result is valid until
  /// the next batched call.
  template <class Derived>
  const Eigen::Matrix<Scalar, src_dof, Eigen::Dynamic>& map_joints_batch(const Eigen::MatrixBase<Derived>& q_dst) {
    joints_out_ = kinematics::wrap_normalized(ts_.forward(q_dst));
    if (config_.refine_iterations > 0)
      for (Index b = 0; b < joints_out_.cols(); ++b)
        joints_out_.col(b) = refine(dst_, src_, DstJoints(q_dst.col(b)), SrcJoints(joints_out_.col(b)));
    return joints_out_;
  }
  /// `T_a` on a batch: actions N x B at target joints M x B -> M x B, each column scaled into [-1, 1].
  template <class DerivedA, class DerivedQ>
  Eigen::Matrix<Scalar, dst_dof, Eigen::Dynamic> map_action_batch(const Eigen::MatrixBase<DerivedA>& a_src,
                                                                   const Eigen::MatrixBase<DerivedQ>& q_dst) {
    require(a_src.cols() == q_dst.cols(), "Mapping::map_action_batch: q_dst.cols()", q_dst.cols(),
            concat("must equal a_src.cols() = ", a_src.cols()));
    input_a_.resize(src_dof + dst_dof, a_src.cols());
    input_a_.topRows(src_dof) = a_src;
    if (config_.conditioned_action) input_a_.bottomRows(dst_dof) = q_dst;
    else input_a_.bottomRows(dst_dof).setZero();
    Eigen::Matrix<Scalar, dst_dof, Eigen::Dynamic> out = ta_.forward(input_a_);
    for (Index b = 0; b < out.cols(); ++b) {
      if (config_.refine_action) {
        const DstAction a0 = out.col(b);
        const DstJoints q = q_dst.col(b);
        const SrcAction a = a_src.col(b);
        out.col(b) = action_refinement(a, q, map_joints(q), a0).apply(a0, a);
      }
      const Scalar m = out.col(b).cwiseAbs().maxCoeff();
      if (m > Scalar(1)) out.col(b) /= m;
    }
    return out;
  }

  // ---- training ---------------------------------------------------------------------------------

  /// Fits the four networks on `pairs` of `d` with `config` (which also becomes this mapping's
  /// configuration; the networks are re-initialised from `config.seed`).
  ///
  /// Split: with two or more episodes, a seeded random `validation_fraction` of the *episodes*
  /// (at least one) is held out, so validation pairs come from unseen episodes; with one
  /// episode, a random fraction of the pairs. Then `epochs` passes of shuffled mini-batches of
  /// `batch_size` pairs (the last partial batch of an epoch is dropped when there is a full
  /// one), Adam per network with a linearly decaying step size and per-network gradient-norm
  /// clipping. Each batch also gets `kinematic_samples` uniformly drawn columns (see this file's
  /// description), from their own seeded stream. With `restarts` > 1 all of this is repeated
  /// from seeds derived from `seed` (split included), and the restart whose `T_s` does best on
  /// its held-out pairs is kept (`MappingReport::restart`).
  /// Throws `std::invalid_argument` for a bad config, no pairs, a pair index outside
  /// `d`, or a dataset recorded with other link lengths than this mapping's arms; `NumericalError`
  /// when a loss becomes non-finite.
  MappingReport fit(const Dataset& d, const IndexPairs& pairs, const Config& config);

  /// `fit` measures `MappingReport::train` on at most this many training pairs (every k-th).
  static constexpr std::size_t max_measured_train_pairs = 5000;

  /// The pairs `pairs` of `d` as a loss batch (joints from the observations' joint blocks).
  static void gather(const Dataset& d, const IndexPairs& pairs, Batch& out) {
    out.resize(static_cast<Index>(pairs.size()));
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const Index c = Index(k), i = pairs[k].src, j = pairs[k].dst;
      out.src_joints.col(c) = d.src_obs.col(i).template head<src_dof>();
      out.dst_joints.col(c) = d.dst_obs.col(j).template head<dst_dof>();
      out.src_actions.col(c) = d.src_act.col(i);
      out.dst_actions.col(c) = d.dst_act.col(j);
      out.action_mask[c] = (d.src_done[i] || d.dst_done[j]) ? Scalar(0) : Scalar(1);
    }
  }

  /// The loss of `mapping/loss.hxx` on `batch` with this mapping's configuration (weights
  /// and conditioning); zeroes the gradients, then leaves the loss gradient in `gradient()`.
  double loss_and_gradient(const Batch& batch) { return evaluate_loss(batch, true); }
  /// The loss on `batch`, without gradients (the gradients are left unspecified).
  double loss(const Batch& batch) { return evaluate_loss(batch, false); }

  /// All parameters: `T_s`, `T_s^-1`, `T_a`, `T_a^-1`, one after the other.
  [[nodiscard]] ParamVector parameters() const {
    ParamVector p(num_params);
    p << ts_.params(), tsi_.params(), ta_.params(), tai_.params();
    return p;
  }
  /// The gradient of the last `loss_and_gradient`, laid out as `parameters()`.
  [[nodiscard]] ParamVector gradient() const {
    ParamVector g(num_params);
    g << ts_.grads(), tsi_.grads(), ta_.grads(), tai_.grads();
    return g;
  }
  /// Replaces every parameter (layout of `parameters()`); throws `std::invalid_argument` on a
  /// wrong length.
  void set_parameters(const ParamVector& p) {
    require(p.size() == num_params, "Mapping::set_parameters: size", p.size(), concat("must be ", num_params));
    Index o = 0;
    ts_.params() = p.segment(o, JointNet::num_params);
    o += JointNet::num_params;
    tsi_.params() = p.segment(o, JointInverseNet::num_params);
    o += JointInverseNet::num_params;
    ta_.params() = p.segment(o, ActionNet::num_params);
    o += ActionNet::num_params;
    tai_.params() = p.segment(o, ActionInverseNet::num_params);
  }

  // ---- files ------------------------------------------------------------------------------------

  /// The container kind of a mapping file.
  static constexpr std::string_view file_kind = "mapping";
  /// The shape tag of this mapping type's files, e.g. `src_dof=2 dst_dof=3 hidden=64 scalar=float32`.
  [[nodiscard]] static std::string shape_tag() {
    return concat("src_dof=", src_dof, " dst_dof=", dst_dof, " hidden=", Hidden, " scalar=", detail::scalar_tag<Scalar>());
  }

  /// Writes the mapping (configuration, both arms' link lengths, all parameters) to `path`
  /// atomically, as a container of kind `mapping` with `shape_tag()`.
  void save(const std::filesystem::path& path) const;

  /// Reads a mapping written by `save` for the same arm sizes, hidden width and scalar type.
  /// Throws `IoError` when the file cannot be read and `FormatError` when it is refused (bad
  /// magic, version, truncated, checksum, another kind, a mapping between other arms, naming each
  /// size that differs, or an inconsistent payload).
  [[nodiscard]] static Mapping load(const std::filesystem::path& path);

  // ---- accessors --------------------------------------------------------------------------------

  /// The configuration (of the last `fit`, or the constructor's).
  [[nodiscard]] const Config& config() const noexcept { return config_; }
  /// Changes `config().refine_iterations` (inference only; see `MappingConfig`), validated.
  void set_refine_iterations(int iterations) {
    Config c = config_;
    c.refine_iterations = iterations;
    c.validate();
    config_ = c;
  }
  /// Changes `config().refine_action` (inference only; see `MappingConfig`).
  void set_refine_action(bool refine) noexcept { config_.refine_action = refine; }
  /// The source arm.
  [[nodiscard]] const SrcArm& source() const noexcept { return src_; }
  /// The target arm.
  [[nodiscard]] const DstArm& target() const noexcept { return dst_; }
  /// `T_s`.
  [[nodiscard]] const JointNet& joint_net() const noexcept { return ts_; }
  /// `T_s^-1`.
  [[nodiscard]] const JointInverseNet& joint_inverse_net() const noexcept { return tsi_; }
  /// `T_a`.
  [[nodiscard]] const ActionNet& action_net() const noexcept { return ta_; }
  /// `T_a^-1`.
  [[nodiscard]] const ActionInverseNet& action_inverse_net() const noexcept { return tai_; }

 private:
  // `guess` (normalised joints of arm `to`) refined by `refine_iterations` damped-least-squares
  // iterations towards the end effector of arm `from` at `q_from` (normalised), in reaches.
  template <class From, class To>
  Vector<Scalar, To::dof> refine(const From& from, const To& to, const Vector<Scalar, From::dof>& q_from,
                                 const Vector<Scalar, To::dof>& guess) const {
    if (config_.refine_iterations <= 0) return guess;
    const typename To::Point p = from.end_effector(q_from * pi_v<Scalar>) * (to.reach() / from.reach());
    IkOptions opt;
    opt.max_iterations = config_.refine_iterations;
    opt.tolerance = 1e-7;
    return wrap_joints(Vector<Scalar, To::dof>(to.inverse_kinematics_from(p, guess * pi_v<Scalar>, opt).q / pi_v<Scalar>));
  }

  using DstActionJacobianClip = Eigen::Matrix<Scalar, dst_dof, dst_dof>;

  // d (the `T_a` network's output) / d a_src.
  ActionJacobian action_input_jacobian(const SrcAction& a_src, const DstJoints& q_dst) const {
    Vector<Scalar, src_dof + dst_dof> x;
    x << a_src, (config_.conditioned_action ? q_dst : DstJoints(DstJoints::Zero()));
    return ta_.jacobian(x).template leftCols<src_dof>();
  }

  // The `T_a` network's output (before the box scaling).
  DstAction action_output(const SrcAction& a_src, const DstJoints& q_dst) const {
    Vector<Scalar, src_dof + dst_dof> x;
    x << a_src, (config_.conditioned_action ? q_dst : DstJoints(DstJoints::Zero()));
    return ta_.forward(x);
  }

  // `refine_action` from arm `from` (action `a` at normalised joints `q_from_n`) to arm `to`
  // (network output `a0` at `q_to_n`): the refined action E a0 + F a + c, joints at a limit that
  // it pushes further out locked one pass at a time (at most K passes), then the null-space step
  // that fits the box, a joint at a limit kept from moving outwards.
  template <class From, class To>
  detail::ActionRefinementOf<Scalar, To::dof, From::dof> refinement(const From& from, const To& to,
                                                                    const Vector<Scalar, From::dof>& a,
                                                                    const Vector<Scalar, From::dof>& q_from_n,
                                                                    const Vector<Scalar, To::dof>& q_to_n,
                                                                    const Vector<Scalar, To::dof>& a0) const {
    constexpr int K = To::dof;
    const typename To::Configuration q_to = q_to_n * pi_v<Scalar>;
    const Eigen::Matrix<Scalar, 2, From::dof> Jf = from.jacobian(q_from_n * pi_v<Scalar>) * (to.reach() / from.reach());
    typename To::Jacobian J = to.jacobian(q_to);
    Vector<Scalar, K> keep = Vector<Scalar, K>::Ones();
    detail::ActionRefinementOf<Scalar, To::dof, From::dof> r;
    const Vector<Scalar, K> out =
        kinematics::solve_with_joint_locking<Scalar, K>(J, keep, q_to, [&](const typename To::Jacobian& Jl) {
          const Eigen::Matrix<Scalar, K, 2> P = kinematics::damped_pseudo_inverse<Scalar, K>(Jl, to.reach());
          r.E = keep.asDiagonal();
          r.E -= P * Jl;
          r.F = P * Jf;
          return Vector<Scalar, K>(r.E * a0 + r.F * a);
        });
    Vector<Scalar, K> lo = -Vector<Scalar, K>::Ones(), hi = Vector<Scalar, K>::Ones();
    for (int i = 0; i < K; ++i) {
      if (keep[i] == Scalar(0)) continue;
      if (kinematics::at_upper_limit(q_to[i])) hi[i] = 0;
      if (kinematics::at_lower_limit(q_to[i])) lo[i] = 0;
    }
    const kinematics::AffineMap<Scalar, K> step = kinematics::null_space_box_fit<Scalar, K>(J, keep, to.reach(), out, lo, hi);
    r.E = step.G * r.E;
    r.F = step.G * r.F;
    r.c = step.c;
    return r;
  }

  template <class Net>
  static void read_params(ByteReader& r, Net& net, std::string_view what) {
    const auto p = r.read_matrix<typename Net::ParamVector>(what);
    if (p.size() != Net::num_params)
      throw FormatError(concat("corrupt data: ", what, " has ", p.size(), " entries, expected ", Net::num_params));
    if (!p.allFinite()) throw FormatError(concat("corrupt data: ", what, " are not finite"));
    net.params() = p;
  }

  template <class Net>
  void apply(Adam<Scalar>& opt, Net& net, Scalar lr) {
    if (config_.max_grad_norm > 0) clip_grad_norm(net.grads(), config_.max_grad_norm);
    opt.step(net.params(), net.grads(), lr);
  }

  // One fit from networks initialised from `seed`: `epochs` passes of shuffled mini-batches of
  // `all` (plus the kinematic samples), Adam per network; returns the mean loss of every epoch
  // and sets `steps` to the Adam steps taken per network.
  std::vector<double> train_from(std::uint64_t seed, const Batch& all, Index& steps);

  void check_links(const Dataset& d) const {
    for (int i = 0; i < src_dof; ++i)
      require(std::abs(d.src_links[i] - src_.length(i)) <= Scalar(1e-5) * src_.reach(),
              concat("Mapping::fit: dataset source link ", i), d.src_links[i],
              concat("differs from the mapping's source arm link ", src_.length(i)));
    for (int i = 0; i < dst_dof; ++i)
      require(std::abs(d.dst_links[i] - dst_.length(i)) <= Scalar(1e-5) * dst_.reach(),
              concat("Mapping::fit: dataset target link ", i), d.dst_links[i],
              concat("differs from the mapping's target arm link ", dst_.length(i)));
  }

  // The loss of `mapping/loss.hxx`; gradients into the networks' grads() when `grad`.
  double evaluate_loss(const Batch& b, bool grad);

  SrcArm src_;
  DstArm dst_;
  Config config_;
  JointNet ts_;
  JointInverseNet tsi_;
  ActionNet ta_;
  ActionInverseNet tai_;
  JointNet pre_ts_;  // copies for the first pass of the loss (see evaluate_loss)
  JointInverseNet pre_tsi_;
  ActionNet pre_ta_;
  ActionInverseNet pre_tai_;
  // Workspaces of the loss (resized only when the batch size changes).
  Eigen::Matrix<Scalar, src_dof, Eigen::Dynamic> y1_, g_s_, u2_, g_ai_, tmp_ai_;
  Eigen::Matrix<Scalar, dst_dof, Eigen::Dynamic> y2_, g_si_, tmp_si_, in_s_, u1_, g_a_;
  Eigen::Matrix<Scalar, src_dof, Eigen::Dynamic> in_si_;
  Eigen::Matrix<Scalar, src_dof + dst_dof, Eigen::Dynamic> in_a_, in_ai_, input_a_;
  Eigen::Matrix<Scalar, src_dof, Eigen::Dynamic> joints_out_;
};

}  // namespace armxfer
