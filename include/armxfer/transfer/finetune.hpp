#pragma once
/// @file
/// @brief Fine-tuning a transferred policy with PPO: `TransferChainNet` (the differentiable chain
/// `T_a(mu(T_s(s)))` as one network) and `make_finetune_policy`.
///
/// A transferred policy is fine-tuned on the target arm as a `GaussianPolicy<TransferChainNet>`:
/// the Gaussian head sits in the target action space and its mean is the transferred action
/// `clip_box(T_a(clamp(mu(normalize_src(T_s(q), task))), q))`, exactly what `Transferred::act`
/// computes, so the fine-tuning curve starts at the zero-shot score. Every parameter on the chain
/// is trained by the unchanged `PPO<Policy, Critic>`: the source policy's mean network and, for a
/// learned `Mapping`, the `T_s` and `T_a` networks; `freeze_policy(true)` keeps the source network
/// fixed. The source policy's observation normaliser stays frozen inside the chain and the
/// `GaussianPolicy` around it normalises nothing (`normalize_input = false`).
#include <armxfer/core/error.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/rl/gaussian_policy.hpp>
#include <armxfer/transfer/arm_mapping.hpp>
#include <armxfer/transfer/differentiable_mapping.hpp>
#include <armxfer/transfer/mapping.hpp>
#include <armxfer/transfer/naive_mapping.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <type_traits>

namespace armxfer {

namespace detail {

/// True for the learned `Mapping` (its `T_s` and `T_a` networks are trainable in a chain).
template <class Map>
concept LearnedArmMapping = ArmMapping<Map> && requires(const Map& m) {
  m.joint_net();
  m.action_net();
  { m.config().conditioned_action } -> std::convertible_to<bool>;
  { m.config().refine_iterations } -> std::convertible_to<int>;
  { m.config().refine_action } -> std::convertible_to<bool>;
};

/// d clip_box(z) / dz applied to an upstream gradient `g` (vector-Jacobian product), where
/// `clip_box(z) = z / max(1, |z|_inf)`: the transpose of `clip_to_unit_box`'s Jacobian, applied
/// without forming it.
template <class Scalar, int K>
Vector<Scalar, K> clip_box_backward(const Vector<Scalar, K>& z, const Vector<Scalar, K>& g) {
  Index k = 0;
  const Scalar m = z.cwiseAbs().maxCoeff(&k);
  if (!(m > Scalar(1))) return g;
  // y = z / m with m = |z_k|:  dy/dz = I / m - z e_k^T sign(z_k) / m^2.
  Vector<Scalar, K> out = g / m;
  out[k] -= (g.dot(z) / (m * m)) * (z[k] >= 0 ? Scalar(1) : Scalar(-1));
  return out;
}

/// The input gradient of `net` for the output gradient `g` after its forward on the same batch.
/// `train`: its parameter gradient is zeroed and recomputed too; otherwise
/// `armxfer::backward_input` (no parameter gradient where the network can skip it).
template <class Net, class G>
decltype(auto) input_gradient(Net& net, const G& g, bool train) {
  if (!train) return armxfer::backward_input(net, g);
  net.zero_grad();
  return net.backward(g);
}

/// The trainable networks a chain holds for mapping `Map`: none (`char` placeholders) for a fixed mapping.
template <class Map, bool Learned = LearnedArmMapping<Map>>
struct ChainMappingNets {
  using JointNet = char;   ///< No `T_s` network.
  using ActionNet = char;  ///< No `T_a` network.
  static constexpr Index num_params = 0;  ///< No parameters.
};
/// For a learned mapping: its `T_s` and `T_a` network types.
template <class Map>
struct ChainMappingNets<Map, true> {
  using JointNet = typename Map::JointNet;    ///< `T_s`.
  using ActionNet = typename Map::ActionNet;  ///< `T_a`.
  static constexpr Index num_params = Index(JointNet::num_params) + ActionNet::num_params;  ///< Their parameters.
};

}  // namespace detail

/// The transferred policy `T_a(mu(T_s(s)))` as one differentiable network over raw target
/// observations (`DifferentiableNet`), for fine-tuning with `PPO`.
///
/// Sizes: `in_dim = M + TaskDim` (the target observation), `out_dim = M`, with `TaskDim =
/// PolicyNet::in_dim - N`. Forward, per column: `q` = the M target joints, `s = T_s(q)` (learned:
/// the wrapped `T_s` network output, then the mapping's `refine_iterations` of damped least squares
/// as a correction that the gradient treats as constant; fixed mappings: `map.map_joints`), the
/// source observation `[s, task]` normalised by the source policy's frozen normaliser, `mu` = the
/// source mean network on it, clamped to [-1, 1] as `GaussianPolicy::act` does, then `T_a(mu, q)`
/// (learned, with `refine_action`: the network output `a0` refined to `E a0 + F mu + c` by
/// `Mapping::action_refinement` at `s`) and `clip_to_unit_box`.
///
/// Backward: exact through the networks, the clamp and the box scaling; through the action
/// refinement with its active set (locked joints, the null-space step's bounds) fixed, `E`, `F`
/// and `c` taken as constants of `s` (as the
/// refinement of `T_s` is). Through a fixed mapping's `T_a` (a `DifferentiableArmMapping`, e.g.
/// `AnalyticMapping`, piecewise smooth with joint-limit locking): `J^T g` with the mapping's
/// Jacobian `J = d T_a / d a_src`, computed in `backward` only (rollouts call `forward` alone).
///
/// Parameters: one contiguous buffer `[policy net | T_s net | T_a net]` (the mapping networks only
/// for a learned mapping). Writes through the non-const `params()` are seen by the next forward.
/// `forward` on one column is `const` but refreshes the sub-networks from `params()` when needed,
/// so one object must not be used from two threads at once (PPO uses one copy per worker).
template <DifferentiableNet PolicyNet, ArmMapping Map>
class TransferChainNet {
  static_assert(detail::LearnedArmMapping<Map> || DifferentiableArmMapping<Map>,
                "TransferChainNet<PolicyNet, Map>: a fixed mapping must model DifferentiableArmMapping "
                "(map_action(a_src, q_dst, ActionJacobian*)), so that fine-tuning can back-propagate through T_a");

