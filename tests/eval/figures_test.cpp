// Tests for armxfer/eval/figures.hpp: every chart is a well-formed standalone SVG with no NaN or
// infinity, text is escaped, and the marks (bands, bars, cells) are there in the right numbers.
#include <armxfer/eval/figures.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "eval_test_support.hpp"

using armxfer::Band;
using armxfer::Bar;
using armxfer::ChartOptions;
using armxfer::Interval;
using armxfer::Series;
using Catch::Matchers::Contains;
using eval_test::check_standalone_svg;
using eval_test::count;
using eval_test::invalid_argument_of;

namespace {
constexpr double qnan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

Band ramp(double scale, int points = 11) {
  Band b;
  for (int i = 0; i < points; ++i) {
    const double s = 100000.0 * i;
    b.steps.push_back(s);
    b.mean.push_back(scale * i / (points - 1));
    b.lo.push_back(scale * i / (points - 1) - 0.05);
    b.hi.push_back(scale * i / (points - 1) + 0.05);
  }
  return b;
}
}  // namespace

TEST_CASE("figure_palette: distinct #rrggbb colours", "[figures]") {
  const auto pal = armxfer::figure_palette();
  REQUIRE(pal.size() >= 6);
  CHECK(std::set<std::string>(pal.begin(), pal.end()).size() == pal.size());
  for (const auto& c : pal) {
    CHECK(c.size() == 7);
    CHECK(c[0] == '#');
  }
}

TEST_CASE("line_chart_svg: standalone, one band polygon and one mean line per series, escaped", "[figures]") {
  const std::vector<Series> series = {{"scratch <PPO> & co", "", ramp(1.0)}, {"transfer \"oracle\"", "#123456", ramp(0.8)}};
  const ChartOptions opt{.title = "Push: success <rate>", .x_label = "environment steps", .y_label = "success rate"};
  const std::string svg = armxfer::line_chart_svg(series, opt);
  check_standalone_svg(svg);
  CHECK(count(svg, "<polygon class=\"band\"") == 2);
  CHECK(count(svg, "<polyline class=\"mean-line\"") == 2);
  CHECK(count(svg, "<g class=\"legend\">") == 2);
  CHECK_THAT(svg, Contains("scratch &lt;PPO&gt; &amp; co"));
  CHECK_THAT(svg, Contains("transfer &quot;oracle&quot;"));
  CHECK_THAT(svg, Contains("<title>Push: success &lt;rate&gt;</title>"));
  CHECK(svg.find("<PPO>") == std::string::npos);
  CHECK_THAT(svg, Contains("#123456"));
  CHECK_THAT(svg, Contains(armxfer::figure_palette()[0]));  // the empty colour takes the palette's first
  CHECK_THAT(svg, Contains(">environment steps</text>"));
  CHECK_THAT(svg, Contains(">success rate</text>"));
  // Numeric tick labels: steps 0..1M get k/M labels, the y axis 0..1 decimal ones.
  CHECK_THAT(svg, Contains(">1.0M</text>"));
  CHECK_THAT(svg, Contains(">0.50</text>"));
  CHECK(count(svg, "class=\"tick-label\"") >= 8);
  // A legend name too long for a third of the width is cut.
  const std::vector<Series> long_name = {{std::string(200, 'n') + "END", "", ramp(1.0)}};
  const std::string cut = armxfer::line_chart_svg(long_name, ChartOptions{});
  CHECK_THAT(cut, Contains("nnn...</text>"));
  CHECK(cut.find("END") == std::string::npos);
}

