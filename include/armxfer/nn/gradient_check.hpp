#pragma once
/// @file
/// @brief A central finite-difference gradient checker, in double precision.
///
/// For each entry `i`: `numeric_i = (L(p + h_i e_i) - L(p - h_i e_i)) / (2 h_i)` with
/// `h_i = step * max(1, |p_i|)`, compared with the analytic gradient entry `a_i`:
/// `abs_error_i = |a_i - numeric_i|`, `rel_error_i = abs_error_i / max(|a_i|, |numeric_i|, floor)`.
#include <algorithm>
#include <armxfer/core/error.hpp>
#include <armxfer/core/types.hpp>
#include <cmath>
#include <concepts>
#include <Eigen/Core>
#include <utility>

namespace armxfer {

/// @brief The settings of a finite-difference gradient check.
struct GradientCheckOptions {
  /// @brief The relative finite-difference step (`h_i = step * max(1, |p_i|)`), > 0; the default
  /// is near the cube root of double's epsilon, which balances truncation and rounding errors.
  double step = 1e-5;
  /// @brief The floor on the denominator of the relative error, > 0: entries whose gradients
  /// are both below it are judged by their absolute error divided by `relative_floor`.
  double relative_floor = 1e-6;
};

/// @brief The outcome of a gradient check.
struct GradientCheckResult {
  /// @brief The largest absolute error `|analytic - numeric|` over all entries.
  double max_abs_error = 0.0;
  /// @brief The largest relative error over all entries.
  double max_rel_error = 0.0;
  /// @brief The (column-major, linear) index of the entry with the largest relative error.
  Index worst_index = -1;
  /// @brief The analytic gradient at `worst_index`.
  double worst_analytic = 0.0;
  /// @brief The finite-difference gradient at `worst_index`.
  double worst_numeric = 0.0;
  /// @brief The number of entries checked.
  Index num_checked = 0;

  /// @brief Whether the largest relative error is at most `tolerance` (and is not NaN).
  /// @param tolerance the largest relative error accepted.
  [[nodiscard]] bool passed(double tolerance) const noexcept { return max_rel_error <= tolerance; }
};

namespace detail {

template <class Loss, class Plain, class DerivedG>
GradientCheckResult check_entries(Loss& loss, Plain point, const Eigen::MatrixBase<DerivedG>& analytic,
                                  const GradientCheckOptions& options) {
  require_positive("options.step", options.step);
  require_positive("options.relative_floor", options.relative_floor);
  require(analytic.rows() == point.rows() && analytic.cols() == point.cols(), "analytic.size()",
          analytic.size(), "must match the point's shape");
  GradientCheckResult result;
  result.num_checked = point.size();
  for (Index i = 0; i < point.size(); ++i) {
    const double p = point.data()[i];
    const double h = options.step * std::max(1.0, std::abs(p));
    point.data()[i] = p + h;
    const double up = static_cast<double>(loss(std::as_const(point)));
    point.data()[i] = p - h;
    const double down = static_cast<double>(loss(std::as_const(point)));
    point.data()[i] = p;
    const double numeric = (up - down) / (2.0 * h);
    const double a = analytic.derived().coeff(i % point.rows(), i / point.rows());
    const double abs_error = std::abs(a - numeric);
    const double rel_error =
        abs_error / std::max({std::abs(a), std::abs(numeric), options.relative_floor});
    result.max_abs_error = std::max(result.max_abs_error, abs_error);
    if (result.worst_index < 0 || std::isnan(rel_error) || rel_error > result.max_rel_error) {
      result.max_rel_error = rel_error;
      result.worst_index = i;
      result.worst_analytic = a;
      result.worst_numeric = numeric;
      if (std::isnan(rel_error)) {  // a NaN loss or gradient: nothing else matters
        result.max_abs_error = abs_error;
        return result;
      }
    }
  }
  return result;
}

}  // namespace detail

/// @brief Checks an analytic parameter gradient against central finite differences.
/// @param loss a callable `double(const Eigen::VectorXd& params)`.
/// @param params the point at which the gradient is checked.
/// @param analytic the analytic gradient of `loss` at `params` (same length).
/// @param options the step and the relative-error floor.
/// @return the largest absolute and relative errors and where the worst one is.
template <class Loss>
  requires std::invocable<Loss&, const Eigen::VectorXd&>
GradientCheckResult check_gradient(Loss&& loss, const Eigen::VectorXd& params,
                                   const Eigen::VectorXd& analytic,
                                   const GradientCheckOptions& options = {}) {
  return detail::check_entries(loss, Eigen::VectorXd(params), analytic, options);
}

/// @brief Checks an analytic input gradient (a batch, `rows x B`) against central finite
/// differences; `worst_index` is column-major (row `worst_index % rows`, column
/// `worst_index / rows`).
/// @param loss a callable `double(const Eigen::MatrixXd& x)`.
/// @param x the input at which the gradient is checked.
/// @param analytic the analytic gradient of `loss` with respect to `x` (same shape).
/// @param options the step and the relative-error floor.
/// @return the largest absolute and relative errors and where the worst one is.
template <class Loss>
  requires std::invocable<Loss&, const Eigen::MatrixXd&>
GradientCheckResult check_input_gradient(Loss&& loss, const Eigen::MatrixXd& x,
                                         const Eigen::MatrixXd& analytic,
                                         const GradientCheckOptions& options = {}) {
  return detail::check_entries(loss, Eigen::MatrixXd(x), analytic, options);
}

}  // namespace armxfer