 public:
  using Scalar = typename PolicyNet::Scalar;                         ///< Scalar type.
  static constexpr int src_dof = Map::source_arm::dof;               ///< N.
  static constexpr int dst_dof = Map::target_arm::dof;               ///< M.
  static constexpr int task_dim = PolicyNet::in_dim - src_dof;       ///< Task block size.
  static constexpr int in_dim = dst_dof + task_dim;                  ///< Target observation size.
  static constexpr int out_dim = dst_dof;                            ///< Target action size.
  static constexpr bool learned = detail::LearnedArmMapping<Map>;    ///< Whether `T_s`, `T_a` train.
  static_assert(std::is_same_v<Scalar, typename Map::Scalar>,
                "TransferChainNet: the policy network and the mapping must use the same scalar type");
  static_assert(PolicyNet::out_dim == src_dof,
                "TransferChainNet: the policy network's output size must equal the mapping's source dof");
  static_assert(task_dim > 0, "TransferChainNet: the policy network's input must be the source joints plus a task block");
  using ParamVector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;      ///< All parameters, flat.
  using InputBatch = Eigen::Matrix<Scalar, in_dim, Eigen::Dynamic>;  ///< Target observations.
  using OutputBatch = Eigen::Matrix<Scalar, out_dim, Eigen::Dynamic>;///< Target action means.

  /// The chain of the source policy `policy` (its mean network and, when it normalises its input,
  /// its normaliser, frozen) through `map`.
  template <class Policy>
  TransferChainNet(const Policy& policy, Map map)
      : map_(std::move(map)), net_(policy.net), normalize_(policy.normalize_input), normalizer_(policy.normalizer) {
    if constexpr (learned) {
      ts_ = map_.joint_net();
      ta_ = map_.action_net();
    }
    params_.resize(num_params);
    gather(params_);
    grads_ = ParamVector::Zero(num_params);
  }

  /// Number of parameters: the policy network's, plus `T_s` and `T_a`'s for a learned mapping.
  static constexpr Index num_params = Index(PolicyNet::num_params) + detail::ChainMappingNets<Map>::num_params;

