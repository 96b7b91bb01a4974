#pragma once
/// @file
/// @brief Transfer metrics of Taylor & Stone (2009): jumpstart, asymptotic performance, total
/// reward, transfer ratio, time to threshold; and the normalized score.
///
/// All metrics compare one *transfer* learning curve (the target-task learner that started from a
/// transferred policy) with one *scratch* curve (the same learner from scratch), both as `Curve`s
/// whose steps count target-task environment steps. Between evaluation points a curve is linear;
/// before its first point and after its last it is held at its first and last value (as in
/// `resample`). Compute the metrics per seed pair and summarize them with `bootstrap_ci`.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string_view>

#include "armxfer/core/error.hpp"
#include "armxfer/eval/curves.hpp"

namespace armxfer {

/// Settings of `transfer_metrics`. Steps are environment steps of the target task; values are in
/// the unit of the curves (success rate, return, ...).
struct MetricOptions {
  /// Performance level for `time_to_threshold` (required: NaN, the default, is refused).
  double threshold = std::numeric_limits<double>::quiet_NaN();
  /// Steps spent before the transfer curve starts (collecting aligned data, fitting the mapping,
  /// training the source policy if counted); >= 0. Added to the time to threshold.
  double alignment_steps = 0;
  /// End of the window of `total_reward` and `transfer_ratio`; NaN (the default) means the
  /// smaller of the two curves' last steps. Must be > `start`.
  double horizon = std::numeric_limits<double>::quiet_NaN();
  /// Baseline level that areas are measured from in `transfer_ratio`, e.g. the random policy's
  /// value, so the ratio is meaningful for negative returns.
  double floor = 0;
  /// Number of final evaluation points of the transfer curve averaged into `asymptotic`, >= 1.
  int tail_points = 1;
  /// Start of the window of `total_reward` and `transfer_ratio` (finite; 0 by default).
  double start = 0;
};

/// The transfer metrics of one transfer curve against one scratch curve (Taylor & Stone 2009).
struct TransferMetrics {
  /// Transfer curve's value at its first evaluation point minus the scratch curve's value at its
  /// first evaluation point (value unit).
  double jumpstart = std::numeric_limits<double>::quiet_NaN();
  /// Mean of the last `MetricOptions::tail_points` values of the whole transfer curve (value
  /// unit; the horizon does not apply).
  double asymptotic = std::numeric_limits<double>::quiet_NaN();
  /// Mean level of the transfer curve over the window `[start, horizon]`: its area (exact for the
  /// piecewise-linear curve, i.e. trapezoids) divided by `horizon - start` (value unit; not
  /// relative to `floor`).
  double total_reward = std::numeric_limits<double>::quiet_NaN();
  /// `(A_transfer - A_scratch) / |A_scratch|`, where `A_x` is the integral of `curve_x - floor`
  /// over `[start, horizon]` (dimensionless; > 0 when transfer accumulates more than scratch above
  /// the floor). NaN when `A_scratch == 0`.
  double transfer_ratio = std::numeric_limits<double>::quiet_NaN();
  /// First step at which the transfer curve reaches `threshold` (linearly interpolated between the
  /// evaluation points around the crossing; the first step if it starts at or above it); NaN when
  /// it never does. Environment steps.
  double time_to_threshold = std::numeric_limits<double>::quiet_NaN();
  /// `time_to_threshold + alignment_steps` (NaN when the threshold is never reached): the cost of
  /// the transfer including the steps spent to obtain the mapping.
  double time_to_threshold_with_alignment = std::numeric_limits<double>::quiet_NaN();
};

namespace detail {

/// Integral over `[a, b]` (a <= b) of a checked curve, piecewise-linear inside and constant
/// outside its points (exact; jumps at repeated steps are handled).
inline double curve_area(const Curve& c, double a, double b) {
  const std::size_t n = c.steps.size();
  double area = 0;
  // Constant before the first point.
  if (a < c.steps.front()) area += c.values.front() * (std::min(b, c.steps.front()) - a);
  // Constant after the last point.
  if (b > c.steps.back()) area += c.values.back() * (b - std::max(a, c.steps.back()));
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double x0 = c.steps[i], x1 = c.steps[i + 1];
    const double lo = std::max(a, x0), hi = std::min(b, x1);
    if (!(hi > lo)) continue;  // also skips zero-length segments (repeated steps)
    const double v0 = c.values[i], v1 = c.values[i + 1];
    const double f_lo = v0 + (v1 - v0) * ((lo - x0) / (x1 - x0));
    const double f_hi = v0 + (v1 - v0) * ((hi - x0) / (x1 - x0));
    area += 0.5 * (f_lo + f_hi) * (hi - lo);
  }
  return area;
}

}  // namespace detail

