#pragma once
/// @file
/// @brief SVG rendering of environment states and episodes (the report's figure style).
///
/// Everything works from a `Frame`: the joint points of any planar arm, the target and, for Push,
/// the ball. So code that never sees an `Env` (a transferred policy, a recorded dataset) renders
/// the same pictures. Colours: links red, blue, purple, then orange, teal, brown, olive, pink,
/// grey, cycling; joints small dark circles; the end effector a red dot; the target a green dot;
/// the ball a blue disc at its true radius; the workspace a faint circle of radius = reach; the
/// end-effector trace a thin polyline.
///
/// Every drawn element carries a `class` attribute (`workspace`, `trace`, `target`, `ball`,
/// `link`, `joint`, `end-effector`, `label`), so tools and tests can find them.
#include <armxfer/env/env.hpp>
#include <armxfer/env/vec_env.hpp>
#include <armxfer/io/binary.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace armxfer {

/// Link colours in drawing order, base to tip: red, blue, purple, orange, teal, brown, olive,
/// pink, grey (an arm with more links cycles through them).
inline constexpr std::array<std::string_view, 9> link_palette = {
    "#d62728", "#1f77b4", "#9467bd", "#ff7f0e", "#17becf", "#8c564b", "#bcbd22", "#e377c2", "#7f7f7f"};

/// Colour of link `i` (0 = the link at the base).
[[nodiscard]] constexpr std::string_view link_colour(int i) noexcept {
  return link_palette[static_cast<std::size_t>(i) % link_palette.size()];
}

/// Fixed colours of the non-link elements.
struct RenderColours {
  static constexpr std::string_view end_effector = "#d62728";  ///< End-effector dot (red).
  static constexpr std::string_view target = "#2ca02c";        ///< Target dot (green).
  static constexpr std::string_view ball = "#1f77b4";          ///< Ball disc (blue).
  static constexpr std::string_view joint = "#333333";         ///< Joint circles (dark grey).
  static constexpr std::string_view workspace = "#bbbbbb";     ///< Workspace circle (faint grey).
  static constexpr std::string_view trace = "#d62728";         ///< End-effector trace (faint red).
  static constexpr std::string_view background = "#ffffff";    ///< Background.
};

/// One picture's worth of state, arm-independent. Points are in the world frame (length unit of
/// the arm), base at the origin.
struct Frame {
  std::vector<Eigen::Vector2f> joints;  ///< Base, the joints, the end effector (N + 1 points).
  Eigen::Vector2f target = Eigen::Vector2f::Zero();  ///< Target point.
  std::optional<Eigen::Vector2f> ball;  ///< Ball centre (Push), absent for Reach.
  float ball_radius = 0;                ///< Ball radius (drawn at true size).
  float reach = 1;                      ///< Total reach: radius of the workspace circle.
  int step = 0;                         ///< Step index in the episode (for labels).

  /// The end effector: the last joint point (the origin for an empty frame).
  [[nodiscard]] Eigen::Vector2f end_effector() const {
    return joints.empty() ? Eigen::Vector2f::Zero() : joints.back();
  }
  /// Number of links drawn.
  [[nodiscard]] int links() const noexcept { return joints.empty() ? 0 : static_cast<int>(joints.size()) - 1; }
};

/// A frame of arm `arm` in configuration `q` with a target and, optionally, a ball.
template <class Arm>
[[nodiscard]] Frame make_frame(const Arm& arm, const typename Arm::Configuration& q,
                               const Vector<typename Arm::scalar_type, 2>& target,
                               std::optional<Vector<typename Arm::scalar_type, 2>> ball = std::nullopt,
                               double ball_radius = 0, int step = 0) {
  Frame f;
  const auto p = arm.joint_positions(q);
  f.joints.reserve(static_cast<std::size_t>(p.cols()));
  for (Index i = 0; i < p.cols(); ++i) f.joints.push_back(p.col(i).template cast<float>());
  f.target = target.template cast<float>();
  if (ball) f.ball = ball->template cast<float>();
  f.ball_radius = static_cast<float>(ball_radius);
  f.reach = static_cast<float>(arm.reach());
  f.step = step;
  return f;
}