  /// All parameters (policy network first), a view: assign to it, do not resize it; writes are
  /// picked up by the next forward.
  [[nodiscard]] Eigen::Map<ParamVector> params() noexcept {
    dirty_ = true;
    return Eigen::Map<ParamVector>(params_.data(), params_.size());
  }
  /// All parameters, read-only.
  [[nodiscard]] const ParamVector& params() const noexcept { return params_; }
  /// The accumulated gradient, same layout as `params()`.
  [[nodiscard]] Eigen::Map<ParamVector> grads() noexcept { return Eigen::Map<ParamVector>(grads_.data(), grads_.size()); }
  /// The accumulated gradient, read-only.
  [[nodiscard]] const ParamVector& grads() const noexcept { return grads_; }
  /// Zeroes the gradient.
  void zero_grad() { grads_.setZero(); }

  /// Keeps the source policy's network fixed (`backward` leaves its block of `grads()` alone and
  /// computes only the input gradient it needs, if any).
  void freeze_policy(bool frozen) noexcept { freeze_policy_ = frozen; }
  /// Whether the source policy's network is frozen.
  [[nodiscard]] bool policy_frozen() const noexcept { return freeze_policy_; }
  /// Keeps a learned mapping's `T_s` and `T_a` networks fixed (`backward` computes no gradient
  /// for them: `T_a`'s input gradient only, nothing through `T_s`).
  /// With `refine_iterations > 0` the refined `T_s` barely depends on its network, so its gradient
  /// (taken as if the refinement were the identity) only moves the network away from where the
  /// refinement converges.
  void freeze_mapping(bool frozen) noexcept { freeze_mapping_ = frozen; }
  /// Whether `freeze_mapping(true)` is in effect (a fixed mapping has no networks to train either way).
  [[nodiscard]] bool mapping_frozen() const noexcept { return freeze_mapping_; }
  /// The mapping (for a learned one: as constructed; the fine-tuned networks are in `params()`).
  [[nodiscard]] const Map& mapping() const noexcept { return map_; }

  /// The chain on a batch of target observations; the result is valid until the next call.
  template <class Derived>
    requires(Derived::ColsAtCompileTime != 1)
  const OutputBatch& forward(const Eigen::MatrixBase<Derived>& x) {
    static_assert(Derived::RowsAtCompileTime == Eigen::Dynamic || Derived::RowsAtCompileTime == in_dim,
                  "TransferChainNet::forward: the input batch must have in_dim rows");
    require(x.rows() == in_dim, "TransferChainNet::forward: x.rows()", x.rows(), concat("must equal in_dim = ", in_dim));
    sync();
    const Index B = x.cols();
    q_.resize(dst_dof, B);
    q_ = x.topRows(dst_dof);
    src_obs_.resize(PolicyNet::in_dim, B);
    if constexpr (learned) {
      const auto& s = ts_.forward(q_);
      for (Index b = 0; b < B; ++b)
        src_obs_.col(b).template head<src_dof>() = refine(wrap_joints<Scalar, src_dof>(Vector<Scalar, src_dof>(s.col(b))), b);
    } else {
      for (Index b = 0; b < B; ++b)
        src_obs_.col(b).template head<src_dof>() = map_.map_joints(Vector<Scalar, dst_dof>(q_.col(b)));
    }
    src_obs_.bottomRows(task_dim) = x.bottomRows(task_dim);
    src_joints_ = src_obs_.topRows(src_dof);
    if (normalize_) {
      // The normaliser's own formula, keeping where it clips (zero gradient there) for backward.
      const Scalar clip = normalizer_.clip();
      src_in_ = ((src_obs_.colwise() - normalizer_.shift()).array().colwise() * normalizer_.scale().array()).matrix();
      clip_mask_ = (src_in_.array().abs() <= clip).template cast<Scalar>();
      src_in_ = src_in_.cwiseMax(-clip).cwiseMin(clip);
    } else {
      src_in_ = src_obs_;
    }
    mu_ = net_.forward(src_in_);
    mu_c_ = mu_.cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
    pre_.resize(dst_dof, B);
    out_.resize(dst_dof, B);
    if constexpr (learned) {
      ta_in_.resize(src_dof + dst_dof, B);
      ta_in_.topRows(src_dof) = mu_c_;
      if (map_.config().conditioned_action) ta_in_.bottomRows(dst_dof) = q_;
      else ta_in_.bottomRows(dst_dof).setZero();
      pre_ = ta_.forward(ta_in_);
      if (map_.config().refine_action) {
        refine_E_.resize(dst_dof * dst_dof, B);
        refine_F_.resize(dst_dof * src_dof, B);
        for (Index b = 0; b < B; ++b) {
          const Vector<Scalar, dst_dof> a0 = pre_.col(b);
          const Vector<Scalar, src_dof> mu = mu_c_.col(b);
          const auto r = map_.action_refinement(mu, Vector<Scalar, dst_dof>(q_.col(b)), Vector<Scalar, src_dof>(src_joints_.col(b)), a0);
          Eigen::Map<Eigen::Matrix<Scalar, dst_dof, dst_dof>>(refine_E_.col(b).data()) = r.E;
          Eigen::Map<Eigen::Matrix<Scalar, dst_dof, src_dof>>(refine_F_.col(b).data()) = r.F;
          pre_.col(b) = r.apply(a0, mu);
        }
      }
    } else {
      for (Index b = 0; b < B; ++b) pre_.col(b) = fixed_action(Vector<Scalar, src_dof>(mu_c_.col(b)), b);
    }
    for (Index b = 0; b < B; ++b) out_.col(b) = clip_to_unit_box<Scalar, dst_dof>(Vector<Scalar, dst_dof>(pre_.col(b)));
    return out_;
  }

