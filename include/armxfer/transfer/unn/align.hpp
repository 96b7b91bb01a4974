#pragma once
/// @file
/// @brief LS-UNN latent alignment (Mounsif et al. 2020; see transfer/unn.hpp): `UnnAlignConfig`
/// (reflected), `UnnAlignLosses`, `UnnAlignReport`, `measure_unn_alignment` and `align_unn`, which
/// trains a target Reach UNN's encoder and decoder on aligned trajectory pairs of an
/// `AlignedDataset` (latent term `|z_t - z_s|^2`, action term `|mu_t - a_dst|^2` in the network's
/// action units, i.e. joint increments) with its task module frozen.
#include <armxfer/core/error.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/env/task.hpp>
#include <armxfer/nn/adam.hpp>
#include <armxfer/rl/gaussian_policy.hpp>
#include <armxfer/transfer/aligned.hpp>
#include <armxfer/transfer/alignment.hpp>
#include <armxfer/transfer/unn/network.hpp>
#include <armxfer/transfer/unn/size_checks.hpp>

#include <boost/hana/adapt_struct.hpp>
#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

namespace armxfer {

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