/// The current state of `env` as a frame (a task with a ball draws it at `params.ball_radius`).
template <class Arm, class TaskT>
[[nodiscard]] Frame make_frame(const Env<Arm, TaskT>& env) {
  if constexpr (requires { env.ball(); }) {
    return make_frame(env.arm(), env.q(), env.target(), env.ball(),
                      env.task().params.ball_radius * env.arm().reach(), env.steps());
  } else {
    return make_frame(env.arm(), env.q(), env.target(), std::nullopt, 0.0, env.steps());
  }
}

/// The current state of environment `b` of `venv` as a frame.
template <class E>
[[nodiscard]] Frame make_frame(const VecEnv<E>& venv, Index b) {
  using S = typename E::Scalar;
  const auto& s = venv.state();
  const typename E::arm_type::Configuration q = s.q.col(b);
  const Vector<S, 2> target = s.target.col(b);
  if constexpr (requires { s.ball; }) {
    const Vector<S, 2> ball = s.ball.col(b);
    return make_frame(venv.arm(), q, target, ball, venv.task().params.ball_radius * venv.arm().reach(), s.t[b]);
  } else {
    return make_frame(venv.arm(), q, target, std::nullopt, 0.0, s.t[b]);
  }
}

/// Drawing settings. Sizes ending in `_px` are in pixels; the rest as documented.
struct RenderOptions {
  int size_px = 360;               ///< Width and height of one panel.
  float margin = 1.12f;            ///< Half the panel's world extent, in reaches.
  bool workspace = true;           ///< Draw the workspace circle.
  bool trace = true;               ///< Draw the end-effector trace (episodes only).
  bool labels = true;              ///< Write the step index in each strip panel / animation frame.
  float link_width_px = 6;         ///< Stroke width of the links.
  float joint_radius_px = 3.5f;    ///< Radius of the joint circles.
  float end_effector_radius_px = 5;///< Radius of the end-effector dot.
  float target_radius_px = 6;      ///< Radius of the target dot.
  float trace_width_px = 1.5f;     ///< Stroke width of the trace.
  double frame_seconds = 0.05;     ///< Animation: display time of one frame.
  int strip_frames = 6;            ///< Strip: number of panels (evenly spaced, first and last included).
  int max_animation_frames = 400;  ///< Animation: longer episodes are subsampled to this many frames.
};

/// A world-to-pixel transform for one square panel, y up, with SVG primitive writers.
///
/// The world square `[centre - half_extent, centre + half_extent]^2` maps onto the pixel square
/// `[origin, origin + size_px]^2`; world +x is pixel +x, world +y is pixel -y.
class SvgCanvas {
 public:
  /// A panel of `size_px` pixels showing `half_extent` world units either side of `centre`, with
  /// its top-left corner at pixel `origin_px` of the document.
  SvgCanvas(float half_extent, float size_px, Eigen::Vector2f centre = Eigen::Vector2f::Zero(),
            Eigen::Vector2f origin_px = Eigen::Vector2f::Zero())
      : centre_(centre), origin_(origin_px), size_(size_px), scale_(0) {
    require(std::isfinite(half_extent) && half_extent > 0, "SvgCanvas: half_extent", half_extent,
            "must be finite and > 0");
    require(std::isfinite(size_px) && size_px > 0, "SvgCanvas: size_px", size_px, "must be finite and > 0");
    scale_ = size_px / (2 * half_extent);
  }

  /// Pixel coordinates of world point `p`.
  [[nodiscard]] Eigen::Vector2f to_pixel(const Eigen::Vector2f& p) const noexcept {
    const float h = 0.5f * size_;
    return {origin_.x() + h + (p.x() - centre_.x()) * scale_, origin_.y() + h - (p.y() - centre_.y()) * scale_};
  }
  /// World point at pixel `px` (the inverse of `to_pixel`).
  [[nodiscard]] Eigen::Vector2f to_world(const Eigen::Vector2f& px) const noexcept {
    const float h = 0.5f * size_;
    return {centre_.x() + (px.x() - origin_.x() - h) / scale_, centre_.y() - (px.y() - origin_.y() - h) / scale_};
  }
  /// Pixels per world unit.
  [[nodiscard]] float scale() const noexcept { return scale_; }
  /// Panel width and height in pixels.
  [[nodiscard]] float size_px() const noexcept { return size_; }
  /// Top-left corner of the panel in document pixels.
  [[nodiscard]] const Eigen::Vector2f& origin_px() const noexcept { return origin_; }

