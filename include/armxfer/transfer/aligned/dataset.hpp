#pragma once
/// @file
/// @brief `AlignedDataset<N, M>`: aligned Reach episodes of a source and a target arm, side by
/// side (report IV.4); recorded by `AlignedRecorder` (aligned/recorder.hpp), stored by
/// `save_dataset` (aligned/file.hpp).
#include <armxfer/core/error.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/env/reach.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace armxfer {

/// Aligned recordings of a source arm with `N` joints and a target arm with `M` joints on
/// `Task<Reach>`: one column per sample, episodes stored one after the other.
///
/// Units: observations as the environment gives them (`q / pi`, then `(target - ee) / R`);
/// actions normalised in [-1, 1]; end effectors and targets in units of each arm's reach R.
/// Episode `e` occupies the columns `[offsets[e], offsets[e + 1])`.
template <int N, int M, class Scalar = float>
struct AlignedDataset {
  static_assert(N >= 1 && M >= 1, "AlignedDataset<N, M>: both arms need at least one joint");
  static_assert(std::is_floating_point_v<Scalar>, "AlignedDataset: Scalar must be float or double");

  static constexpr int src_dof = N;  ///< Joints of the source arm.
  static constexpr int dst_dof = M;  ///< Joints of the target arm.
  static constexpr int src_obs_dim = N + Task<Reach>::task_dim;  ///< Source observation size.
  static constexpr int dst_obs_dim = M + Task<Reach>::task_dim;  ///< Target observation size.
  using scalar_type = Scalar;  ///< Scalar type of the samples.

  Eigen::Matrix<Scalar, src_obs_dim, Eigen::Dynamic> src_obs;  ///< Source observations.
  Eigen::Matrix<Scalar, N, Eigen::Dynamic> src_act;            ///< Source actions (clipped).
  Eigen::Matrix<Scalar, dst_obs_dim, Eigen::Dynamic> dst_obs;  ///< Target observations.
  Eigen::Matrix<Scalar, M, Eigen::Dynamic> dst_act;            ///< Target actions (clipped).
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> src_ee;  ///< Source end effector / R (task-space features).
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> dst_ee;  ///< Target end effector / R (task-space features).
  Eigen::Array<std::int32_t, 1, Eigen::Dynamic> step;       ///< Step index t within the episode.
  Eigen::Array<std::int32_t, 1, Eigen::Dynamic> episode;    ///< Episode index of the sample.
  Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> src_done;   ///< 1 when the source arm had already finished (frozen).
  Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> dst_done;   ///< 1 when the target arm had already finished (frozen).

  std::vector<std::int64_t> offsets{0};  ///< Episode starts, `episodes() + 1` entries, last = `size()`.
  std::vector<std::uint64_t> seeds;      ///< Episode seeds.
  Eigen::Matrix<Scalar, 2, Eigen::Dynamic> targets;         ///< Target of each episode / R.
  Eigen::Array<std::int32_t, 1, Eigen::Dynamic> src_steps;  ///< Steps the source arm took per episode.
  Eigen::Array<std::int32_t, 1, Eigen::Dynamic> dst_steps;  ///< Steps the target arm took per episode.
  Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> src_success;  ///< 1 when the source arm succeeded.
  Eigen::Array<std::uint8_t, 1, Eigen::Dynamic> dst_success;  ///< 1 when the target arm succeeded.
  Vector<Scalar, N> src_links = Vector<Scalar, N>::Constant(Scalar(1) / Scalar(N));  ///< Source link lengths.
  Vector<Scalar, M> dst_links = Vector<Scalar, M>::Constant(Scalar(1) / Scalar(M));  ///< Target link lengths.

  /// Number of samples (columns).
  [[nodiscard]] Index size() const noexcept { return src_obs.cols(); }
  /// Number of episodes.
  [[nodiscard]] Index episodes() const noexcept { return static_cast<Index>(offsets.size()) - 1; }
  /// Columns `[begin, end)` of episode `e`.
  [[nodiscard]] std::pair<Index, Index> episode_range(Index e) const {
    require(e >= 0 && e < episodes(), "AlignedDataset::episode_range: e", e,
            concat("must be in [0, ", episodes(), ")"));
    return {static_cast<Index>(offsets[std::size_t(e)]), static_cast<Index>(offsets[std::size_t(e) + 1])};
  }
  /// Samples of episode `e`.
  [[nodiscard]] Index episode_length(Index e) const {
    const auto [b, en] = episode_range(e);
    return en - b;
  }
  /// Source joints of sample `i`, normalised (`q / pi`, the observation's joint block).
  [[nodiscard]] Vector<Scalar, N> src_joints(Index i) const { return src_obs.col(i).template head<N>(); }
  /// Target joints of sample `i`, normalised (`q / pi`).
  [[nodiscard]] Vector<Scalar, M> dst_joints(Index i) const { return dst_obs.col(i).template head<M>(); }

