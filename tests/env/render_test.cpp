#include "../io/temp_dir.hpp"

#include <armxfer/env/render.hpp>
#include <armxfer/env/vec_env.hpp>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace armxfer;

namespace {

// Every complete tag `<name ...>` of `svg` that has attribute class="cls".
std::vector<std::string> tags_of_class(const std::string& svg, const std::string& cls) {
  std::vector<std::string> out;
  const std::string key = "class=\"" + cls + "\"";
  for (std::size_t pos = svg.find(key); pos != std::string::npos; pos = svg.find(key, pos + 1)) {
    const std::size_t open = svg.rfind('<', pos), close = svg.find('>', pos);
    out.push_back(svg.substr(open, close - open + 1));
  }
  return out;
}

std::string attr(const std::string& tag, const std::string& name) {
  const std::string key = " " + name + "=\"";
  const std::size_t p = tag.find(key);
  if (p == std::string::npos) return {};
  const std::size_t b = p + key.size();
  return tag.substr(b, tag.find('"', b) - b);
}

float num_attr(const std::string& tag, const std::string& name) { return std::stof(attr(tag, name)); }

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

bool well_formed(const std::string& svg) {
  std::string t = svg;
  while (!t.empty() && (t.back() == '\n' || t.back() == ' ')) t.pop_back();
  return t.rfind("<svg", 0) == 0 && t.size() >= 6 && t.compare(t.size() - 6, 6, "</svg>") == 0 &&
         count(t, "<svg") == 1 && count(t, "<g") == count(t, "</g>");
}

template <int N, class TaskT>
void check_state_svg() {
  Env<PlanarArm<N>, TaskT> env;
  env.reset(3);
  for (int i = 0; i < 5; ++i) env.step(Vector<float, N>::Constant(0.3f));
  const RenderOptions opt;
  const std::string svg = render_state(env, opt);
  INFO("N = " << N);
  CHECK(well_formed(svg));

  const auto links = tags_of_class(svg, "link");
  REQUIRE(links.size() == static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) CHECK(attr(links[static_cast<std::size_t>(i)], "stroke") == link_colour(i));
  CHECK(tags_of_class(svg, "joint").size() == static_cast<std::size_t>(N));
  CHECK(tags_of_class(svg, "workspace").size() == 1);

  const auto target = tags_of_class(svg, "target");
  REQUIRE(target.size() == 1);
  CHECK(attr(target[0], "fill") == RenderColours::target);

  // The world-to-pixel transform puts the end effector (dot and tip of the last link) where FK says.
  const SvgCanvas canvas(opt.margin * env.arm().reach(), float(opt.size_px));
  const Eigen::Vector2f ee_px = canvas.to_pixel(env.arm().end_effector(env.q()));
  const auto ee = tags_of_class(svg, "end-effector");
  REQUIRE(ee.size() == 1);
  CHECK(attr(ee[0], "fill") == RenderColours::end_effector);
  CHECK(num_attr(ee[0], "cx") == Approx(ee_px.x()).margin(0.011));
  CHECK(num_attr(ee[0], "cy") == Approx(ee_px.y()).margin(0.011));
  CHECK(num_attr(links.back(), "x2") == Approx(ee_px.x()).margin(0.011));
  CHECK(num_attr(links.back(), "y2") == Approx(ee_px.y()).margin(0.011));
  const Eigen::Vector2f base_px = canvas.to_pixel(Eigen::Vector2f::Zero());
  CHECK(num_attr(links.front(), "x1") == Approx(base_px.x()).margin(0.011));
  CHECK(num_attr(links.front(), "y1") == Approx(base_px.y()).margin(0.011));
  const Eigen::Vector2f tgt_px = canvas.to_pixel(env.target());
  CHECK(num_attr(target[0], "cx") == Approx(tgt_px.x()).margin(0.011));
  CHECK(num_attr(target[0], "cy") == Approx(tgt_px.y()).margin(0.011));

  const auto ball = tags_of_class(svg, "ball");
  if constexpr (std::is_same_v<TaskT, Task<Push>>) {
    REQUIRE(ball.size() == 1);
    CHECK(attr(ball[0], "fill") == RenderColours::ball);
    const Eigen::Vector2f ball_px = canvas.to_pixel(env.ball());
    CHECK(num_attr(ball[0], "cx") == Approx(ball_px.x()).margin(0.011));
    CHECK(num_attr(ball[0], "cy") == Approx(ball_px.y()).margin(0.011));
    // Drawn at its true radius.
    CHECK(num_attr(ball[0], "r") ==
          Approx(env.task().params.ball_radius * env.arm().reach() * canvas.scale()).margin(0.011));
  } else {
    CHECK(ball.empty());
  }
}

}  // namespace

TEST_CASE("link colours start red, blue, purple and stay distinct for 9 links", "[env][render]") {
  CHECK(link_colour(0) == "#d62728");
  CHECK(link_colour(1) == "#1f77b4");
  CHECK(link_colour(2) == "#9467bd");
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < i; ++j) CHECK(link_colour(i) != link_colour(j));
  CHECK(link_colour(9) == link_colour(0));
  for (int i = 0; i < 9; ++i) CHECK(link_colour(i) != RenderColours::target);
}

TEST_CASE("render_state draws N links in order, the target, the ball for Push, at FK positions", "[env][render]") {
  check_state_svg<2, Task<Reach>>();
  check_state_svg<3, Task<Reach>>();
  check_state_svg<7, Task<Reach>>();
  check_state_svg<2, Task<Push>>();
  check_state_svg<3, Task<Push>>();
  check_state_svg<7, Task<Push>>();
}

