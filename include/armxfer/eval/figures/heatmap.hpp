#pragma once
/// @file
/// @brief `heatmap_svg`: a matrix of values over a 2-D domain (e.g. the workspace, in its own
/// units) as a standalone SVG document with a viridis colour bar (see eval/figures.hpp); sizes in
/// pixels.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "armxfer/core/error.hpp"
#include "armxfer/eval/figures/chart_inputs.hpp"
#include "armxfer/eval/figures/svg.hpp"

namespace armxfer {

/// A heatmap of `values` over the rectangle `[x_min, x_max] x [y_min, y_max]`: row 0 is the top
/// (y_max) row, column 0 the left (x_min) column, each cell one equal-sized rectangle coloured on
/// the viridis scale from `opt.value_min` (or the smallest finite value) to `opt.value_max` (or
/// the largest); values outside are clamped to the scale's ends. NaN cells (e.g. outside the
/// workspace) are light grey, with a "no data" legend entry. The plot keeps the domain's aspect
/// ratio. A colour bar on the right shows the scale with its min, middle and max values and
/// `colorbar_label`. `opt.y_min` / `opt.y_max` are not used.
///
/// @param values         the cell values, rows from the top, at least 1 x 1
/// @param x_min          left edge of the domain (x unit, e.g. reach units)
/// @param x_max          right edge, > x_min
/// @param y_min          bottom edge
/// @param y_max          top edge, > y_min
/// @param opt            title, axis labels, size in pixels, optional colour-scale range
/// @param colorbar_label what the colour encodes (e.g. "success rate")
/// @return a standalone SVG document
/// @throws std::invalid_argument for an empty matrix, a bad domain or unusable options.
[[nodiscard]] inline std::string heatmap_svg(const Eigen::MatrixXd& values, double x_min, double x_max, double y_min,
                                             double y_max, const ChartOptions& opt, const std::string& colorbar_label) {
  detail::check_chart_options(opt, "heatmap_svg");
  require(values.rows() > 0 && values.cols() > 0, "heatmap_svg: values",
          concat(values.rows(), " x ", values.cols(), " matrix"), "must have at least one row and one column");
  require(std::isfinite(x_min), "heatmap_svg: x_min", x_min, "must be finite");
  require(std::isfinite(x_max) && x_max > x_min, "heatmap_svg: x_max", x_max, concat("must be finite and > x_min = ", x_min));
  require(std::isfinite(y_min), "heatmap_svg: y_min", y_min, "must be finite");
  require(std::isfinite(y_max) && y_max > y_min, "heatmap_svg: y_max", y_max, concat("must be finite and > y_min = ", y_min));
  require(!std::isinf(opt.value_min), "heatmap_svg: ChartOptions::value_min", opt.value_min, "must be finite or NaN (auto)");
  require(!std::isinf(opt.value_max), "heatmap_svg: ChartOptions::value_max", opt.value_max, "must be finite or NaN (auto)");

  double v_lo = std::numeric_limits<double>::infinity(), v_hi = -v_lo;
  bool any_nan = false;
  for (Eigen::Index r = 0; r < values.rows(); ++r) {
    for (Eigen::Index c = 0; c < values.cols(); ++c) {
      const double v = values(r, c);
      if (std::isfinite(v)) {
        v_lo = std::min(v_lo, v);
        v_hi = std::max(v_hi, v);
      } else {
        any_nan = true;
      }
    }
  }
  if (!(v_lo <= v_hi)) v_lo = 0, v_hi = 1;
  if (std::isfinite(opt.value_min)) v_lo = opt.value_min;
  if (std::isfinite(opt.value_max)) v_hi = opt.value_max;
  if (v_hi < v_lo) std::swap(v_lo, v_hi);
  const double v_span = v_hi - v_lo;

  detail::PlotArea p;
  p.x = detail::make_axis(x_min, x_max, 5, false, false);
  p.y = detail::make_axis(y_min, y_max, 5, false, false);
  const double left = 30 + detail::text_width(std::string(detail::longest_tick_label(p.y), '0'), 11) + 10;
  const double colorbar_w = 110;
  p.x0 = left;
  p.y0 = detail::top_margin(opt);
  const double avail_w = std::max(20.0, opt.width - left - colorbar_w - 10);
  const double avail_h = std::max(20.0, opt.height - p.y0 - 50);
  const double aspect = (x_max - x_min) / (y_max - y_min);
  p.w = std::min(avail_w, avail_h * aspect);
  p.h = p.w / aspect;
  if (!(p.w >= 1) || !(p.h >= 1)) p.w = avail_w, p.h = avail_h;  // extreme aspect ratios: fill the area

  std::string out = detail::svg_begin(opt, "heatmap");
  out += "<g class=\"cells\" shape-rendering=\"crispEdges\">\n";
  const auto rows = static_cast<double>(values.rows()), cols = static_cast<double>(values.cols());
  for (Eigen::Index r = 0; r < values.rows(); ++r) {
    const double ya = p.y0 + p.h * static_cast<double>(r) / rows, yb = p.y0 + p.h * static_cast<double>(r + 1) / rows;
    for (Eigen::Index c = 0; c < values.cols(); ++c) {
      const double xa = p.x0 + p.w * static_cast<double>(c) / cols, xb = p.x0 + p.w * static_cast<double>(c + 1) / cols;
      const double v = values(r, c);
      const std::string fill =
          std::isfinite(v) ? detail::viridis(v_span > 0 ? (v - v_lo) / v_span : 0.5) : std::string("#dddddd");
      out += "<rect class=\"cell\" x=\"" + detail::px(xa) + "\" y=\"" + detail::px(ya) + "\" width=\"" +
             detail::px(xb - xa) + "\" height=\"" + detail::px(yb - ya) + "\" fill=\"" + fill + "\"/>\n";
    }
  }
  out += "</g>\n";
  detail::draw_axes(out, p, opt, true, true, false, p.y0 + p.h + 38);

  // Colour bar: stacked segments, max at the top.
  const double bx = p.x0 + p.w + 18, bw = 16, by = p.y0, bh = std::max(20.0, std::min(p.h, 240.0));
  constexpr int segments = 48;
  out += "<g class=\"colorbar\" shape-rendering=\"crispEdges\">\n";
  for (int k = 0; k < segments; ++k) {
    const double t = 1 - (k + 0.5) / segments;
    out += "<rect x=\"" + detail::px(bx) + "\" y=\"" + detail::px(by + bh * k / segments) + "\" width=\"" +
           detail::px(bw) + "\" height=\"" + detail::px(bh / segments + 0.5) + "\" fill=\"" + detail::viridis(t) +
           "\"/>\n";
  }
  out += "<rect x=\"" + detail::px(bx) + "\" y=\"" + detail::px(by) + "\" width=\"" + detail::px(bw) + "\" height=\"" +
         detail::px(bh) + "\" fill=\"none\" stroke=\"#555555\" stroke-width=\"1\"/>\n";
  out += "</g>\n<g class=\"legend\">\n";
  detail::text(out, bx + bw + 5, by + 10, detail::sig_num(v_hi), 11, "start", "colorbar-max");
  detail::text(out, bx + bw + 5, by + bh / 2 + 4, detail::sig_num(0.5 * (v_lo + v_hi)), 11, "start", "colorbar-mid");
  detail::text(out, bx + bw + 5, by + bh, detail::sig_num(v_lo), 11, "start", "colorbar-min");
  if (!colorbar_label.empty()) {
    const double cx = bx + bw + 66, cy = by + bh / 2;
    detail::text(out, cx, cy, colorbar_label, 12, "middle", "axis-label",
                 "transform=\"rotate(90 " + detail::px(cx) + " " + detail::px(cy) + ")\"");
  }
  if (any_nan) {
    const double ny = by + bh + 14;
    out += "<rect x=\"" + detail::px(bx) + "\" y=\"" + detail::px(ny) + "\" width=\"" + detail::px(bw) +
           "\" height=\"10\" fill=\"#dddddd\" stroke=\"#555555\" stroke-width=\"0.5\"/>\n";
    detail::text(out, bx + bw + 5, ny + 9, "no data", 11, "start", "legend-label");
  }
  out += "</g>\n</svg>\n";
  return out;
}

}  // namespace armxfer