  /// Empty string when the dataset is consistent (all per-sample fields have `size()` columns,
  /// offsets start at 0, increase and end at `size()`, episode and step indices agree with the
  /// offsets, flags are 0 or 1, per-episode fields have `episodes()` entries, links positive);
  /// otherwise what is wrong.
  [[nodiscard]] std::string inconsistency() const {
    const Index n = size();
    if (src_act.cols() != n || dst_obs.cols() != n || dst_act.cols() != n || src_ee.cols() != n ||
        dst_ee.cols() != n || step.size() != n || episode.size() != n || src_done.size() != n ||
        dst_done.size() != n)
      return concat("per-sample fields disagree on the number of samples (src_obs has ", n, ")");
    if (offsets.empty() || offsets.front() != 0 || offsets.back() != n)
      return concat("offsets must start at 0 and end at the sample count ", n);
    const Index e = episodes();
    for (Index k = 0; k < e; ++k) {
      const auto b = offsets[std::size_t(k)], en = offsets[std::size_t(k) + 1];
      if (en <= b) return concat("episode ", k, " is empty or its offsets decrease");
      for (auto i = b; i < en; ++i) {
        if (episode[i] != k || step[i] != i - b)
          return concat("sample ", i, " has episode ", episode[i], " step ", step[i], ", expected episode ", k,
                        " step ", i - b);
      }
    }
    if (static_cast<Index>(seeds.size()) != e || targets.cols() != e || src_steps.size() != e ||
        dst_steps.size() != e || src_success.size() != e || dst_success.size() != e)
      return concat("per-episode fields disagree with the ", e, " episodes");
    constexpr std::uint8_t one = 1;
    if ((src_done > one).any() || (dst_done > one).any() || (src_success > one).any() || (dst_success > one).any())
      return "a flag is neither 0 nor 1";
    if (!(src_links.array() > Scalar(0)).all() || !(dst_links.array() > Scalar(0)).all() || !src_links.allFinite() ||
        !dst_links.allFinite())
      return "link lengths must be finite and > 0";
    return {};
  }

  /// Throws `std::invalid_argument` naming the problem unless `inconsistency()` is empty.
  void validate() const {
    const std::string why = inconsistency();
    if (!why.empty()) throw std::invalid_argument(concat("AlignedDataset: ", why));
  }

  /// Resizes every per-sample field to `samples` columns and every per-episode field to
  /// `episode_count` entries (contents unspecified; `offsets` is set to `episode_count + 1` zeros).
  void resize(Index samples, Index episode_count) {
    src_obs.resize(src_obs_dim, samples);
    src_act.resize(N, samples);
    dst_obs.resize(dst_obs_dim, samples);
    dst_act.resize(M, samples);
    src_ee.resize(2, samples);
    dst_ee.resize(2, samples);
    step.resize(samples);
    episode.resize(samples);
    src_done.resize(samples);
    dst_done.resize(samples);
    offsets.assign(std::size_t(episode_count) + 1, 0);
    seeds.assign(std::size_t(episode_count), 0);
    targets.resize(2, episode_count);
    src_steps.resize(episode_count);
    dst_steps.resize(episode_count);
    src_success.resize(episode_count);
    dst_success.resize(episode_count);
  }

  /// The datasets one after the other (episode indices renumbered); all must have the same links.
  [[nodiscard]] static AlignedDataset concatenate(std::span<const AlignedDataset> parts) {
    AlignedDataset out;
    Index samples = 0, eps = 0;
    for (const auto& p : parts) {
      samples += p.size();
      eps += p.episodes();
    }
    out.resize(samples, eps);
    if (!parts.empty()) {
      out.src_links = parts.front().src_links;
      out.dst_links = parts.front().dst_links;
    }
    Index s0 = 0, e0 = 0;
    for (const auto& p : parts) {
      require(p.src_links == out.src_links && p.dst_links == out.dst_links, "AlignedDataset::concatenate: links",
              "(differ)", "every part must be recorded with the same arms");
      const Index n = p.size(), e = p.episodes();
      out.src_obs.middleCols(s0, n) = p.src_obs;
      out.src_act.middleCols(s0, n) = p.src_act;
      out.dst_obs.middleCols(s0, n) = p.dst_obs;
      out.dst_act.middleCols(s0, n) = p.dst_act;
      out.src_ee.middleCols(s0, n) = p.src_ee;
      out.dst_ee.middleCols(s0, n) = p.dst_ee;
      out.step.segment(s0, n) = p.step;
      out.episode.segment(s0, n) = p.episode + static_cast<std::int32_t>(e0);
      out.src_done.segment(s0, n) = p.src_done;
      out.dst_done.segment(s0, n) = p.dst_done;
      for (Index k = 0; k < e; ++k) {
        out.offsets[std::size_t(e0 + k) + 1] = s0 + p.offsets[std::size_t(k) + 1];
        out.seeds[std::size_t(e0 + k)] = p.seeds[std::size_t(k)];
      }
      out.targets.middleCols(e0, e) = p.targets;
      out.src_steps.segment(e0, e) = p.src_steps;
      out.dst_steps.segment(e0, e) = p.dst_steps;
      out.src_success.segment(e0, e) = p.src_success;
      out.dst_success.segment(e0, e) = p.dst_success;
      s0 += n;
      e0 += e;
    }
    return out;
  }
};

}  // namespace armxfer