  /// Appends a line between world points `a` and `b`.
  void line(std::string& out, const Eigen::Vector2f& a, const Eigen::Vector2f& b, std::string_view stroke,
            float width_px, std::string_view cls) const {
    const Eigen::Vector2f pa = to_pixel(a), pb = to_pixel(b);
    out += "<line class=\"";
    out += cls;
    out += "\" x1=\"" + num(pa.x()) + "\" y1=\"" + num(pa.y()) + "\" x2=\"" + num(pb.x()) + "\" y2=\"" +
           num(pb.y()) + "\" stroke=\"";
    out += stroke;
    out += "\" stroke-width=\"" + num(width_px) + "\" stroke-linecap=\"round\"/>\n";
  }

  /// Appends a circle at world point `c` with radius `radius_px` pixels; empty `fill` or `stroke`
  /// means none.
  void circle(std::string& out, const Eigen::Vector2f& c, float radius_px, std::string_view fill,
              std::string_view stroke, float stroke_width_px, std::string_view cls, float opacity = 1) const {
    const Eigen::Vector2f pc = to_pixel(c);
    out += "<circle class=\"";
    out += cls;
    out += "\" cx=\"" + num(pc.x()) + "\" cy=\"" + num(pc.y()) + "\" r=\"" + num(radius_px) + "\" fill=\"";
    out += fill.empty() ? std::string_view("none") : fill;
    out += "\"";
    if (!stroke.empty()) {
      out += " stroke=\"";
      out += stroke;
      out += "\" stroke-width=\"" + num(stroke_width_px) + "\"";
    }
    if (opacity < 1) out += " opacity=\"" + num(opacity) + "\"";
    out += "/>\n";
  }

  /// Appends a polyline through world points `pts` (nothing for fewer than two points).
  void polyline(std::string& out, std::span<const Eigen::Vector2f> pts, std::string_view stroke, float width_px,
                std::string_view cls, float opacity = 1) const {
    if (pts.size() < 2) return;
    out += "<polyline class=\"";
    out += cls;
    out += "\" fill=\"none\" stroke=\"";
    out += stroke;
    out += "\" stroke-width=\"" + num(width_px) + "\" stroke-linejoin=\"round\"";
    if (opacity < 1) out += " stroke-opacity=\"" + num(opacity) + "\"";
    out += " points=\"";
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector2f p = to_pixel(pts[i]);
      if (i) out += ' ';
      out += num(p.x()) + "," + num(p.y());
    }
    out += "\"/>\n";
  }

  /// Appends text at pixel offset (`dx_px`, `dy_px`) from the panel's top-left corner.
  void text(std::string& out, float dx_px, float dy_px, std::string_view content, float font_px = 12) const {
    out += "<text class=\"label\" x=\"" + num(origin_.x() + dx_px) + "\" y=\"" + num(origin_.y() + dy_px) +
           "\" font-family=\"sans-serif\" font-size=\"" + num(font_px) + "\" fill=\"#555555\">";
    out += content;  // callers pass plain text without markup characters
    out += "</text>\n";
  }

  /// `x` formatted with two decimals (SVG attribute text).
  [[nodiscard]] static std::string num(float x) {
    char buf[32];
    const int n = std::snprintf(buf, sizeof buf, "%.2f", static_cast<double>(x));
    return std::string(buf, static_cast<std::size_t>(std::max(n, 0)));
  }

 private:
  Eigen::Vector2f centre_, origin_;
  float size_, scale_;
};

