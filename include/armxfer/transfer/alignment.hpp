#pragma once
/// @file
/// @brief Alignment strategies: which source sample corresponds to which target sample.
///
/// An alignment turns recorded episodes into index pairs `(src sample i, dst sample j)`, both
/// indices into the columns of the same `AlignedDataset`, always within one episode:
/// - `align_by_time`: `i = j`, the sample of the same step (the report's method, III.2 / IV.4);
/// - `align_by_dtw`: the dynamic-time-warping path over the task-space features (the end-effector
///   positions, in units of the reach) of each episode (Gupta et al. 2017, "Learning invariant
///   feature spaces to transfer skills with reinforcement learning");
/// - `align_by_nearest`: for each target sample, the source sample of the same episode whose end
///   effector is nearest.
/// `align(dataset, Alignment)` dispatches on the enum.
#include <armxfer/core/error.hpp>
#include <armxfer/core/random.hpp>
#include <armxfer/core/types.hpp>
#include <armxfer/transfer/aligned.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <vector>

namespace armxfer {

/// One correspondence: column `src` of the source fields and column `dst` of the target fields.
struct IndexPair {
  Index src = 0;  ///< Source sample index.
  Index dst = 0;  ///< Target sample index.
  /// Same indices.
  friend bool operator==(const IndexPair&, const IndexPair&) = default;
};

/// A list of correspondences.
using IndexPairs = std::vector<IndexPair>;

/// The alignment strategies.
enum class Alignment {
  time,     ///< Same step index (the report's method).
  dtw,      ///< Dynamic time warping over the end-effector positions.
  nearest,  ///< Nearest source end effector in the same episode, for each target sample.
};

/// Names of `Alignment` values, for `core/reflect.hpp` (`time`, `dtw`, `nearest`).
constexpr auto reflect_enum_names(Alignment) {
  return std::array{std::pair{Alignment::time, std::string_view{"time"}},
                    std::pair{Alignment::dtw, std::string_view{"dtw"}},
                    std::pair{Alignment::nearest, std::string_view{"nearest"}}};
}

/// The dynamic-time-warping path between two feature sequences (columns are time steps).
///
/// Cost of a cell: the Euclidean distance of the two columns; accumulated cost
/// `D(i, j) = c(i, j) + min(D(i-1, j-1), D(i-1, j), D(i, j-1))`. The path runs from `(0, 0)` to
/// `(Ts-1, Td-1)` with steps of (1, 1), (1, 0) or (0, 1), monotone in both indices; ties in the
/// backtracking prefer the diagonal. Returns local indices (0-based within the sequences), in
/// increasing order. O(Ts Td) time and memory. Throws `std::invalid_argument` when a sequence is
/// empty or the feature dimensions differ.
template <class DerivedS, class DerivedD>
IndexPairs dtw_path(const Eigen::MatrixBase<DerivedS>& src, const Eigen::MatrixBase<DerivedD>& dst) {
  const Index ts = src.cols(), td = dst.cols();
  require(ts > 0, "dtw_path: source length", ts, "must be > 0");
  require(td > 0, "dtw_path: target length", td, "must be > 0");
  require(src.rows() == dst.rows(), "dtw_path: target feature rows", dst.rows(),
          concat("must equal the source feature rows ", src.rows()));
  const Eigen::MatrixXd s = src.template cast<double>();
  const Eigen::MatrixXd d = dst.template cast<double>();
  Eigen::MatrixXd D(ts, td);
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (Index j = 0; j < td; ++j) {
    for (Index i = 0; i < ts; ++i) {
      const double c = (s.col(i) - d.col(j)).norm();
      double best;
      if (i == 0 && j == 0) best = 0;
      else {
        best = inf;
        if (i > 0 && j > 0) best = D(i - 1, j - 1);
        if (i > 0) best = std::min(best, D(i - 1, j));
        if (j > 0) best = std::min(best, D(i, j - 1));
      }
      D(i, j) = c + best;
    }
  }
  IndexPairs path;
  path.reserve(std::size_t(ts + td));
  Index i = ts - 1, j = td - 1;
  path.push_back({i, j});
  while (i > 0 || j > 0) {
    if (i == 0) --j;
    else if (j == 0) --i;
    else {
      const double diag = D(i - 1, j - 1), up = D(i - 1, j), left = D(i, j - 1);
      if (diag <= up && diag <= left) {
        --i;
        --j;
      } else if (up <= left) {
        --i;
      } else {
        --j;
      }
    }
    path.push_back({i, j});
  }
  std::reverse(path.begin(), path.end());
  return path;
}

/// For each target column j, the source column nearest in Euclidean distance (ties: the smaller
/// index). Local indices, one pair per target column, in target order. Throws
/// `std::invalid_argument` when a sequence is empty or the feature dimensions differ.
template <class DerivedS, class DerivedD>
IndexPairs nearest_pairs(const Eigen::MatrixBase<DerivedS>& src, const Eigen::MatrixBase<DerivedD>& dst) {
  const Index ts = src.cols(), td = dst.cols();
  require(ts > 0, "nearest_pairs: source length", ts, "must be > 0");
  require(td > 0, "nearest_pairs: target length", td, "must be > 0");
  require(src.rows() == dst.rows(), "nearest_pairs: target feature rows", dst.rows(),
          concat("must equal the source feature rows ", src.rows()));
  const Eigen::MatrixXd s = src.template cast<double>();
  const Eigen::MatrixXd d = dst.template cast<double>();
  IndexPairs out;
  out.reserve(std::size_t(td));
  for (Index j = 0; j < td; ++j) {
    Index best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (Index i = 0; i < ts; ++i) {
      const double dd = (s.col(i) - d.col(j)).squaredNorm();
      if (dd < best_d) {
        best_d = dd;
        best = i;
      }
    }
    out.push_back({best, j});
  }
  return out;
}

/// Time-index alignment (the report's method): every sample paired with itself, `(i, i)`, in
/// every episode, frozen samples included (filter on `src_done` / `dst_done` if unwanted).
template <int N, int M, class Scalar>
IndexPairs align_by_time(const AlignedDataset<N, M, Scalar>& d) {
  IndexPairs out;
  out.reserve(std::size_t(d.size()));
  for (Index i = 0; i < d.size(); ++i) out.push_back({i, i});
  return out;
}

/// DTW alignment: per episode, the warping path (`dtw_path`) between the source and the target
/// end-effector trajectories (`src_ee`, `dst_ee`), as dataset indices.
template <int N, int M, class Scalar>
IndexPairs align_by_dtw(const AlignedDataset<N, M, Scalar>& d) {
  IndexPairs out;
  out.reserve(std::size_t(d.size()) * 3 / 2);
  for (Index e = 0; e < d.episodes(); ++e) {
    const auto [b, en] = d.episode_range(e);
    for (const IndexPair& p : dtw_path(d.src_ee.middleCols(b, en - b), d.dst_ee.middleCols(b, en - b)))
      out.push_back({b + p.src, b + p.dst});
  }
  return out;
}

/// Nearest-state alignment: for each target sample, the source sample of the same episode whose
/// end effector is nearest (`nearest_pairs`), as dataset indices.
template <int N, int M, class Scalar>
IndexPairs align_by_nearest(const AlignedDataset<N, M, Scalar>& d) {
  IndexPairs out;
  out.reserve(std::size_t(d.size()));
  for (Index e = 0; e < d.episodes(); ++e) {
    const auto [b, en] = d.episode_range(e);
    for (const IndexPair& p : nearest_pairs(d.src_ee.middleCols(b, en - b), d.dst_ee.middleCols(b, en - b)))
      out.push_back({b + p.src, b + p.dst});
  }
  return out;
}

/// The pairs of strategy `how` on `d`.
template <int N, int M, class Scalar>
IndexPairs align(const AlignedDataset<N, M, Scalar>& d, Alignment how) {
  switch (how) {
    case Alignment::time: return align_by_time(d);
    case Alignment::dtw: return align_by_dtw(d);
    case Alignment::nearest: return align_by_nearest(d);
  }
  throw std::invalid_argument(concat("align: how = ", static_cast<int>(how), ": not an Alignment value"));
}

/// @brief Splits aligned `pairs` of `d` into training and validation pairs (`Mapping::fit`,
/// `align_unn`): with two or more episodes, `ceil(fraction * episodes)` seeded random episodes
/// (at least one, never all) are held out, each pair going with its target sample's episode; with
/// one episode, a seeded random `fraction` of the pairs. `fraction <= 0` keeps every pair for
/// training. Same `seed`, same split.
template <int N, int M, class Scalar>
void split_train_validation(const AlignedDataset<N, M, Scalar>& d, const IndexPairs& pairs, double fraction,
                            std::uint64_t seed, IndexPairs& train, IndexPairs& valid) {
  Rng rng(derive_seed(seed, 1));
  train.clear();
  valid.clear();
  if (fraction <= 0) {
    train = pairs;
    return;
  }
  if (d.episodes() >= 2) {
    const Index E = d.episodes();
    std::vector<Index> eps(static_cast<std::size_t>(E));
    for (Index e = 0; e < E; ++e) eps[std::size_t(e)] = e;
    for (Index i = E - 1; i > 0; --i) std::swap(eps[std::size_t(i)], eps[rng.below(std::uint64_t(i + 1))]);
    const Index nv = std::clamp<Index>(Index(std::ceil(fraction * double(E))), 1, E - 1);
    std::vector<std::uint8_t> held(static_cast<std::size_t>(E), 0);
    for (Index k = 0; k < nv; ++k) held[std::size_t(eps[std::size_t(k)])] = 1;
    for (const IndexPair& p : pairs) (held[std::size_t(d.episode[p.dst])] ? valid : train).push_back(p);
    if (train.empty()) std::swap(train, valid);
  } else {
    std::vector<std::size_t> idx(pairs.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    for (std::size_t i = idx.size() - 1; i > 0; --i) std::swap(idx[i], idx[rng.below(i + 1)]);
    const std::size_t nv =
        std::min(idx.size() - 1, std::size_t(std::ceil(fraction * double(idx.size()))));
    for (std::size_t k = 0; k < idx.size(); ++k) (k < nv ? valid : train).push_back(pairs[idx[k]]);
  }
}


}  // namespace armxfer