  /// The chain on one target observation (what `GaussianPolicy::act` calls).
  template <class Derived>
    requires(Derived::ColsAtCompileTime == 1)
  [[nodiscard]] Vector<Scalar, out_dim> forward(const Eigen::MatrixBase<Derived>& x) const {
    sync();
    const Vector<Scalar, dst_dof> q = x.template head<dst_dof>();
    Vector<Scalar, PolicyNet::in_dim> o;
    if constexpr (learned) o.template head<src_dof>() = refine_one(wrap_joints<Scalar, src_dof>(ts_.forward(q)), q);
    else o.template head<src_dof>() = map_.map_joints(q);
    const Vector<Scalar, src_dof> qs = o.template head<src_dof>();
    o.template tail<task_dim>() = x.template tail<task_dim>();
    if (normalize_) o = normalizer_.normalize(o);
    const Vector<Scalar, src_dof> mu = net_.forward(o).cwiseMax(Scalar(-1)).cwiseMin(Scalar(1));
    Vector<Scalar, dst_dof> a;
    if constexpr (learned) {
      Vector<Scalar, src_dof + dst_dof> in;
      in << mu, (map_.config().conditioned_action ? q : Vector<Scalar, dst_dof>(Vector<Scalar, dst_dof>::Zero()));
      a = ta_.forward(in);
      if (map_.config().refine_action) {
        const auto r = map_.action_refinement(mu, q, qs, a);
        a = r.apply(a, mu);
      }
    } else {
      a = fixed_action_at(mu, q, qs);
    }
    return clip_to_unit_box<Scalar, dst_dof>(a);
  }