namespace detail {
/// Opening tag of an SVG document of the given pixel size, with a white background.
inline std::string svg_open(float width, float height) {
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + SvgCanvas::num(width) + "\" height=\"" +
                  SvgCanvas::num(height) + "\" viewBox=\"0 0 " + SvgCanvas::num(width) + " " +
                  SvgCanvas::num(height) + "\">\n";
  s += "<rect width=\"100%\" height=\"100%\" fill=\"";
  s += RenderColours::background;
  s += "\"/>\n";
  return s;
}

/// The canvas of panel `panel` (left to right) for frames of reach `reach`.
inline SvgCanvas panel_canvas(const RenderOptions& opt, float reach, int panel) {
  require(opt.size_px > 0, "RenderOptions::size_px", opt.size_px, "must be > 0");
  require(std::isfinite(opt.margin) && opt.margin > 0, "RenderOptions::margin", opt.margin, "must be > 0");
  const float s = static_cast<float>(opt.size_px);
  return SvgCanvas(opt.margin * reach, s, Eigen::Vector2f::Zero(), Eigen::Vector2f(s * static_cast<float>(panel), 0));
}

/// Draws the static workspace circle.
inline void draw_workspace(std::string& out, const SvgCanvas& c, const RenderOptions& opt, float reach) {
  if (opt.workspace)
    c.circle(out, Eigen::Vector2f::Zero(), reach * c.scale(), "", RenderColours::workspace, 1.0f, "workspace");
}

/// Draws one frame's moving parts (trace, target, ball, links, joints, end effector).
inline void draw_frame(std::string& out, const SvgCanvas& c, const Frame& f, const RenderOptions& opt,
                       std::span<const Eigen::Vector2f> trace) {
  if (opt.trace) c.polyline(out, trace, RenderColours::trace, opt.trace_width_px, "trace", 0.45f);
  c.circle(out, f.target, opt.target_radius_px, RenderColours::target, "", 0, "target");
  if (f.ball) c.circle(out, *f.ball, f.ball_radius * c.scale(), RenderColours::ball, "", 0, "ball", 0.85f);
  for (int i = 0; i < f.links(); ++i)
    c.line(out, f.joints[static_cast<std::size_t>(i)], f.joints[static_cast<std::size_t>(i) + 1], link_colour(i),
           opt.link_width_px, "link");
  for (int i = 0; i < f.links(); ++i)
    c.circle(out, f.joints[static_cast<std::size_t>(i)], opt.joint_radius_px, RenderColours::joint, "", 0, "joint");
  if (!f.joints.empty())
    c.circle(out, f.end_effector(), opt.end_effector_radius_px, RenderColours::end_effector, "", 0, "end-effector");
}

/// Validates a frame sequence for the episode renderers.
inline void require_frames(std::span<const Frame> frames, std::string_view who) {
  if (frames.empty()) throw std::invalid_argument(concat(who, ": no frames to render"));
}
}  // namespace detail

/// An SVG document (one panel) of frame `f`; `trace` is an optional end-effector polyline.
[[nodiscard]] inline std::string render_frame(const Frame& f, const RenderOptions& opt = {},
                                              std::span<const Eigen::Vector2f> trace = {}) {
  const SvgCanvas c = detail::panel_canvas(opt, f.reach, 0);
  std::string out = detail::svg_open(c.size_px(), c.size_px());
  detail::draw_workspace(out, c, opt, f.reach);
  detail::draw_frame(out, c, f, opt, trace);
  out += "</svg>\n";
  return out;
}

/// An SVG document of the current state of `env`.
template <class Arm, class TaskT>
[[nodiscard]] std::string render_state(const Env<Arm, TaskT>& env, const RenderOptions& opt = {}) {
  return render_frame(make_frame(env), opt);
}

/// An animated SVG of an episode: one `<g>` per frame whose `visibility` is switched by a looping
/// SMIL `<animate>` (frame i shows during `[i, i + 1) * frame_seconds`); the workspace is static.
/// Episodes longer than `max_animation_frames` are subsampled (first and last frames kept).
/// Throws `std::invalid_argument` on an empty sequence.
[[nodiscard]] inline std::string render_animation(std::span<const Frame> frames, const RenderOptions& opt = {}) {
  detail::require_frames(frames, "render_animation");
  require(opt.frame_seconds > 0, "RenderOptions::frame_seconds", opt.frame_seconds, "must be > 0");
  const float reach = frames.front().reach;
  const SvgCanvas c = detail::panel_canvas(opt, reach, 0);
  std::vector<Eigen::Vector2f> trace;
  trace.reserve(frames.size());
  for (const Frame& f : frames) trace.push_back(f.end_effector());

  const int n_all = static_cast<int>(frames.size());
  const int n = opt.max_animation_frames > 1 ? std::min(n_all, opt.max_animation_frames) : n_all;
  auto pick = [&](int k) { return n == 1 ? 0 : static_cast<int>((static_cast<long>(k) * (n_all - 1)) / (n - 1)); };
  const double total = opt.frame_seconds * n;

  std::string out = detail::svg_open(c.size_px(), c.size_px());
  detail::draw_workspace(out, c, opt, reach);
  for (int k = 0; k < n; ++k) {
    const int i = pick(k);
    const Frame& f = frames[static_cast<std::size_t>(i)];
    out += "<g class=\"frame\" visibility=\"" + std::string(k == 0 ? "visible" : "hidden") + "\">\n";
    if (n > 1) {
      const double t0 = static_cast<double>(k) / n, t1 = static_cast<double>(k + 1) / n;
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "<animate attributeName=\"visibility\" values=\"hidden;visible;hidden\" keyTimes=\"0;%.6f;%.6f\" "
                    "dur=\"%.3fs\" calcMode=\"discrete\" repeatCount=\"indefinite\"/>\n",
                    t0, t1, total);
      out += buf;
    }
    detail::draw_frame(out, c, f, opt, std::span<const Eigen::Vector2f>(trace.data(), static_cast<std::size_t>(i) + 1));
    if (opt.labels) c.text(out, 8, 16, "t = " + std::to_string(f.step));
    out += "</g>\n";
  }
  out += "</svg>\n";
  return out;
}

