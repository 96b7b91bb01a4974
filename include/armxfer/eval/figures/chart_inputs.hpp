#pragma once
/// @file
/// @brief What the report's charts are given (see eval/figures.hpp): the Okabe-Ito palette
/// (`figure_palette`), the shared layout and labels (`ChartOptions`, sizes in pixels, axis ranges
/// in data units, NaN for automatic), a learning curve of a line chart (`Series`) and a bar of a
/// bar chart (`Bar`).
#include <limits>
#include <string>
#include <vector>

#include "armxfer/eval/curves.hpp"
#include "armxfer/eval/statistics.hpp"

namespace armxfer {

/// The Okabe-Ito colour-blind-safe palette as `#rrggbb` strings, in the order series and bars
/// use them when their colour is empty: blue, vermillion, bluish green, orange, reddish purple,
/// sky blue, black, yellow.
[[nodiscard]] inline std::vector<std::string> figure_palette() {
  return {"#0072B2", "#D55E00", "#009E73", "#E69F00", "#CC79A7", "#56B4E9", "#000000", "#F0E442"};
}

/// Layout and labels shared by the charts. Sizes are in pixels.
struct ChartOptions {
  std::string title{};    ///< Chart title (also the SVG `<title>`).
  std::string x_label{};  ///< Label under the x axis.
  std::string y_label{};  ///< Label beside the y axis.
  int width = 640;      ///< Document width, >= 200.
  int height = 400;     ///< Document height, >= 150.
  /// Lower end of the y axis; NaN: automatic (from the data, rounded to a tick).
  double y_min = std::numeric_limits<double>::quiet_NaN();
  /// Upper end of the y axis; NaN: automatic (from the data, rounded to a tick).
  double y_max = std::numeric_limits<double>::quiet_NaN();
  /// Heatmaps: value at the bottom of the colour scale; NaN: the smallest finite value.
  double value_min = std::numeric_limits<double>::quiet_NaN();
  /// Heatmaps: value at the top of the colour scale; NaN: the largest finite value.
  double value_max = std::numeric_limits<double>::quiet_NaN();
};

/// One learning curve of a line chart: the band's mean as a line, its `lo..hi` as a translucent
/// area.
struct Series {
  std::string name{};   ///< Legend entry.
  std::string color{};  ///< CSS colour; empty: the next `figure_palette()` colour.
  Band band{};          ///< Steps, mean, lo, hi (equal lengths; non-finite points are skipped).
};

/// One bar of a bar chart: the interval's mean as the bar, `lo..hi` as an error bar.
struct Bar {
  std::string name{};   ///< Category name under the bar.
  std::string color{};  ///< CSS colour; empty: the next `figure_palette()` colour.
  Interval value{};     ///< Mean and confidence interval (a NaN mean draws no bar, writes "n/a").
};

}  // namespace armxfer
