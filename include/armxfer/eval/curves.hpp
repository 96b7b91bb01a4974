#pragma once
/// @file
/// @brief Learning curves: resampling onto a common grid and confidence bands across seeds.
///
/// A `Curve` is one seed's evaluations: `values[i]` measured after `steps[i]` environment steps.
/// Seeds are evaluated at different steps in general, so curves are first `resample`d onto one
/// grid (piecewise-linear between evaluation points, held constant outside them), then summarized
/// point by point with `bootstrap_ci` (`curve_band`).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "armxfer/core/error.hpp"
#include "armxfer/core/random.hpp"
#include "armxfer/eval/statistics.hpp"

namespace armxfer {

/// One seed's learning curve: `values[i]` (e.g. success rate or mean return) evaluated after
/// `steps[i]` environment steps. Steps are non-decreasing; both vectors have the same length.
struct Curve {
  std::vector<double> steps{};   ///< Evaluation points, in environment steps, non-decreasing.
  std::vector<double> values{};  ///< The measured value at each evaluation point.
};

/// A confidence band over a grid: at `steps[j]`, the mean across seeds and its interval.
struct Band {
  std::vector<double> steps{};  ///< Grid points, in environment steps.
  std::vector<double> mean{};   ///< Mean across seeds at each grid point.
  std::vector<double> lo{};     ///< Lower end of the confidence interval at each grid point.
  std::vector<double> hi{};     ///< Upper end of the confidence interval at each grid point.
};

namespace detail {

/// Throws `std::invalid_argument` (prefixed by `who`) unless `c` is a valid curve: same number of
/// steps and values, non-empty, finite, steps non-decreasing.
inline void check_curve(const Curve& c, std::string_view who) {
  if (c.steps.size() != c.values.size()) {
    throw std::invalid_argument(concat(who, ": curve has ", c.steps.size(), " steps but ", c.values.size(),
                                       " values: sizes must be equal"));
  }
  if (c.steps.empty()) throw std::invalid_argument(concat(who, ": curve is empty: need at least one point"));
  for (std::size_t i = 0; i < c.steps.size(); ++i) {
    if (!std::isfinite(c.steps[i])) {
      throw std::invalid_argument(concat(who, ": curve steps[", i, "] = ", c.steps[i], ": must be finite"));
    }
    if (!std::isfinite(c.values[i])) {
      throw std::invalid_argument(concat(who, ": curve values[", i, "] = ", c.values[i], ": must be finite"));
    }
    if (i > 0 && c.steps[i] < c.steps[i - 1]) {
      throw std::invalid_argument(concat(who, ": curve steps[", i, "] = ", c.steps[i], " < steps[", i - 1,
                                         "] = ", c.steps[i - 1], ": steps must be non-decreasing"));
    }
  }
}

/// Value of a checked curve at `x`: piecewise-linear between points, constant outside them. Where
/// steps repeat, the last of the repeated points counts.
inline double curve_value_at(const Curve& c, double x) {
  const auto it = std::upper_bound(c.steps.begin(), c.steps.end(), x);
  if (it == c.steps.begin()) return c.values.front();
  if (it == c.steps.end()) return c.values.back();
  const auto i = static_cast<std::size_t>(it - c.steps.begin());
  const double x0 = c.steps[i - 1], x1 = c.steps[i];  // x0 <= x < x1
  const double t = (x - x0) / (x1 - x0);
  return c.values[i - 1] + t * (c.values[i] - c.values[i - 1]);
}

}  // namespace detail

/// The curve's values at each point of `grid`: linear interpolation between evaluation points, the
/// first value before the first point and the last value after the last point. Where a step is
/// repeated (a jump), a grid point exactly at it gets the last of the repeated values.
///
/// @param c    the curve; its steps and values must have equal, non-zero length, be finite, and
///             its steps must be non-decreasing
/// @param grid the query points, in the unit of `c.steps`; finite, any order
/// @throws std::invalid_argument naming what is wrong (sizes, empty curve, the index of a
///         non-finite or decreasing step, a non-finite grid point).
[[nodiscard]] inline std::vector<double> resample(const Curve& c, std::span<const double> grid) {
  detail::check_curve(c, "resample");
  std::vector<double> out{};
  out.reserve(grid.size());
  for (std::size_t j = 0; j < grid.size(); ++j) {
    if (!std::isfinite(grid[j])) {
      throw std::invalid_argument(concat("resample: grid[", j, "] = ", grid[j], ": must be finite"));
    }
    out.push_back(detail::curve_value_at(c, grid[j]));
  }
  return out;
}

/// `points` evenly spaced values from `lo` to `hi`, both included (exactly); `points == 1` gives
/// `{lo}`.
///
/// @param lo     first grid point (finite)
/// @param hi     last grid point (finite, >= lo)
/// @param points number of points, >= 1 (>= 2 when `hi > lo`)
/// @throws std::invalid_argument naming the bad argument.
[[nodiscard]] inline std::vector<double> linear_grid(double lo, double hi, int points) {
  require(std::isfinite(lo), "linear_grid: lo", lo, "must be finite");
  require(std::isfinite(hi) && hi >= lo, "linear_grid: hi", hi, concat("must be finite and >= lo = ", lo));
  require(points >= 1, "linear_grid: points", points, "must be >= 1");
  require(points >= 2 || hi == lo, "linear_grid: points", points, "must be >= 2 when hi > lo");
  std::vector<double> g(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    g[static_cast<std::size_t>(i)] = points == 1 ? lo : lo + (hi - lo) * (static_cast<double>(i) / (points - 1));
  }
  g.back() = hi;
  return g;
}

/// Confidence band of a learning curve across seeds: every seed's curve is `resample`d onto
/// `grid`, and at each grid point `bootstrap_ci` of the seeds' values gives the mean and interval.
/// Grid point `j` is bootstrapped with seed `derive_seed(seed, j)`, so the band is deterministic.
///
/// @param seeds      one curve per independent training seed (non-empty; each a valid `Curve`)
/// @param grid       grid points in environment steps (non-empty, finite); copied to `Band::steps`
/// @param confidence coverage of each interval, in (0, 1)
/// @param resamples  bootstrap resamples per grid point, > 0
/// @param seed       seed of the resampling streams
/// @throws std::invalid_argument naming the bad argument (for a bad curve, `seeds[i]`).
[[nodiscard]] inline Band curve_band(std::span<const Curve> seeds, std::span<const double> grid,
                                     double confidence = 0.95, int resamples = 2000, std::uint64_t seed = 0) {
  if (seeds.empty()) throw std::invalid_argument("curve_band: seeds is empty: need at least one curve");
  if (grid.empty()) throw std::invalid_argument("curve_band: grid is empty: need at least one point");
  require(std::isfinite(confidence) && confidence > 0 && confidence < 1, "curve_band: confidence", confidence,
          "must be in (0, 1)");
  require(resamples > 0, "curve_band: resamples", resamples, "must be > 0");
  std::vector<std::vector<double>> at(seeds.size());
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    try {
      at[i] = resample(seeds[i], grid);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(concat("curve_band: seeds[", i, "]: ", e.what()));
    }
  }
  Band band{};
  band.steps.assign(grid.begin(), grid.end());
  band.mean.reserve(grid.size());
  band.lo.reserve(grid.size());
  band.hi.reserve(grid.size());
  std::vector<double> column(seeds.size());
  for (std::size_t j = 0; j < grid.size(); ++j) {
    for (std::size_t i = 0; i < seeds.size(); ++i) column[i] = at[i][j];
    const Interval iv = bootstrap_ci(column, confidence, resamples, derive_seed(seed, j));
    band.mean.push_back(iv.mean);
    band.lo.push_back(iv.lo);
    band.hi.push_back(iv.hi);
  }
  return band;
}

}  // namespace armxfer