/// A strip of `opt.strip_frames` panels side by side (evenly spaced over the episode, first and
/// last included; fewer when the episode is shorter), each with the trace so far.
/// Throws `std::invalid_argument` on an empty sequence.
[[nodiscard]] inline std::string render_strip(std::span<const Frame> frames, const RenderOptions& opt = {}) {
  detail::require_frames(frames, "render_strip");
  require(opt.strip_frames > 0, "RenderOptions::strip_frames", opt.strip_frames, "must be > 0");
  const int n_all = static_cast<int>(frames.size());
  const int k = std::min(opt.strip_frames, n_all);
  const float reach = frames.front().reach;
  std::vector<Eigen::Vector2f> trace;
  trace.reserve(frames.size());
  for (const Frame& f : frames) trace.push_back(f.end_effector());
  const float s = static_cast<float>(opt.size_px);
  std::string out = detail::svg_open(s * static_cast<float>(k), s);
  for (int p = 0; p < k; ++p) {
    const int i = k == 1 ? n_all - 1 : static_cast<int>((static_cast<long>(p) * (n_all - 1)) / (k - 1));
    const Frame& f = frames[static_cast<std::size_t>(i)];
    const SvgCanvas c = detail::panel_canvas(opt, reach, p);
    out += "<g class=\"panel\">\n";
    detail::draw_workspace(out, c, opt, reach);
    detail::draw_frame(out, c, f, opt, std::span<const Eigen::Vector2f>(trace.data(), static_cast<std::size_t>(i) + 1));
    if (opt.labels) c.text(out, 8, 16, "t = " + std::to_string(f.step));
    out += "</g>\n";
  }
  out += "</svg>\n";
  return out;
}

/// Collects the frames of an episode for `render_animation` and `render_strip`.
///
/// Recording allocates (it stores frames); keep it out of performance-critical loops.
class EpisodeRecorder {
 public:
  /// Appends a frame.
  void record(const Frame& f) { frames_.push_back(f); }
  /// Appends the current state of `env`.
  template <class Arm, class TaskT>
  void record(const Env<Arm, TaskT>& env) {
    frames_.push_back(make_frame(env));
  }
  /// Drops every frame.
  void clear() noexcept { frames_.clear(); }
  /// The recorded frames.
  [[nodiscard]] const std::vector<Frame>& frames() const noexcept { return frames_; }
  /// Number of recorded frames.
  [[nodiscard]] std::size_t size() const noexcept { return frames_.size(); }
  /// The episode as an animated SVG (see `render_animation`).
  [[nodiscard]] std::string animated_svg(const RenderOptions& opt = {}) const { return render_animation(frames_, opt); }
  /// The episode as a strip of frames (see `render_strip`).
  [[nodiscard]] std::string strip_svg(const RenderOptions& opt = {}) const { return render_strip(frames_, opt); }

 private:
  std::vector<Frame> frames_;
};

/// Writes `svg` to `path` atomically (temporary file + rename, see `write_file_atomic`); the
/// directory must exist. Throws `IoError` naming the path on failure.
inline void save_svg(const std::filesystem::path& path, std::string_view svg) { write_file_atomic(path, svg); }

}  // namespace armxfer