TEST_CASE("line_chart_svg: non-finite points are skipped, bands split into runs", "[figures]") {
  Band b = ramp(1.0);
  b.lo[5] = qnan;      // splits the band polygon into two runs
  b.mean[3] = inf;    // splits the mean line
  b.steps[8] = qnan;   // splits both
  b.hi[10] = -inf;
  const std::vector<Series> series = {{"gappy", "", b}};
  const std::string svg = armxfer::line_chart_svg(series, ChartOptions{.title = "gaps"});
  check_standalone_svg(svg);
  // Band runs: 0-4, 6-7, 9 -> 3 polygons. Mean runs: 0-2, 4-7, 9-10 -> 3 lines.
  CHECK(count(svg, "<polygon class=\"band\"") == 3);
  CHECK(count(svg, "class=\"mean-line\"") == 3);
  // All NaN, no series, a fixed y range that clips the data: still well formed.
  Band all_nan;
  all_nan.steps = {qnan, 1};
  all_nan.mean = all_nan.lo = all_nan.hi = {qnan, qnan};
  check_standalone_svg(armxfer::line_chart_svg(std::vector<Series>{{"x", "", all_nan}}, ChartOptions{}));
  check_standalone_svg(armxfer::line_chart_svg(std::vector<Series>{}, ChartOptions{.title = "empty"}));
  const std::string clipped =
      armxfer::line_chart_svg(std::vector<Series>{{"big", "", ramp(100)}}, ChartOptions{.y_min = 0, .y_max = 1});
  check_standalone_svg(clipped);
  CHECK_THAT(clipped, Contains(">1.0</text>"));
  CHECK(clipped.find(">100</text>") == std::string::npos);
}

TEST_CASE("line_chart_svg: refusals", "[figures]") {
  Band bad = ramp(1.0);
  bad.hi.pop_back();
  const std::vector<Series> series = {{"ok", "", ramp(1.0)}, {"short", "", bad}};
  CHECK_THAT(invalid_argument_of([&] { (void)armxfer::line_chart_svg(series, ChartOptions{}); }),
             Contains("series[1] \"short\""));
  const std::vector<Series> one = {{"ok", "", ramp(1.0)}};
  CHECK_THAT(invalid_argument_of([&] { (void)armxfer::line_chart_svg(one, ChartOptions{.width = 10}); }),
             Contains("width = 10"));
  CHECK_THAT(invalid_argument_of([&] { (void)armxfer::line_chart_svg(one, ChartOptions{.y_min = 1, .y_max = 0}); }),
             Contains("y_min = 1"));
}

TEST_CASE("bar_chart_svg: bars, error bars, values above, names under", "[figures]") {
  const std::vector<Bar> bars = {{"scratch", "", Interval{0.912, 0.88, 0.94, 10}},
                                 {"zero-shot <learned>", "", Interval{0.25, 0.1, 0.4, 10}},
                                 {"oracle", "#abcdef", Interval{0.5, 0.45, 0.55, 10}}};
  const std::string svg =
      armxfer::bar_chart_svg(bars, ChartOptions{.title = "Final success", .x_label = "method", .y_label = "success"});
  check_standalone_svg(svg);
  CHECK(count(svg, "<rect class=\"bar\"") == 3);
  CHECK(count(svg, "<g class=\"error-bar\"") == 3);
  CHECK_THAT(svg, Contains(">0.912</text>"));
  CHECK_THAT(svg, Contains(">0.25</text>"));
  CHECK_THAT(svg, Contains(">zero-shot &lt;learned&gt;</text>"));
  CHECK_THAT(svg, Contains("#abcdef"));
  CHECK(svg.find("rotate(-35") == std::string::npos);  // short names fit
  // A NaN mean draws no bar and says so; a negative mean; long names are rotated.
  const std::vector<Bar> odd = {{"a very long method name that cannot fit under its bar", "", Interval{}},
                                {"another long method name, also too long", "", Interval{-3, -4, -2, 5}},
                                {"third long method name for the rotation", "", Interval{2, 1, 3, 5}}};
  const std::string svg2 = armxfer::bar_chart_svg(odd, ChartOptions{.title = "odd", .width = 400});
  check_standalone_svg(svg2);
  CHECK(count(svg2, "<rect class=\"bar\"") == 2);
  CHECK(count(svg2, "<g class=\"error-bar\"") == 2);
  CHECK_THAT(svg2, Contains(">n/a</text>"));
  CHECK_THAT(svg2, Contains(">-3</text>"));
  CHECK_THAT(svg2, Contains("rotate(-35"));
  CHECK_THAT(svg2, Contains(">a very long me"));  // cut to fit left of the first bar
  CHECK_THAT(svg2, Contains("...</text>"));
  CHECK(svg2.find("under its bar") == std::string::npos);
  // Whole numbers from 1000 are written in full.
  const std::vector<Bar> big = {{"a", "", Interval{1234.4, 1000, 1500, 3}}};
  CHECK_THAT(armxfer::bar_chart_svg(big, ChartOptions{}), Contains(">1234</text>"));
  check_standalone_svg(armxfer::bar_chart_svg(std::vector<Bar>{}, ChartOptions{}));
}

