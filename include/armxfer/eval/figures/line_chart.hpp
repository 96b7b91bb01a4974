#pragma once
/// @file
/// @brief `line_chart_svg`: learning curves with confidence bands as a standalone SVG document
/// (see eval/figures.hpp); steps on the x axis, the bands' values on the y axis, sizes in pixels.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>

#include "armxfer/core/error.hpp"
#include "armxfer/eval/curves.hpp"
#include "armxfer/eval/escape.hpp"
#include "armxfer/eval/figures/chart_inputs.hpp"
#include "armxfer/eval/figures/svg.hpp"

namespace armxfer {

/// A line chart of learning curves: per series, the band's `lo..hi` as a translucent polygon
/// (one per run of consecutive points with finite step, lo and hi) and its mean as a line (broken
/// at non-finite points), plus a legend on the right (at most a third of the width; longer names are
/// cut, ending in "..."). The x axis spans all finite steps; the y
/// axis the finite mean/lo/hi values, unless `opt.y_min` / `opt.y_max` fix it (values outside are
/// clamped to the frame).
///
/// @param series the curves; an empty span draws empty axes
/// @param opt    title, axis labels, size in pixels, optional y range
/// @return a standalone SVG document
/// @throws std::invalid_argument when a band's vectors differ in length (naming the series) or the
///         options are unusable.
[[nodiscard]] inline std::string line_chart_svg(std::span<const Series> series, const ChartOptions& opt) {
  detail::check_chart_options(opt, "line_chart_svg");
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  std::size_t longest_name = 0;
  for (std::size_t s = 0; s < series.size(); ++s) {
    const Band& b = series[s].band;
    if (b.mean.size() != b.steps.size() || b.lo.size() != b.steps.size() || b.hi.size() != b.steps.size()) {
      throw std::invalid_argument(concat("line_chart_svg: series[", s, "] \"", series[s].name, "\": band has ",
                                         b.steps.size(), " steps, ", b.mean.size(), " means, ", b.lo.size(), " lo, ",
                                         b.hi.size(), " hi: sizes must be equal"));
    }
    longest_name = std::max(longest_name, series[s].name.size());
    for (std::size_t i = 0; i < b.steps.size(); ++i) {
      if (!std::isfinite(b.steps[i])) continue;
      bool any = false;
      for (const double v : {b.mean[i], b.lo[i], b.hi[i]}) {
        if (std::isfinite(v)) {
          y_lo = std::min(y_lo, v);
          y_hi = std::max(y_hi, v);
          any = true;
        }
      }
      if (any) {
        x_lo = std::min(x_lo, b.steps[i]);
        x_hi = std::max(x_hi, b.steps[i]);
      }
    }
  }
  if (!(x_lo <= x_hi)) x_lo = 0, x_hi = 1;
  if (!(y_lo <= y_hi)) y_lo = 0, y_hi = 1;
  detail::PlotArea p;
  p.y = detail::value_axis(y_lo, y_hi, opt);
  p.x = detail::make_axis(x_lo, x_hi, 6, true, true);
  const double font = 12;
  const double legend_w =
      series.empty() ? 0.0 : std::min(opt.width / 3.0, 34 + detail::text_width(std::string(longest_name, 'x'), font));
  const double left = 30 + detail::text_width(std::string(detail::longest_tick_label(p.y), '0'), 11) + 10;
  p.x0 = left;
  p.y0 = detail::top_margin(opt);
  p.w = std::max(20.0, opt.width - left - 16 - legend_w);
  p.h = std::max(20.0, opt.height - p.y0 - 50);

  std::string out = detail::svg_begin(opt, "line-chart");
  detail::draw_axes(out, p, opt, true, true, true, p.y0 + p.h + 38);
  for (std::size_t s = 0; s < series.size(); ++s) {
    const Band& b = series[s].band;
    const std::string colour = xml_escape(detail::item_colour(series[s].color, s));
    // Band polygons: runs of points with finite step, lo and hi.
    std::size_t i = 0;
    while (i < b.steps.size()) {
      auto ok = [&](std::size_t k) {
        return std::isfinite(b.steps[k]) && std::isfinite(b.lo[k]) && std::isfinite(b.hi[k]);
      };
      if (!ok(i)) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < b.steps.size() && ok(j)) ++j;
      out += "<polygon class=\"band\" fill=\"" + colour + "\" fill-opacity=\"0.2\" stroke=\"none\" points=\"";
      for (std::size_t k = i; k < j; ++k) out += detail::px(p.px_x(b.steps[k])) + "," + detail::px(p.px_y(b.hi[k])) + " ";
      for (std::size_t k = j; k-- > i;) out += detail::px(p.px_x(b.steps[k])) + "," + detail::px(p.px_y(b.lo[k])) + " ";
      out.back() = '"';
      out += "/>\n";
      i = j;
    }
    // Mean line: runs of points with finite step and mean.
    i = 0;
    while (i < b.steps.size()) {
      auto ok = [&](std::size_t k) { return std::isfinite(b.steps[k]) && std::isfinite(b.mean[k]); };
      if (!ok(i)) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < b.steps.size() && ok(j)) ++j;
      if (j - i == 1) {
        out += "<circle class=\"mean-line\" cx=\"" + detail::px(p.px_x(b.steps[i])) + "\" cy=\"" +
               detail::px(p.px_y(b.mean[i])) + "\" r=\"2.5\" fill=\"" + colour + "\"/>\n";
      } else {
        out += "<polyline class=\"mean-line\" fill=\"none\" stroke=\"" + colour +
               "\" stroke-width=\"2\" stroke-linejoin=\"round\" points=\"";
        for (std::size_t k = i; k < j; ++k) out += detail::px(p.px_x(b.steps[k])) + "," + detail::px(p.px_y(b.mean[k])) + " ";
        out.back() = '"';
        out += "/>\n";
      }
      i = j;
    }
  }
  // Legend, right of the plot.
  const double lx = p.x0 + p.w + 12;
  for (std::size_t s = 0; s < series.size(); ++s) {
    const std::string colour = xml_escape(detail::item_colour(series[s].color, s));
    const double ly = p.y0 + 8 + 20 * static_cast<double>(s);
    out += "<g class=\"legend\">\n<rect x=\"" + detail::px(lx) + "\" y=\"" + detail::px(ly - 6) +
           "\" width=\"22\" height=\"12\" fill=\"" + colour + "\" fill-opacity=\"0.2\"/>\n";
    out += "<line x1=\"" + detail::px(lx) + "\" y1=\"" + detail::px(ly) + "\" x2=\"" + detail::px(lx + 22) +
           "\" y2=\"" + detail::px(ly) + "\" stroke=\"" + colour + "\" stroke-width=\"2\"/>\n";
    detail::text(out, lx + 28, ly + 4, detail::truncate_text(series[s].name, (legend_w - 34) / (0.6 * font)), font,
                 "start", "legend-label");
    out += "</g>\n";
  }
  out += "</svg>\n";
  return out;
}

}  // namespace armxfer
