#pragma once
/// @file
/// @brief The report's charts as standalone SVG documents: learning curves with confidence bands,
/// bar charts with confidence intervals, and heatmaps over a 2-D domain (e.g. the workspace).
///
/// Every chart is one `<svg>` element with `xmlns`, `width`, `height` and `viewBox` (so it can be
/// saved as a file or inlined in HTML), a `<title>`, a frame with numeric axis ticks, axis labels
/// and a legend (a colour bar for heatmaps). All text is XML-escaped; no coordinate is ever NaN or
/// infinite (non-finite data points are skipped, out-of-range ones clamped to the plot area). No
/// `id` attributes are used, so many charts can be inlined in one HTML page.
///
/// Drawn elements carry a `class`: `title`, `frame`, `grid`, `tick`, `tick-label`, `axis-label`,
/// `legend`, `band` (one `<polygon>` per run of finite band points), `mean-line`, `bar`,
/// `error-bar`, `bar-value`, `cell`, `colorbar`.
///
/// Colours follow the Okabe-Ito colour-blind-safe palette (`figure_palette`); heatmaps use the
/// perceptually uniform, colour-blind-safe viridis map with NaN cells light grey.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "armxfer/core/error.hpp"
#include "armxfer/eval/curves.hpp"
#include "armxfer/eval/escape.hpp"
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

namespace detail {

/// A pixel coordinate as attribute text, two decimals; non-finite becomes 0 and magnitudes are
/// clamped, so no coordinate can be NaN or infinite.
inline std::string px(double v) {
  if (!std::isfinite(v)) v = 0;
  v = std::clamp(v, -1e6, 1e6);
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s(buf, static_cast<std::size_t>(std::max(n, 0)));
  if (s == "-0.00") s = "0.00";
  return s;
}

/// A value with `sig` significant digits for labels (whole numbers from 1000 to 10^7 in full,
/// e.g. "1234"); "n/a" when not finite.
inline std::string sig_num(double v, int sig = 3) {
  if (!std::isfinite(v)) return "n/a";
  if (v == 0) v = 0;  // no "-0"
  char buf[48];
  const int n = std::abs(v) >= 1000 && std::abs(v) < 1e7 ? std::snprintf(buf, sizeof buf, "%.0f", v)
                                                         : std::snprintf(buf, sizeof buf, "%.*g", sig, v);
  return std::string(buf, static_cast<std::size_t>(std::max(n, 0)));
}

/// `text` cut to at most `max_chars` bytes, ending in "..." when cut (never inside a UTF-8
/// sequence).
inline std::string truncate_text(std::string_view text, double max_chars) {
  if (!(max_chars < static_cast<double>(text.size()))) return std::string(text);  // fits (or no limit)
  const auto limit = static_cast<std::size_t>(std::max(4.0, std::floor(max_chars)));
  if (text.size() <= limit) return std::string(text);
  std::size_t cut = limit - 3;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return std::string(text.substr(0, cut)) + "...";
}

/// A numeric axis: its range and tick positions.
struct Axis {
  double lo = 0;               ///< Value at the axis start.
  double hi = 1;               ///< Value at the axis end.
  double step = 0.2;           ///< Tick spacing.
  std::vector<double> ticks{};   ///< Tick values inside [lo, hi].
};

/// 1, 2, 2.5, 5 or 10 times a power of ten, near `range / target`.
inline double nice_step(double range, int target) {
  const double raw = range / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double nf = f <= 1 ? 1 : f <= 2 ? 2 : f <= 2.5 ? 2.5 : f <= 5 ? 5 : 10;
  return nf * mag;
}

/// Axis over [lo, hi] (finite) with about `target` ticks; an automatic end (`extend_*`) is
/// rounded outwards to a tick, a fixed one is kept.
inline Axis make_axis(double lo, double hi, int target, bool extend_lo, bool extend_hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) lo = 0, hi = 1;
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo <= 1e-12 * std::max(1.0, std::abs(lo))) {
    const double pad = lo != 0 ? 0.1 * std::abs(lo) : 0.5;
    if (extend_lo) lo -= pad;
    if (extend_hi) hi += pad;
    if (hi - lo <= 1e-12 * std::max(1.0, std::abs(lo))) hi = lo + 2 * pad;
  }
  Axis a;
  a.step = nice_step(hi - lo, target);
  if (extend_lo) lo = std::floor(lo / a.step + 1e-9) * a.step;
  if (extend_hi) hi = std::ceil(hi / a.step - 1e-9) * a.step;
  a.lo = lo;
  a.hi = hi;
  const double k0 = std::ceil(lo / a.step - 1e-9), k1 = std::floor(hi / a.step + 1e-9);
  if (std::isfinite(k0) && std::isfinite(k1) && k1 - k0 <= 50) {
    for (double k = k0; k <= k1; k += 1) {
      const double t = k * a.step;
      a.ticks.push_back(t == 0 ? 0.0 : t);
    }
  }
  return a;
}

