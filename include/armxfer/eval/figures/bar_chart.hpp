#pragma once
/// @file
/// @brief `bar_chart_svg`: bars with confidence intervals as a standalone SVG document (see
/// eval/figures.hpp); one bar per category, the intervals' values on the y axis, sizes in pixels.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <string>

#include "armxfer/eval/escape.hpp"
#include "armxfer/eval/figures/chart_inputs.hpp"
#include "armxfer/eval/figures/svg.hpp"

namespace armxfer {

/// A bar chart with confidence intervals: per bar, a rectangle from 0 (or the nearest axis end)
/// to the mean, an error bar from `lo` to `hi`, and the mean written above it (3 significant
/// digits). Names go under the bars, rotated when they do not fit (and cut, ending in "...", when
/// even rotated they do not). The y axis includes 0 and the
/// finite means and interval ends, unless `opt.y_min` / `opt.y_max` fix it.
///
/// @param bars the bars, left to right; an empty span draws empty axes
/// @param opt  title, axis labels, size in pixels, optional y range
/// @return a standalone SVG document
/// @throws std::invalid_argument when the options are unusable.
[[nodiscard]] inline std::string bar_chart_svg(std::span<const Bar> bars, const ChartOptions& opt) {
  detail::check_chart_options(opt, "bar_chart_svg");
  double y_lo = 0, y_hi = 0;
  std::size_t longest_name = 0;
  for (const Bar& b : bars) {
    longest_name = std::max(longest_name, b.name.size());
    for (const double v : {b.value.mean, b.value.lo, b.value.hi}) {
      if (std::isfinite(v)) {
        y_lo = std::min(y_lo, v);
        y_hi = std::max(y_hi, v);
      }
    }
  }
  if (y_hi <= y_lo) y_hi = y_lo + 1;
  const double headroom = 0.1 * (y_hi - y_lo);  // room for the value labels
  if (y_hi > 0) y_hi += headroom;
  if (y_lo < 0) y_lo -= headroom;
  detail::PlotArea p;
  p.y = detail::value_axis(y_lo, y_hi, opt);
  p.x = detail::Axis{0, 1, 1, {}};
  const double left = 30 + detail::text_width(std::string(detail::longest_tick_label(p.y), '0'), 11) + 10;
  p.x0 = left;
  p.y0 = detail::top_margin(opt) + 16;  // a row for the legend above the plot
  p.w = std::max(20.0, opt.width - left - 16);
  const double n = static_cast<double>(std::max<std::size_t>(bars.size(), 1));
  const double slot = p.w / n;
  const double name_font = 11;
  const double name_w = detail::text_width(std::string(longest_name, 'x'), name_font);
  const bool rotate = name_w > 0.95 * slot;
  constexpr double angle = 35;
  const double sin_a = std::sin(angle * 3.14159265358979 / 180), cos_a = std::cos(angle * 3.14159265358979 / 180);
  // Rotated names are cut to fit a third of the height and the room left of the first bar's
  // centre (unrotated names fit their slot by construction).
  const double rotated_w = std::min({name_w, (opt.height / 3.0 - 14) / sin_a, (left + slot / 2 - 4) / cos_a});
  const double name_h = rotate ? rotated_w * sin_a + 14 : 16.0;
  const double name_chars = rotate ? rotated_w / (0.6 * name_font) : std::numeric_limits<double>::infinity();
  p.h = std::max(20.0, opt.height - p.y0 - 30 - name_h - (opt.x_label.empty() ? 0 : 16));

  std::string out = detail::svg_begin(opt, "bar-chart");
  detail::draw_axes(out, p, opt, false, true, true, p.y0 + p.h + name_h + 24);
  const double base = p.px_y(std::clamp(0.0, p.y.lo, p.y.hi));
  const double bw = std::min(0.6 * slot, 90.0);
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const Bar& b = bars[i];
    const std::string colour = xml_escape(detail::item_colour(b.color, i));
    const double cx = p.x0 + slot * (static_cast<double>(i) + 0.5);
    double label_y = base - 6;
    if (std::isfinite(b.value.mean)) {
      const double ym = p.px_y(b.value.mean);
      out += "<rect class=\"bar\" x=\"" + detail::px(cx - bw / 2) + "\" y=\"" + detail::px(std::min(ym, base)) +
             "\" width=\"" + detail::px(bw) + "\" height=\"" + detail::px(std::abs(base - ym)) + "\" fill=\"" +
             colour + "\"/>\n";
      label_y = std::min(ym, base) - 6;
    }
    if (std::isfinite(b.value.lo) && std::isfinite(b.value.hi)) {
      const double ylo = p.px_y(b.value.lo), yhi = p.px_y(b.value.hi);
      const double cap = 0.15 * bw;
      out += "<g class=\"error-bar\" stroke=\"#222222\" stroke-width=\"1.5\">\n";
      out += "<line x1=\"" + detail::px(cx) + "\" y1=\"" + detail::px(ylo) + "\" x2=\"" + detail::px(cx) + "\" y2=\"" +
             detail::px(yhi) + "\"/>\n";
      for (const double y : {ylo, yhi}) {
        out += "<line x1=\"" + detail::px(cx - cap) + "\" y1=\"" + detail::px(y) + "\" x2=\"" + detail::px(cx + cap) +
               "\" y2=\"" + detail::px(y) + "\"/>\n";
      }
      out += "</g>\n";
      label_y = std::min(label_y, std::min(ylo, yhi) - 6);
    }
    label_y = std::max(label_y, p.y0 + 12);
    detail::text(out, cx, label_y, detail::sig_num(b.value.mean), 11, "middle", "bar-value");
    const double ny = p.y0 + p.h + 16;
    if (rotate) {
      detail::text(out, cx, ny, detail::truncate_text(b.name, name_chars), name_font, "end", "tick-label",
                   "transform=\"rotate(-" + detail::px(angle) + " " + detail::px(cx) + " " + detail::px(ny) + ")\"");
    } else {
      detail::text(out, cx, ny, b.name, name_font, "middle", "tick-label");
    }
  }
  // Legend, above the plot's right end: what the marks mean.
  const double lx = p.x0 + p.w - 160, ly = p.y0 - 6;
  out += "<g class=\"legend\">\n<rect x=\"" + detail::px(lx) + "\" y=\"" + detail::px(ly - 8) +
         "\" width=\"10\" height=\"10\" fill=\"#888888\"/>\n";
  detail::text(out, lx + 14, ly + 1, "mean", 10, "start", "legend-label");
  out += "<line x1=\"" + detail::px(lx + 60) + "\" y1=\"" + detail::px(ly - 9) + "\" x2=\"" + detail::px(lx + 60) +
         "\" y2=\"" + detail::px(ly + 3) + "\" stroke=\"#222222\" stroke-width=\"1.5\"/>\n";
  detail::text(out, lx + 66, ly + 1, "confidence interval", 10, "start", "legend-label");
  out += "</g>\n</svg>\n";
  return out;
}

}  // namespace armxfer
