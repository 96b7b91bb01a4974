#pragma once
/// @file
/// @brief The SVG primitives the charts are drawn with (see eval/figures.hpp), internal
/// (`detail`): attribute and label number formatting (pixel coordinates with two decimals, never
/// NaN or infinite), numeric axes with rounded tick steps, the plot area's data-to-pixel mapping
/// (clamped to the area), escaped `<text>` elements, the document opening, frame/grid/ticks/axis
/// labels, palette colours, the viridis colour map and the value axis. Sizes are in pixels.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "armxfer/core/error.hpp"
#include "armxfer/eval/escape.hpp"
#include "armxfer/eval/figures/chart_inputs.hpp"

namespace armxfer {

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

}  // namespace armxfer