/// Tick label text for `v` on an axis with spacing `step`: enough decimals for the spacing, and a
/// k / M suffix for large magnitudes (e.g. "250k", "1.5M").
inline std::string tick_label(double v, double step, double max_abs) {
  double scale = 1;
  const char* suffix = "";
  if (max_abs >= 1e6) {
    scale = 1e6;
    suffix = "M";
  } else if (max_abs >= 1e4) {
    scale = 1e3;
    suffix = "k";
  }
  const double s = step / scale;
  int decimals = 0;
  while (decimals < 10) {
    const double scaled = s * std::pow(10.0, decimals);
    if (std::abs(scaled - std::round(scaled)) <= 1e-6 * std::max(1.0, scaled)) break;
    ++decimals;
  }
  double x = v / scale;
  if (std::abs(x) < 0.5 * std::pow(10.0, -decimals)) return "0";
  char buf[48];
  const int n = std::snprintf(buf, sizeof buf, "%.*f%s", decimals, x, suffix);
  return std::string(buf, static_cast<std::size_t>(std::max(n, 0)));
}

/// Longest tick label of an axis, in characters.
inline std::size_t longest_tick_label(const Axis& a) {
  const double max_abs = std::max(std::abs(a.lo), std::abs(a.hi));
  std::size_t m = 1;
  for (const double t : a.ticks) m = std::max(m, tick_label(t, a.step, max_abs).size());
  return m;
}

/// Approximate width in pixels of `text` in a sans-serif font of `font_px`.
inline double text_width(std::string_view text, double font_px) {
  return 0.6 * font_px * static_cast<double>(text.size());
}

/// A plot area (pixels) with a numeric x and y axis.
struct PlotArea {
  double x0 = 0, y0 = 0, w = 1, h = 1;  ///< Top-left corner and size of the plot area.
  Axis x, y;                            ///< The axes.

  /// Pixel x of data value `v`, clamped to the plot area.
  [[nodiscard]] double px_x(double v) const {
    const double t = (v - x.lo) / (x.hi - x.lo);
    return x0 + std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * w;
  }
  /// Pixel y of data value `v` (up is larger), clamped to the plot area.
  [[nodiscard]] double px_y(double v) const {
    const double t = (v - y.lo) / (y.hi - y.lo);
    return y0 + h - std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * h;
  }
};

/// Throws unless the chart size is usable.
inline void check_chart_options(const ChartOptions& opt, std::string_view who) {
  require(opt.width >= 200 && opt.width <= 20000, concat(who, ": ChartOptions::width"), opt.width,
          "must be in [200, 20000] pixels");
  require(opt.height >= 150 && opt.height <= 20000, concat(who, ": ChartOptions::height"), opt.height,
          "must be in [150, 20000] pixels");
  if (std::isfinite(opt.y_min) && std::isfinite(opt.y_max)) {
    require(opt.y_min < opt.y_max, concat(who, ": ChartOptions::y_min"), opt.y_min,
            concat("must be < y_max = ", opt.y_max));
  }
  require(!std::isinf(opt.y_min), concat(who, ": ChartOptions::y_min"), opt.y_min, "must be finite or NaN (auto)");
  require(!std::isinf(opt.y_max), concat(who, ": ChartOptions::y_max"), opt.y_max, "must be finite or NaN (auto)");
}

/// Appends a `<text>` element.
inline void text(std::string& out, double x, double y, std::string_view content, double font_px,
                 std::string_view anchor, std::string_view cls, std::string_view extra = {}) {
  out += "<text class=\"";
  out += cls;
  out += "\" x=\"" + px(x) + "\" y=\"" + px(y) + "\" font-size=\"" + px(font_px) + "\" text-anchor=\"";
  out += anchor;
  out += "\" fill=\"#222222\"";
  if (!extra.empty()) {
    out += ' ';
    out += extra;
  }
  out += '>';
  out += xml_escape(content);
  out += "</text>\n";
}

/// Opening of a chart document: `<svg ...>`, `<title>`, white background, visible title.
inline std::string svg_begin(const ChartOptions& opt, std::string_view kind) {
  std::string out = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(opt.width) + "\" height=\"" +
                    std::to_string(opt.height) + "\" viewBox=\"0 0 " + std::to_string(opt.width) + " " +
                    std::to_string(opt.height) + "\" font-family=\"sans-serif\" role=\"img\" class=\"armxfer-chart ";
  out += kind;
  out += "\">\n<title>";
  out += xml_escape(opt.title.empty() ? std::string("armxfer ").append(kind) : opt.title);
  out += "</title>\n<rect class=\"background\" x=\"0\" y=\"0\" width=\"" + std::to_string(opt.width) + "\" height=\"" +
         std::to_string(opt.height) + "\" fill=\"#ffffff\"/>\n";
  if (!opt.title.empty()) text(out, opt.width / 2.0, 22, opt.title, 15, "middle", "title", "font-weight=\"bold\"");
  return out;
}

/// Top margin: room for the title.
inline double top_margin(const ChartOptions& opt) { return opt.title.empty() ? 14 : 36; }