  /// Backward pass after the batched `forward` on the same batch: accumulates into `grads()`.
  template <class Derived>
  void backward(const Eigen::MatrixBase<Derived>& d_out) {
    const Index B = out_.cols();
    require(d_out.rows() == out_dim && d_out.cols() == B, "TransferChainNet::backward: d_out.cols()", d_out.cols(),
            concat("must be the last forward's batch ", B, " with ", out_dim, " rows"));
    if (freeze_policy_ && (!learned || freeze_mapping_)) return;  // nothing on the chain trains
    d_pre_.resize(dst_dof, B);
    for (Index b = 0; b < B; ++b)
      d_pre_.col(b) = detail::clip_box_backward<Scalar, dst_dof>(Vector<Scalar, dst_dof>(pre_.col(b)),
                                                                   Vector<Scalar, dst_dof>(d_out.col(b)));
    d_mu_.resize(src_dof, B);
    if constexpr (learned) {
      if (map_.config().refine_action) {
        // Through E a0 + F mu + c with the active set fixed: d a0 = E^T d_pre, and F^T d_pre
        // reaches mu directly.
        d_a0_.resize(dst_dof, B);
        for (Index b = 0; b < B; ++b)
          d_a0_.col(b) = Eigen::Map<const Eigen::Matrix<Scalar, dst_dof, dst_dof>>(refine_E_.col(b).data()).transpose() *
                         d_pre_.col(b);
        d_mu_ = detail::input_gradient(ta_, d_a0_, !freeze_mapping_).topRows(src_dof);
        for (Index b = 0; b < B; ++b)
          d_mu_.col(b) += Eigen::Map<const Eigen::Matrix<Scalar, dst_dof, src_dof>>(refine_F_.col(b).data()).transpose() *
                          d_pre_.col(b);
      } else {
        d_mu_ = detail::input_gradient(ta_, d_pre_, !freeze_mapping_).topRows(src_dof);
      }
    } else {
      for (Index b = 0; b < B; ++b) d_mu_.col(b) = fixed_action_jacobian(b).transpose() * d_pre_.col(b);
    }
    // Through the clamp of the mean to [-1, 1].
    d_mu_ = (mu_.array().abs() <= Scalar(1)).select(d_mu_, Scalar(0));
    if (!learned || freeze_mapping_) {
      // Nothing before the policy network trains (and it does, or backward returned above): its
      // parameter gradient alone.
      net_.zero_grad();
      armxfer::backward_params(net_, d_mu_);
      grads_.head(PolicyNet::num_params) += net_.grads();
      return;
    }
    const auto& d_src_in = detail::input_gradient(net_, d_mu_, !freeze_policy_);
    Index off = 0;
    if (!freeze_policy_) grads_.segment(off, PolicyNet::num_params) += net_.grads();
    off += PolicyNet::num_params;
    if constexpr (learned) {
      // d L / d s: through the normaliser (scale, zero where clipped), then T_s (wrap and the
      // refinement correction have derivative 1).
      Eigen::Matrix<Scalar, src_dof, Eigen::Dynamic> d_s = d_src_in.topRows(src_dof);
      if (normalize_) d_s = (d_s.array().colwise() * normalizer_.scale().template head<src_dof>().array() * clip_mask_.topRows(src_dof).array()).matrix();
      ts_.zero_grad();
      ts_.backward(d_s);
      grads_.segment(off, Map::JointNet::num_params) += ts_.grads();
      off += Map::JointNet::num_params;
      grads_.segment(off, Map::ActionNet::num_params) += ta_.grads();
    }
  }

 private:
  void gather(ParamVector& out) const {
    Index off = 0;
    out.segment(off, PolicyNet::num_params) = net_.params();
    off += PolicyNet::num_params;
    if constexpr (learned) {
      out.segment(off, Map::JointNet::num_params) = ts_.params();
      off += Map::JointNet::num_params;
      out.segment(off, Map::ActionNet::num_params) = ta_.params();
    }
  }

  // Copies `params_` into the sub-networks when it may have been written.
  void sync() const {
    if (!dirty_) return;
    Index off = 0;
    net_.params() = params_.segment(off, PolicyNet::num_params);
    off += PolicyNet::num_params;
    if constexpr (learned) {
      ts_.params() = params_.segment(off, Map::JointNet::num_params);
      off += Map::JointNet::num_params;
      ta_.params() = params_.segment(off, Map::ActionNet::num_params);
    }
    dirty_ = false;
  }

  // Learned T_s: the mapping's damped-least-squares refinement of the network output `s` for
  // column b of the batch (a correction without gradient).
  Vector<Scalar, src_dof> refine(const Vector<Scalar, src_dof>& s, Index b) const {
    return refine_one(s, Vector<Scalar, dst_dof>(q_.col(b)));
  }
  Vector<Scalar, src_dof> refine_one(const Vector<Scalar, src_dof>& s, const Vector<Scalar, dst_dof>& q) const {
    if constexpr (learned) return map_.refine_source_joints(q, s);
    else {
      (void)q;
      return s;
    }
  }

