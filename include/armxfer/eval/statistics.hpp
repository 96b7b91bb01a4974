#pragma once
/// @file
/// @brief Confidence intervals: the percentile bootstrap of a mean.
///
/// Every interval in the report comes from `bootstrap_ci` over independent seeds. The resampling is
/// driven by an `armxfer::Rng`, so an interval depends on the values and the seed only (never on
/// the platform or the standard library).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <vector>

#include "armxfer/core/error.hpp"
#include "armxfer/core/random.hpp"

namespace armxfer {

/// A point estimate with a confidence interval, in the unit of the values it summarizes.
///
/// A default-constructed `Interval` (no data) is all NaN with `n == 0`.
struct Interval {
  double mean = std::numeric_limits<double>::quiet_NaN();  ///< Sample mean of the values.
  double lo = std::numeric_limits<double>::quiet_NaN();    ///< Lower end of the interval.
  double hi = std::numeric_limits<double>::quiet_NaN();    ///< Upper end of the interval.
  int n = 0;                                               ///< Number of values summarized.
};

namespace detail {

/// Quantile `p` in [0, 1] of sorted, non-empty `sorted` (linear interpolation between order
/// statistics, "type 7").
inline double sorted_quantile(std::span<const double> sorted, double p) {
  const double h = p * static_cast<double>(sorted.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(h));
  if (i + 1 >= sorted.size()) return sorted.back();
  const double frac = h - static_cast<double>(i);
  return sorted[i] + frac * (sorted[i + 1] - sorted[i]);
}

}  // namespace detail

/// Percentile-bootstrap confidence interval of the mean of `values`.
///
/// Draws `resamples` samples of `values.size()` values with replacement, computes each sample's
/// mean, and returns the sample mean of `values` with the `(1 - confidence) / 2` and
/// `(1 + confidence) / 2` quantiles of the resampled means as `lo` and `hi` (linear interpolation
/// between order statistics). The result depends only on `values`, `confidence`, `resamples` and
/// `seed`. Always `lo <= mean <= hi`; with one value, `lo == hi == mean` (no resampling).
///
/// @param values     the per-seed values (any unit); must be non-empty and finite
/// @param confidence coverage of the interval, in (0, 1), e.g. 0.95
/// @param resamples  number of bootstrap resamples, > 0
/// @param seed       seed of the resampling stream
/// @throws std::invalid_argument naming the argument: `values` empty, `values[i]` NaN or infinite
///         (the message names the index), `confidence` outside (0, 1), `resamples` <= 0.
[[nodiscard]] inline Interval bootstrap_ci(std::span<const double> values, double confidence = 0.95,
                                           int resamples = 10000, std::uint64_t seed = 0) {
  if (values.empty()) throw std::invalid_argument("bootstrap_ci: values is empty: need at least one value");
  require(std::isfinite(confidence) && confidence > 0 && confidence < 1, "bootstrap_ci: confidence", confidence,
          "must be in (0, 1)");
  require(resamples > 0, "bootstrap_ci: resamples", resamples, "must be > 0");
  double sum = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw std::invalid_argument(concat("bootstrap_ci: values[", i, "] = ", values[i], ": must be finite (not NaN or inf)"));
    }
    sum += values[i];
  }
  const std::size_t n = values.size();
  Interval out;
  out.n = static_cast<int>(n);
  out.mean = sum / static_cast<double>(n);
  if (n == 1) {
    out.lo = out.hi = out.mean;
    return out;
  }
  Rng rng(derive_seed(seed, 0xB0075742A9ull));
  std::vector<double> means(static_cast<std::size_t>(resamples));
  for (double& m : means) {
    double s = 0;
    for (std::size_t k = 0; k < n; ++k) s += values[static_cast<std::size_t>(rng.below(n))];
    m = s / static_cast<double>(n);
  }
  std::sort(means.begin(), means.end());
  const double alpha = 1 - confidence;
  out.lo = detail::sorted_quantile(means, alpha / 2);
  out.hi = detail::sorted_quantile(means, 1 - alpha / 2);
  // Rounding in the resampled sums can put an end a hair past the mean for near-constant data.
  out.lo = std::min(out.lo, out.mean);
  out.hi = std::max(out.hi, out.mean);
  return out;
}

}  // namespace armxfer