TEST_CASE("SvgCanvas maps the world square onto the panel, y up", "[env][render]") {
  const SvgCanvas c(1.0f, 200.0f);
  CHECK(c.scale() == Approx(100.0f));
  CHECK(c.to_pixel({0, 0}).isApprox(Eigen::Vector2f(100, 100)));
  CHECK(c.to_pixel({1, 0}).isApprox(Eigen::Vector2f(200, 100)));
  CHECK(c.to_pixel({0, 1}).isApprox(Eigen::Vector2f(100, 0)));   // world +y is up: pixel y shrinks
  CHECK(c.to_pixel({-1, -1}).isApprox(Eigen::Vector2f(0, 200)));
  const SvgCanvas shifted(0.5f, 100.0f, Eigen::Vector2f(1, 1), Eigen::Vector2f(300, 10));
  CHECK(shifted.to_pixel({1, 1}).isApprox(Eigen::Vector2f(350, 60)));
  const Eigen::Vector2f p(0.3f, -0.7f);
  CHECK(shifted.to_world(shifted.to_pixel(p)).isApprox(p, 1e-5f));
  CHECK_THROWS_AS(SvgCanvas(0.0f, 100.0f), std::invalid_argument);
}

TEST_CASE("frames come from any arm, an Env or a VecEnv lane, and agree", "[env][render]") {
  using E = Env<PlanarArm<3>, Task<Push>>;
  E env;
  env.reset(VecEnv<E>::episode_seed(9, 1, 0));
  VecEnv<E> venv(2);
  venv.reset(9);
  const Frame a = make_frame(env), b = make_frame(venv, 1);
  REQUIRE(a.joints.size() == 4);
  REQUIRE(b.joints.size() == 4);
  for (std::size_t i = 0; i < 4; ++i) CHECK(a.joints[i].isApprox(b.joints[i]));
  CHECK(a.end_effector().isApprox(env.end_effector()));
  REQUIRE(a.ball.has_value());
  CHECK(a.ball->isApprox(env.ball()));
  CHECK(a.ball_radius == Approx(0.05f));
  CHECK(a.reach == Approx(1.0f));
  CHECK(a.links() == 3);
  // A Frame of an arbitrary arm, configuration and target.
  const PlanarArm<5, double> arm = PlanarArm<5, double>::uniform(2.0);
  const Frame f = make_frame(arm, Vector<double, 5>::Constant(0.2), Vector<double, 2>(0.5, 0.5));
  CHECK(f.links() == 5);
  CHECK(!f.ball.has_value());
  CHECK(f.reach == Approx(2.0f));
  CHECK(tags_of_class(render_frame(f), "link").size() == 5);
}

TEST_CASE("episodes render as an animated SVG and as a strip of frames", "[env][render]") {
  Env<PlanarArm<2>, Task<Push>> env;
  EpisodeRecorder rec;
  env.reset(4);
  rec.record(env);
  for (int i = 0; i < 30; ++i) {
    env.step(Vector<float, 2>(0.5f, -0.3f));
    rec.record(env);
  }
  REQUIRE(rec.size() == 31);
  RenderOptions opt;
  opt.strip_frames = 5;
  const std::string anim = rec.animated_svg(opt);
  CHECK(well_formed(anim));
  CHECK(count(anim, "<g class=\"frame\"") == 31);
  CHECK(count(anim, "<animate ") == 31);
  CHECK(count(anim, "repeatCount=\"indefinite\"") == 31);
  CHECK(tags_of_class(anim, "link").size() == 62);
  CHECK(tags_of_class(anim, "ball").size() == 31);
  CHECK(tags_of_class(anim, "trace").size() == 30);  // from the second frame on

  const std::string strip = rec.strip_svg(opt);
  CHECK(well_formed(strip));
  CHECK(count(strip, "<g class=\"panel\"") == 5);
  CHECK(tags_of_class(strip, "link").size() == 10);
  CHECK(tags_of_class(strip, "workspace").size() == 5);
  const std::size_t svg_end = strip.find('>');
  CHECK(num_attr(strip.substr(0, svg_end), "width") == Approx(5.0f * float(opt.size_px)));
  // The last panel shows the last frame, shifted by four panel widths.
  const auto ee = tags_of_class(strip, "end-effector");
  REQUIRE(ee.size() == 5);
  const SvgCanvas last(opt.margin, float(opt.size_px), Eigen::Vector2f::Zero(),
                       Eigen::Vector2f(4.0f * float(opt.size_px), 0));
  CHECK(num_attr(ee.back(), "cx") == Approx(last.to_pixel(env.end_effector()).x()).margin(0.011));

  // Subsampling long episodes keeps the first and last frames.
  opt.max_animation_frames = 10;
  CHECK(count(render_animation(rec.frames(), opt), "<g class=\"frame\"") == 10);
  // Short episodes give fewer panels.
  opt.strip_frames = 50;
  CHECK(count(render_strip(rec.frames(), opt), "<g class=\"panel\"") == 31);

  CHECK_THROWS_AS(render_animation({}, opt), std::invalid_argument);
  CHECK_THROWS_AS(render_strip({}, opt), std::invalid_argument);
}

TEST_CASE("save_svg writes the document atomically", "[env][render]") {
  namespace fs = std::filesystem;
  const io_test::TempDir tmp;
  const fs::path& dir = tmp.path();
  Env<PlanarArm<3>, Task<Reach>> env;
  env.reset(1);
  const std::string svg = render_state(env);
  const fs::path path = dir / "state.svg";
  save_svg(path, svg);
  save_svg(path, svg);  // replacing an existing file
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  CHECK(ss.str() == svg);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  CHECK(files == 1);  // no temporary left behind
  CHECK_THROWS(save_svg(dir / "missing" / "x.svg", svg));
}