  Vector<Scalar, dst_dof> fixed_action_at(const Vector<Scalar, src_dof>& a, const Vector<Scalar, dst_dof>& q,
                                          const Vector<Scalar, src_dof>& qs) const {
    if constexpr (requires { map_.map_action(a, q, qs); }) return map_.map_action(a, q, qs);
    else return map_.map_action(a, q);
  }
  Vector<Scalar, dst_dof> fixed_action(const Vector<Scalar, src_dof>& a, Index b) const {
    return fixed_action_at(a, Vector<Scalar, dst_dof>(q_.col(b)), Vector<Scalar, src_dof>(src_joints_.col(b)));
  }
  // d T_a / d a of a fixed mapping at column b of the last batched forward.
  Eigen::Matrix<Scalar, dst_dof, src_dof> fixed_action_jacobian(Index b) const {
    Eigen::Matrix<Scalar, dst_dof, src_dof> J;
    const Vector<Scalar, src_dof> a = mu_c_.col(b);
    const Vector<Scalar, dst_dof> q = q_.col(b);
    if constexpr (requires { map_.map_action(a, q, Vector<Scalar, src_dof>(), &J); })
      static_cast<void>(map_.map_action(a, q, Vector<Scalar, src_dof>(src_joints_.col(b)), &J));
    else
      static_cast<void>(map_.map_action(a, q, &J));
    return J;
  }

  Map map_;
  mutable PolicyNet net_;
  mutable typename detail::ChainMappingNets<Map>::JointNet ts_{};
  mutable typename detail::ChainMappingNets<Map>::ActionNet ta_{};
  bool normalize_ = true;
  RunningNormalizer<PolicyNet::in_dim, Scalar> normalizer_;  // the source policy's, frozen
  ParamVector params_, grads_;
  mutable bool dirty_ = false;
  bool freeze_policy_ = false;
  bool freeze_mapping_ = false;
  // Workspace of the last batched forward.
  Eigen::Matrix<Scalar, dst_dof, Eigen::Dynamic> q_, pre_, d_pre_, d_a0_;
  // Learned mapping with refine_action: each column's E and F (column-major), for backward.
  Eigen::Matrix<Scalar, dst_dof * dst_dof, Eigen::Dynamic> refine_E_;
  Eigen::Matrix<Scalar, dst_dof * src_dof, Eigen::Dynamic> refine_F_;
  Eigen::Matrix<Scalar, PolicyNet::in_dim, Eigen::Dynamic> src_obs_, src_in_, clip_mask_;
  Eigen::Matrix<Scalar, src_dof, Eigen::Dynamic> src_joints_, mu_, mu_c_, d_mu_;
  Eigen::Matrix<Scalar, src_dof + dst_dof, Eigen::Dynamic> ta_in_;
  OutputBatch out_;
};

/// The `GaussianPolicy` that fine-tunes `Transferred<Policy, Map>`: mean `TransferChainNet` of
/// `policy` through `map`, no input normalisation, and a log-std in the target action space set to
/// the mean of the source policy's log-std (so exploration starts where the source ended).
/// `freeze_source` / `freeze_mapping`: see `TransferChainNet::freeze_policy` / `freeze_mapping`.
template <class Policy, ArmMapping Map>
GaussianPolicy<TransferChainNet<typename Policy::net_type, Map>> make_finetune_policy(const Policy& policy, Map map,
                                                                                     bool freeze_source = false,
                                                                                     bool freeze_mapping = false) {
  using Chain = TransferChainNet<typename Policy::net_type, Map>;
  using LogStd = Vector<typename Policy::Scalar, Chain::out_dim>;
  GaussianPolicy<Chain> p{Chain(policy, std::move(map)), LogStd::Constant(policy.log_std.mean()),
                          RunningNormalizer<Chain::in_dim, typename Policy::Scalar>(), false};
  p.net.freeze_policy(freeze_source);
  p.net.freeze_mapping(freeze_mapping);
  return p;
}

}  // namespace armxfer
