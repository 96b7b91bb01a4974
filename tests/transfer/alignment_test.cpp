#include <armxfer/core/reflect.hpp>
#include <armxfer/transfer/alignment.hpp>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <limits>

using namespace armxfer;

namespace {

// A smooth task-space curve on [0, 1].
Vector<float, 2> curve(double u) {
  return Vector<float, 2>(float(0.6 * std::cos(2.5 * u) + 0.1 * u), float(0.5 * std::sin(3.0 * u) - 0.2 * u * u));
}

// Synthetic episodes of length T: the source follows curve(t / (T-1)), the target follows the same
// curve at warped times, curve((t / (T-1))^p). The true source index of target sample j is
// (T-1) (j / (T-1))^p.
AlignedDataset<2, 3> warped_dataset(const std::vector<int>& lengths, const std::vector<double>& powers) {
  AlignedDataset<2, 3> d;
  Index total = 0;
  for (int T : lengths) total += T;
  d.resize(total, Index(lengths.size()));
  d.src_obs.setZero();
  d.dst_obs.setZero();
  d.src_act.setZero();
  d.dst_act.setZero();
  d.targets.setZero();
  d.src_steps.setZero();
  d.dst_steps.setZero();
  d.src_success.setZero();
  d.dst_success.setZero();
  d.src_done.setZero();
  d.dst_done.setZero();
  Index i = 0;
  for (std::size_t e = 0; e < lengths.size(); ++e) {
    const int T = lengths[e];
    for (int t = 0; t < T; ++t, ++i) {
      const double u = double(t) / (T - 1);
      d.src_ee.col(i) = curve(u);
      d.dst_ee.col(i) = curve(std::pow(u, powers[e]));
      d.step[i] = t;
      d.episode[i] = std::int32_t(e);
    }
    d.offsets[e + 1] = i;
  }
  d.validate();
  return d;
}

// Mean |i - i*(j)| over the pairs, with i*(j) the true source index of target sample j.
double mean_index_error(const AlignedDataset<2, 3>& d, const IndexPairs& pairs, const std::vector<double>& powers) {
  double sum = 0;
  for (const IndexPair& p : pairs) {
    const Index e = d.episode[p.dst];
    const auto [b, en] = d.episode_range(e);
    const double T = double(en - b);
    const double truth = (T - 1) * std::pow(double(p.dst - b) / (T - 1), powers[std::size_t(e)]);
    REQUIRE(d.episode[p.src] == e);  // pairs never cross episodes
    sum += std::abs(double(p.src - b) - truth);
  }
  return sum / double(pairs.size());
}

}  // namespace

TEST_CASE("DTW recovers a known time warp and time-index alignment does not", "[transfer][alignment]") {
  const std::vector<int> lengths{150, 200, 120};
  const std::vector<double> powers{1.5, 1.5, 0.7};
  const auto d = warped_dataset(lengths, powers);
  const IndexPairs dtw = align_by_dtw(d);
  const IndexPairs time = align_by_time(d);
  const IndexPairs nearest = align_by_nearest(d);
  const double e_dtw = mean_index_error(d, dtw, powers);
  const double e_time = mean_index_error(d, time, powers);
  const double e_nearest = mean_index_error(d, nearest, powers);
  std::printf("known time warp t' = t^p: mean index error DTW %.2f, nearest %.2f, time %.2f (steps)\n", e_dtw, e_nearest,
              e_time);
  CHECK(e_dtw < 1.5);
  CHECK(e_nearest < 1.5);
  CHECK(e_time > 10);
  CHECK(e_time > 20 * e_dtw);
  CHECK(time.size() == std::size_t(d.size()));
  CHECK(nearest.size() == std::size_t(d.size()));
  CHECK(align(d, Alignment::dtw) == dtw);
  CHECK(align(d, Alignment::time) == time);
  CHECK(align(d, Alignment::nearest) == nearest);
}

TEST_CASE("dtw_path is a monotone path from the first to the last pair", "[transfer][alignment]") {
  Eigen::Matrix<float, 2, Eigen::Dynamic> a(2, 40), b(2, 25);
  for (int t = 0; t < 40; ++t) a.col(t) = curve(t / 39.0);
  for (int t = 0; t < 25; ++t) b.col(t) = curve(std::pow(t / 24.0, 2.0));
  const IndexPairs p = dtw_path(a, b);
  REQUIRE(!p.empty());
  CHECK(p.front() == IndexPair{0, 0});
  CHECK(p.back() == IndexPair{39, 24});
  for (std::size_t k = 1; k < p.size(); ++k) {
    const Index di = p[k].src - p[k - 1].src, dj = p[k].dst - p[k - 1].dst;
    CHECK(di >= 0);
    CHECK(dj >= 0);
    CHECK(di <= 1);
    CHECK(dj <= 1);
    CHECK(di + dj >= 1);
  }
  // Identical sequences: the diagonal.
  const IndexPairs same = dtw_path(a, a);
  REQUIRE(same.size() == 40);
  for (Index k = 0; k < 40; ++k) CHECK(same[std::size_t(k)] == IndexPair{k, k});
  // One-sample sequences.
  CHECK(dtw_path(a.leftCols(1), b).size() == 25);
}