/// Draws the frame, grid lines, ticks with labels on the axes that have `numeric_*`, and the axis
/// labels. `x_label_y` is the baseline of the x label.
inline void draw_axes(std::string& out, const PlotArea& p, const ChartOptions& opt, bool numeric_x, bool numeric_y,
                      bool grid, double x_label_y) {
  const double bottom = p.y0 + p.h;
  if (numeric_y) {
    const double max_abs = std::max(std::abs(p.y.lo), std::abs(p.y.hi));
    for (const double t : p.y.ticks) {
      const double y = p.px_y(t);
      if (grid) {
        out += "<line class=\"grid\" x1=\"" + px(p.x0) + "\" y1=\"" + px(y) + "\" x2=\"" + px(p.x0 + p.w) +
               "\" y2=\"" + px(y) + "\" stroke=\"#e6e6e6\" stroke-width=\"1\"/>\n";
      }
      out += "<line class=\"tick\" x1=\"" + px(p.x0 - 5) + "\" y1=\"" + px(y) + "\" x2=\"" + px(p.x0) + "\" y2=\"" +
             px(y) + "\" stroke=\"#555555\" stroke-width=\"1\"/>\n";
      text(out, p.x0 - 8, y + 4, tick_label(t, p.y.step, max_abs), 11, "end", "tick-label");
    }
  }
  if (numeric_x) {
    const double max_abs = std::max(std::abs(p.x.lo), std::abs(p.x.hi));
    for (const double t : p.x.ticks) {
      const double x = p.px_x(t);
      if (grid) {
        out += "<line class=\"grid\" x1=\"" + px(x) + "\" y1=\"" + px(p.y0) + "\" x2=\"" + px(x) + "\" y2=\"" +
               px(bottom) + "\" stroke=\"#e6e6e6\" stroke-width=\"1\"/>\n";
      }
      out += "<line class=\"tick\" x1=\"" + px(x) + "\" y1=\"" + px(bottom) + "\" x2=\"" + px(x) + "\" y2=\"" +
             px(bottom + 5) + "\" stroke=\"#555555\" stroke-width=\"1\"/>\n";
      text(out, x, bottom + 18, tick_label(t, p.x.step, max_abs), 11, "middle", "tick-label");
    }
  }
  out += "<rect class=\"frame\" x=\"" + px(p.x0) + "\" y=\"" + px(p.y0) + "\" width=\"" + px(p.w) + "\" height=\"" +
         px(p.h) + "\" fill=\"none\" stroke=\"#555555\" stroke-width=\"1\"/>\n";
  if (!opt.x_label.empty()) text(out, p.x0 + p.w / 2, x_label_y, opt.x_label, 12, "middle", "axis-label");
  if (!opt.y_label.empty()) {
    const double cx = 16, cy = p.y0 + p.h / 2;
    text(out, cx, cy, opt.y_label, 12, "middle", "axis-label", "transform=\"rotate(-90 " + px(cx) + " " + px(cy) + ")\"");
  }
}

/// The colour of item `i`: its own when given, otherwise the palette's.
inline std::string item_colour(const std::string& own, std::size_t i) {
  if (!own.empty()) return own;
  const auto pal = figure_palette();
  return pal[i % pal.size()];
}

/// Viridis colour at `t` in [0, 1] (11 samples, linearly interpolated), as `#rrggbb`.
inline std::string viridis(double t) {
  static constexpr std::array<std::array<int, 3>, 11> stops = {{{68, 1, 84},
                                                                {72, 36, 117},
                                                                {65, 68, 135},
                                                                {53, 95, 141},
                                                                {42, 120, 142},
                                                                {33, 145, 140},
                                                                {34, 168, 132},
                                                                {68, 191, 112},
                                                                {122, 209, 81},
                                                                {189, 223, 38},
                                                                {253, 231, 37}}};
  if (!std::isfinite(t)) t = 0;
  t = std::clamp(t, 0.0, 1.0) * 10;
  const auto i = std::min<std::size_t>(static_cast<std::size_t>(t), 9);
  const double f = t - static_cast<double>(i);
  char buf[8];
  int rgb[3];
  for (int c = 0; c < 3; ++c) {
    const double v = stops[i][static_cast<std::size_t>(c)] +
                     f * (stops[i + 1][static_cast<std::size_t>(c)] - stops[i][static_cast<std::size_t>(c)]);
    rgb[c] = std::clamp(static_cast<int>(std::lround(v)), 0, 255);
  }
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", rgb[0], rgb[1], rgb[2]);
  return std::string(buf, 7);
}

/// The value (y) axis of a chart: the data range [lo, hi], replaced by `opt.y_min` / `opt.y_max`
/// where they are set, widened to unit length when empty; ticks rounded outwards on automatic ends.
inline Axis value_axis(double lo, double hi, const ChartOptions& opt) {
  const bool auto_lo = !std::isfinite(opt.y_min), auto_hi = !std::isfinite(opt.y_max);
  if (!auto_lo) lo = opt.y_min;
  if (!auto_hi) hi = opt.y_max;
  if (hi <= lo) {
    if (auto_hi) hi = lo + 1;
    else lo = hi - 1;
  }
  return make_axis(lo, hi, 5, auto_lo, auto_hi);
}

}  // namespace detail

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