TEST_CASE("heatmap_svg: one cell per entry, NaN cells grey, colour bar with min and max", "[figures]") {
  Eigen::MatrixXd v(3, 4);
  v << 0, 0.1, 0.2, 0.3,  //
      0.4, qnan, 0.6, 0.7,  //
      0.8, 0.9, 1.0, 0.5;
  const std::string svg = armxfer::heatmap_svg(v, -1, 1, -0.75, 0.75,
                                               ChartOptions{.title = "Success over targets", .x_label = "x", .y_label = "y"},
                                               "success <rate>");
  check_standalone_svg(svg);
  CHECK(count(svg, "<rect class=\"cell\"") == 12);
  CHECK(count(svg, "fill=\"#dddddd\"") == 2);  // the NaN cell and the "no data" legend swatch
  CHECK_THAT(svg, Contains(">no data</text>"));
  CHECK_THAT(svg, Contains("class=\"colorbar-min\""));
  CHECK_THAT(svg, Contains(">0</text>"));
  CHECK_THAT(svg, Contains(">1</text>"));
  CHECK_THAT(svg, Contains("success &lt;rate&gt;"));
  // The viridis ends: the 0 cell is dark purple, the 1 cell yellow.
  CHECK_THAT(svg, Contains("#440154"));
  CHECK_THAT(svg, Contains("#fde725"));
  // A fixed colour range, all-NaN input, one cell.
  const std::string fixed = armxfer::heatmap_svg(v, 0, 1, 0, 1, ChartOptions{.value_min = 0, .value_max = 2}, "");
  check_standalone_svg(fixed);
  CHECK_THAT(fixed, Contains(">2</text>"));
  Eigen::MatrixXd all_nan = Eigen::MatrixXd::Constant(2, 2, qnan);
  check_standalone_svg(armxfer::heatmap_svg(all_nan, 0, 1, 0, 1, ChartOptions{}, "v"));
  check_standalone_svg(armxfer::heatmap_svg(Eigen::MatrixXd::Constant(1, 1, 3.0), 0, 1, 0, 1, ChartOptions{}, "v"));
  CHECK_THAT(invalid_argument_of([] { (void)armxfer::heatmap_svg(Eigen::MatrixXd(0, 3), 0, 1, 0, 1, ChartOptions{}, ""); }),
             Contains("at least one row"));
  CHECK_THAT(invalid_argument_of([&] { (void)armxfer::heatmap_svg(v, 1, 1, 0, 1, ChartOptions{}, ""); }),
             Contains("x_max = 1"));
  CHECK_THAT(invalid_argument_of([&] { (void)armxfer::heatmap_svg(v, 0, 1, 0, qnan, ChartOptions{}, ""); }),
             Contains("y_max"));
}

TEST_CASE("xml_escape: the five special characters and forbidden control characters", "[figures]") {
  CHECK(armxfer::xml_escape("a<b>&\"c'") == "a&lt;b&gt;&amp;&quot;c&#39;");
  CHECK(armxfer::xml_escape(std::string("x\x01y\tz", 5)) == "x y\tz");
  CHECK(armxfer::xml_escape("plain") == "plain");
}