namespace {

struct Warp {
  double cost = std::numeric_limits<double>::infinity();
  IndexPairs path;  // the optimal path that is first in the backtracking order
  int optimal = 0;  // how many paths have the least cost
};

// Every warping path from (0, 0) to (i, j), enumerated: the least accumulated cost, and among the
// paths of that cost the one whose moves, read backwards from (i, j), come first in the order
// diagonal < (i - 1, j) < (i, j - 1) (the tie rule dtw_path documents).
void exhaustive_dtw(const Eigen::MatrixXd& s, const Eigen::MatrixXd& d, Index i, Index j, double acc,
                    IndexPairs& reversed, Warp& best) {
  acc += (s.col(i) - d.col(j)).norm();
  reversed.push_back({i, j});
  if (i == 0 && j == 0) {
    // Enumeration order (diagonal, up, left at every cell) makes the first path of the least
    // cost the one the tie rule picks, so only a strictly smaller cost replaces it.
    if (acc < best.cost) {
      best.cost = acc;
      best.path.assign(reversed.rbegin(), reversed.rend());
      best.optimal = 1;
    } else if (acc == best.cost) {
      ++best.optimal;
    }
  } else {
    if (i > 0 && j > 0) exhaustive_dtw(s, d, i - 1, j - 1, acc, reversed, best);
    if (i > 0) exhaustive_dtw(s, d, i - 1, j, acc, reversed, best);
    if (j > 0) exhaustive_dtw(s, d, i, j - 1, acc, reversed, best);
  }
  reversed.pop_back();
}

double path_cost(const Eigen::MatrixXd& s, const Eigen::MatrixXd& d, const IndexPairs& path) {
  double c = 0;
  for (const IndexPair& p : path) c += (s.col(p.src) - d.col(p.dst)).norm();
  return c;
}

}  // namespace

TEST_CASE("dtw_path is the least-cost warping path of an exhaustive search, ties broken as documented",
          "[transfer][alignment]") {
  Rng rng(41);
  int cases = 0, ties = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Index ts = 1 + Index(rng.below(6)), td = 1 + Index(rng.below(6));
    // Odd trials: small integers on a line, so that equal costs (ties) are common and exact.
    const bool integer = trial % 2 == 1;
    Eigen::MatrixXd s(integer ? 1 : 2, ts), d(integer ? 1 : 2, td);
    for (Eigen::MatrixXd* m : {&s, &d})
      for (Index k = 0; k < m->size(); ++k) (*m)(k) = integer ? double(rng.below(3)) : rng.uniform(-1.0, 1.0);
    IndexPairs reversed;
    Warp best;
    exhaustive_dtw(s, d, ts - 1, td - 1, 0.0, reversed, best);
    const IndexPairs path = dtw_path(s, d);
    INFO("trial " << trial << ": " << ts << " x " << td << ", " << best.optimal << " optimal paths");
    CHECK(path_cost(s, d, path) == Approx(best.cost).margin(1e-12));
    if (integer) {
      CHECK(path == best.path);
      ties += best.optimal > 1;
    }
    ++cases;
  }
  std::printf("dtw_path against exhaustive search: %d cases, %d of them with tied optimal paths\n", cases, ties);
  CHECK(ties >= 50);  // the tie rule is exercised
}

TEST_CASE("alignment inputs are checked, and Alignment has names", "[transfer][alignment]") {
  Eigen::Matrix<float, 2, Eigen::Dynamic> a(2, 5), empty(2, 0);
  Eigen::Matrix<float, 3, Eigen::Dynamic> c(3, 5);
  a.setZero();
  c.setZero();
  CHECK_THROWS_WITH(dtw_path(a, empty), Catch::Contains("target length"));
  CHECK_THROWS_WITH(dtw_path(a, c), Catch::Contains("feature rows"));
  CHECK_THROWS_WITH(nearest_pairs(empty, a), Catch::Contains("source length"));
  CHECK(detail::format_scalar(Alignment::dtw) == "dtw");
  Alignment how = Alignment::time;
  detail::parse_leaf("alignment", "nearest", how);
  CHECK(how == Alignment::nearest);
}