/// First step at which `c` reaches `threshold` (value >= threshold): `c.steps[0]` when the curve
/// starts there, otherwise linearly interpolated between the last point below and the first point
/// at or above the threshold; NaN when no point reaches it.
///
/// @param c         a valid curve (see `resample`)
/// @param threshold the level to reach, finite, in the unit of `c.values`
/// @throws std::invalid_argument for an invalid curve or a non-finite threshold.
[[nodiscard]] inline double time_to_threshold(const Curve& c, double threshold) {
  detail::check_curve(c, "time_to_threshold");
  require(std::isfinite(threshold), "time_to_threshold: threshold", threshold, "must be finite");
  if (c.values[0] >= threshold) return c.steps[0];
  for (std::size_t i = 1; i < c.values.size(); ++i) {
    if (c.values[i] >= threshold) {
      const double v0 = c.values[i - 1], v1 = c.values[i];  // v0 < threshold <= v1
      const double t = (threshold - v0) / (v1 - v0);
      return c.steps[i - 1] + t * (c.steps[i] - c.steps[i - 1]);
    }
  }
  return std::numeric_limits<double>::quiet_NaN();
}

/// The metrics of `transfer` against `scratch` (each field's contract is documented on
/// `TransferMetrics`).
///
/// @param transfer learning curve of the transferred-and-fine-tuned learner (a valid `Curve`)
/// @param scratch  learning curve of the from-scratch learner (a valid `Curve`)
/// @param opt      threshold (required), alignment steps, window, floor, tail length
/// @throws std::invalid_argument naming the bad input: an invalid curve (`transfer` or `scratch`),
///         a non-finite `threshold`, `floor` or `start`, a negative or non-finite
///         `alignment_steps`, `tail_points` outside [1, transfer points], a horizon <= start.
[[nodiscard]] inline TransferMetrics transfer_metrics(const Curve& transfer, const Curve& scratch,
                                                      const MetricOptions& opt) {
  detail::check_curve(transfer, "transfer_metrics: transfer");
  detail::check_curve(scratch, "transfer_metrics: scratch");
  require(std::isfinite(opt.threshold), "transfer_metrics: MetricOptions::threshold", opt.threshold,
          "must be finite (set it: there is no default)");
  require_non_negative("transfer_metrics: MetricOptions::alignment_steps", opt.alignment_steps);
  require(std::isfinite(opt.floor), "transfer_metrics: MetricOptions::floor", opt.floor, "must be finite");
  require(std::isfinite(opt.start), "transfer_metrics: MetricOptions::start", opt.start, "must be finite");
  require(opt.tail_points >= 1 && static_cast<std::size_t>(opt.tail_points) <= transfer.values.size(),
          "transfer_metrics: MetricOptions::tail_points", opt.tail_points,
          concat("must be in [1, ", transfer.values.size(), "] (the transfer curve's points)"));
  const double horizon =
      std::isnan(opt.horizon) ? std::min(transfer.steps.back(), scratch.steps.back()) : opt.horizon;
  require(std::isfinite(horizon) && horizon > opt.start, "transfer_metrics: horizon", horizon,
          concat("must be finite and > MetricOptions::start = ", opt.start,
                 std::isnan(opt.horizon) ? " (the default horizon is the smaller of the curves' last steps)" : ""));

  TransferMetrics m;
  m.jumpstart = transfer.values.front() - scratch.values.front();
  double tail = 0;
  const std::size_t n = transfer.values.size(), k = static_cast<std::size_t>(opt.tail_points);
  for (std::size_t i = n - k; i < n; ++i) tail += transfer.values[i];
  m.asymptotic = tail / static_cast<double>(k);

  const double span = horizon - opt.start;
  const double area_transfer = detail::curve_area(transfer, opt.start, horizon);
  const double area_scratch = detail::curve_area(scratch, opt.start, horizon);
  m.total_reward = area_transfer / span;
  const double above_transfer = area_transfer - opt.floor * span;
  const double above_scratch = area_scratch - opt.floor * span;
  m.transfer_ratio = above_scratch == 0 ? std::numeric_limits<double>::quiet_NaN()
                                        : (above_transfer - above_scratch) / std::abs(above_scratch);
  m.time_to_threshold = time_to_threshold(transfer, opt.threshold);
  m.time_to_threshold_with_alignment = m.time_to_threshold + opt.alignment_steps;
  return m;
}

/// Score normalized so the random policy scores 0 and the from-scratch learner 1:
/// `(r - r_random) / (r_scratch - r_random)` (dimensionless; r in any unit shared by all three).
///
/// @param r         the value to normalize
/// @param r_random  the random policy's value
/// @param r_scratch the from-scratch learner's value
/// @throws std::invalid_argument when `r_scratch == r_random` (the score is undefined).
[[nodiscard]] inline double normalized_score(double r, double r_random, double r_scratch) {
  if (r_scratch == r_random) {
    throw std::invalid_argument(concat("normalized_score: r_scratch = ", r_scratch, " equals r_random = ", r_random,
                                       ": the normalized score is undefined"));
  }
  return (r - r_random) / (r_scratch - r_random);
}

}  // namespace armxfer
