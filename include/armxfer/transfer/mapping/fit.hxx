#pragma once
/// @file
/// @brief `Mapping::initialize`, `Mapping::fit` and its training loop (the definitions; declared in
/// `mapping/model.hpp`).
#include <armxfer/transfer/mapping/model.hpp>
#include <armxfer/transfer/alignment.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>
#include <vector>

namespace armxfer {

// The heavy members, defined outside the class: an inline (in-class) member is instantiated even
// under an `extern template` declaration, and these ones <armxfer/instances.txx> keeps out.

template <class SrcArm, class DstArm, int Hidden>
void Mapping<SrcArm, DstArm, Hidden>::initialize(std::uint64_t seed) {
  Rng r0(derive_seed(seed, 10)), r1(derive_seed(seed, 11)), r2(derive_seed(seed, 12)), r3(derive_seed(seed, 13));
  ts_.init_orthogonal(r0);
  tsi_.init_orthogonal(r1);
  ta_.init_orthogonal(r2);
  tai_.init_orthogonal(r3);
}

template <class SrcArm, class DstArm, int Hidden>
MappingReport Mapping<SrcArm, DstArm, Hidden>::fit(const Dataset& d, const IndexPairs& pairs, const Config& config) {
  config.validate();
  require(!pairs.empty(), "Mapping::fit: pairs.size()", pairs.size(), "must be > 0");
  check_links(d);
  for (const IndexPair& p : pairs)
    require(p.src >= 0 && p.src < d.size() && p.dst >= 0 && p.dst < d.size(), "Mapping::fit: pair",
            concat(p.src, ",", p.dst), concat("indices must be in [0, ", d.size(), ")"));
  config_ = config;
  const auto t0 = std::chrono::steady_clock::now();
  MappingReport rep;
  IndexPairs train, valid;
  ParamVector best;
  for (int r = 0; r < config_.restarts; ++r) {
    // Restart 0 draws from `seed` itself, so that one restart is the fit as it was before.
    const std::uint64_t seed = r == 0 ? config_.seed : derive_seed(config_.seed, 100 + std::uint64_t(r));
    IndexPairs tr, va;
    split_train_validation(d, pairs, config_.validation_fraction, seed, tr, va);
    Batch all;
    gather(d, tr, all);
    Index steps = 0;
    std::vector<double> history = train_from(seed, all, steps);
    const MappingErrors held = measure_mapping(*this, d, va.empty() ? tr : va, src_, dst_);
    const double error = held.joint_pair_error;
    if (!std::isfinite(error))
      throw NumericalError(concat("Mapping::fit: non-finite held-out joint pair error ", error, " after restart ", r));
    rep.restart_errors.push_back(error);
    if (r == 0 || error < rep.restart_errors[std::size_t(rep.restart)]) {
      rep.restart = r;
      rep.loss_history = std::move(history);
      rep.steps = steps;
      // Without held-out pairs the criterion was measured on the training pairs; the report's
      // validation errors stay NaN then.
      rep.validation = va.empty() ? MappingErrors{} : held;
      train = std::move(tr);
      valid = std::move(va);
      best = parameters();
    }
  }
  set_parameters(best);
  rep.epochs = config_.epochs;
  rep.train_pairs = static_cast<Index>(train.size());
  rep.validation_pairs = static_cast<Index>(valid.size());
  rep.train_loss = rep.loss_history.back();
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Training errors on at most `max_measured_train_pairs` pairs (every k-th), to bound the cost.
  const std::size_t stride = (train.size() + max_measured_train_pairs - 1) / max_measured_train_pairs;
  IndexPairs sub;
  for (std::size_t k = 0; k < train.size(); k += std::max<std::size_t>(1, stride)) sub.push_back(train[k]);
  rep.train = measure_mapping(*this, d, sub, src_, dst_);
  return rep;
}

template <class SrcArm, class DstArm, int Hidden>
std::vector<double> Mapping<SrcArm, DstArm, Hidden>::train_from(std::uint64_t seed, const Batch& all, Index& steps) {
  initialize(seed);
  const Index n = all.size();
  const Index bs = std::min<Index>(config_.batch_size, n);
  const Index per_epoch = std::max<Index>(1, n / bs);
  const Index total = per_epoch * config_.epochs;
  typename Adam<Scalar>::Config ac;
  ac.lr = Scalar(config_.learning_rate);
  Adam<Scalar> o0(JointNet::num_params, ac), o1(JointInverseNet::num_params, ac), o2(ActionNet::num_params, ac),
      o3(ActionInverseNet::num_params, ac);
  std::vector<Index> order(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) order[std::size_t(i)] = i;
  Rng shuffle_rng(derive_seed(seed, 2)), sample_rng(derive_seed(seed, 3));
  const Index ks = config_.kinematic_samples;
  Batch batch;
  batch.resize(bs + ks);
  batch.pair_mask.tail(ks).setZero();
  batch.action_mask.tail(ks).setOnes();
  std::vector<double> history;
  Index step = 0;
  for (int epoch = 0; epoch < config_.epochs; ++epoch) {
    for (Index i = n - 1; i > 0; --i) std::swap(order[std::size_t(i)], order[shuffle_rng.below(std::uint64_t(i + 1))]);
    double sum = 0;
    for (Index k = 0; k < per_epoch; ++k, ++step) {
      for (Index c = 0; c < bs; ++c) {
        const Index j = order[std::size_t(k * bs + c)];
        batch.src_joints.col(c) = all.src_joints.col(j);
        batch.dst_joints.col(c) = all.dst_joints.col(j);
        batch.src_actions.col(c) = all.src_actions.col(j);
        batch.dst_actions.col(c) = all.dst_actions.col(j);
        batch.action_mask[c] = all.action_mask[j];
      }
      for (Index c = bs; c < bs + ks; ++c) {
        for (int i = 0; i < src_dof; ++i) batch.src_joints(i, c) = sample_rng.uniform(Scalar(-1), Scalar(1));
        for (int i = 0; i < dst_dof; ++i) batch.dst_joints(i, c) = sample_rng.uniform(Scalar(-1), Scalar(1));
        for (int i = 0; i < src_dof; ++i) batch.src_actions(i, c) = sample_rng.uniform(Scalar(-1), Scalar(1));
        for (int i = 0; i < dst_dof; ++i) batch.dst_actions(i, c) = sample_rng.uniform(Scalar(-1), Scalar(1));
      }
      const double loss = loss_and_gradient(batch);
      if (!std::isfinite(loss))
        throw NumericalError(concat("Mapping::fit: non-finite loss ", loss, " at epoch ", epoch, ", step ", step));
      sum += loss;
      const double frac = total > 1 ? double(step) / double(total - 1) : 0.0;
      const Scalar lr = Scalar(config_.learning_rate * (1.0 - (1.0 - config_.final_lr_fraction) * frac));
      apply(o0, ts_, lr);
      apply(o1, tsi_, lr);
      apply(o2, ta_, lr);
      apply(o3, tai_, lr);
    }
    history.push_back(sum / double(per_epoch));
  }
  steps = step;
  return history;
}

}  // namespace armxfer
