// Tests for armxfer/eval/report.hpp: write_report's three outputs (figure files, REPORT.md, the
// self-contained report.html), escaping, refusals, format_interval; and the fixture report that
// the chromium check (tests/eval/tests.cmake) renders.
#include <armxfer/eval/figures.hpp>
#include <armxfer/eval/report.hpp>
#include <armxfer/io/binary.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "../io/temp_dir.hpp"
#include "eval_test_support.hpp"

using armxfer::Interval;
using armxfer::ReportDoc;
using armxfer::ReportFigure;
using armxfer::ReportSection;
using armxfer::Table;
using Catch::Matchers::Contains;
using eval_test::count;
using eval_test::invalid_argument_of;

namespace {

armxfer::Band band(double top) {
  armxfer::Band b;
  for (int i = 0; i <= 20; ++i) {
    const double x = i / 20.0;
    b.steps.push_back(50000.0 * i);
    b.mean.push_back(top * (1 - std::exp(-4 * x)));
    b.lo.push_back(top * (1 - std::exp(-4 * x)) - 0.08 * top);
    b.hi.push_back(top * (1 - std::exp(-4 * x)) + 0.05 * top);
  }
  return b;
}

// A report with every kind of content: three charts, tables, and text that needs escaping.
ReportDoc sample_report() {
  using armxfer::ChartOptions;
  const std::vector<armxfer::Series> series = {{"scratch", "", band(0.9)}, {"transfer <learned>", "", band(1.0)}};
  const std::vector<armxfer::Bar> bars = {{"scratch", "", Interval{0.912, 0.88, 0.94, 10}},
                                          {"zero-shot", "", Interval{0.41, 0.30, 0.52, 10}},
                                          {"oracle", "", Interval{0.95, 0.93, 0.97, 10}}};
  Eigen::MatrixXd heat(12, 12);
  for (int r = 0; r < 12; ++r) {
    for (int c = 0; c < 12; ++c) {
      const double x = -1 + (c + 0.5) / 6, y = 1 - (r + 0.5) / 6, rad = std::hypot(x, y);
      heat(r, c) = rad > 0.95 ? std::numeric_limits<double>::quiet_NaN() : rad;
    }
  }
  ReportDoc doc;
  doc.title = "armxfer study <test> & report";
  doc.intro = {"Synthetic data: <b>not</b> a real run & nothing else."};
  ReportSection curves;
  curves.heading = "Learning curves";
  curves.paragraphs = {"Push, 3-DoF target arm.", "Second paragraph."};
  curves.figures = {
      ReportFigure{"Push learning curves", "curves_push.svg",
                   armxfer::line_chart_svg(series, ChartOptions{.title = "Push", .x_label = "steps", .y_label = "success"}),
                   "Mean over seeds with 95% bootstrap CI."},
      ReportFigure{"Final success", "final_success.svg",
                   armxfer::bar_chart_svg(bars, ChartOptions{.title = "Final success", .y_label = "success"}), ""}};
  Table metrics;
  metrics.title = "Transfer metrics";
  metrics.header = {"method", "success", "jumpstart"};
  metrics.rows = {{"scratch", armxfer::format_interval(bars[0].value), "0"},
                  {"zero-shot | naive", armxfer::format_interval(bars[1].value), "0.41"}};
  metrics.note = "10 seeds; 95% percentile bootstrap.";
  curves.tables = {metrics};
  ReportSection space;
  space.heading = "Workspace";
  space.figures = {ReportFigure{"Success over the workspace", "workspace.svg",
                                armxfer::heatmap_svg(heat, -1, 1, -1, 1, ChartOptions{.title = "Workspace"}, "distance"),
                                "Grey: outside the workspace."}};
  doc.sections = {curves, space};
  return doc;
}

std::string read(const std::filesystem::path& p) { return armxfer::read_text_file(p); }

// The svg as it is inlined (trailing whitespace dropped).
std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

TEST_CASE("format_interval: mean [lo, hi] with fixed decimals", "[report]") {
  CHECK(armxfer::format_interval(Interval{0.912, 0.88, 0.94, 10}) == "0.912 [0.880, 0.940]");
  CHECK(armxfer::format_interval(Interval{12.3456, 10, 15.5, 3}, 1) == "12.3 [10.0, 15.5]");
  CHECK(armxfer::format_interval(Interval{-0.0001, -0.2, 0.1, 3}, 2) == "0.00 [-0.20, 0.10]");
  CHECK(armxfer::format_interval(Interval{1, std::nan(""), 2, 1}) == "1.000");
  CHECK(armxfer::format_interval(Interval{}) == "n/a");
  CHECK_THAT(invalid_argument_of([] { (void)armxfer::format_interval(Interval{}, -1); }), Contains("precision = -1"));
}

TEST_CASE("write_report: figure files, REPORT.md and a self-contained report.html", "[report]") {
  const io_test::TempDir dir;
  const ReportDoc doc = sample_report();
  const auto out = dir.path() / "study";  // created by write_report
  armxfer::write_report(doc, out);
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(out)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  CHECK(names == std::vector<std::string>{"REPORT.md", "curves_push.svg", "final_success.svg", "report.html",
                                          "workspace.svg"});  // no temporary files left behind

  const std::string html = read(out / "report.html");
  const std::string md = read(out / "REPORT.md");
  int figures = 0;
  for (const auto& s : doc.sections) {
    for (const auto& f : s.figures) {
      ++figures;
      CHECK(read(out / f.file) == f.svg);
      CHECK(html.find(trimmed(f.svg)) != std::string::npos);  // inlined whole
      CHECK_THAT(md, Contains("![" + f.title + "](" + f.file + ")"));
    }
  }
  // HTML: every figure in its wrapper, every table cell, all text escaped, nothing external.
  CHECK(count(html, "<figure class=\"armxfer-figure\"") == static_cast<std::size_t>(figures));
  CHECK(count(html, "<svg") == static_cast<std::size_t>(figures));
  CHECK_THAT(html, Contains("data-figures-total=\"3\""));
  CHECK_THAT(html, Contains("<td>0.912 [0.880, 0.940]</td>"));
  CHECK_THAT(html, Contains("<td>zero-shot | naive</td>"));
  CHECK_THAT(html, Contains("<th>jumpstart</th>"));
  CHECK_THAT(html, Contains("<title>armxfer study &lt;test&gt; &amp; report</title>"));
  CHECK_THAT(html, Contains("<p>Synthetic data: &lt;b&gt;not&lt;/b&gt; a real run &amp; nothing else.</p>"));
  CHECK_THAT(html, Contains("<style>"));
  CHECK_THAT(html, Contains("document.title = 'armxfer report: '"));
  CHECK_THAT(html, Contains("data-figures-rendered"));
  CHECK(html.find("<b>not</b>") == std::string::npos);
  CHECK(html.find("src=\"http") == std::string::npos);
  CHECK(html.find("href=\"http") == std::string::npos);
  CHECK(html.find("<link") == std::string::npos);
  CHECK(html.find("<img") == std::string::npos);
  CHECK(html.find("@import") == std::string::npos);
  CHECK(eval_test::tag_balance_error(html).empty());
  // Markdown: headings, paragraphs, pipe tables with '|' escaped, captions.
  CHECK(md.rfind("# armxfer study <test> & report\n", 0) == 0);
  CHECK_THAT(md, Contains("## Learning curves\n"));
  CHECK_THAT(md, Contains("## Workspace\n"));
  CHECK_THAT(md, Contains("| method | success | jumpstart |\n| --- | --- | --- |\n"));
  CHECK_THAT(md, Contains("| scratch | 0.912 [0.880, 0.940] | 0 |\n"));
  CHECK_THAT(md, Contains("| zero-shot \\| naive | 0.410 [0.300, 0.520] | 0.41 |\n"));
  CHECK_THAT(md, Contains("*10 seeds; 95% percentile bootstrap.*"));
  CHECK_THAT(md, Contains("Grey: outside the workspace."));

  // Writing again replaces the files (atomically) and still leaves no temporaries.
  ReportDoc changed = doc;
  changed.title = "second";
  armxfer::write_report(changed, out);
  CHECK(read(out / "REPORT.md").rfind("# second\n", 0) == 0);
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(out)) ++entries;
  CHECK(entries == 5);
}

TEST_CASE("write_report: an XML declaration before <svg> is dropped when inlining", "[report]") {
  const io_test::TempDir dir;
  ReportDoc doc;
  doc.title = "t";
  ReportSection s;
  s.heading = "h";
  s.figures = {ReportFigure{"f", "f.svg", "<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" height=\"10\"><rect width=\"5\" height=\"5\"/></svg>\n", ""}};
  doc.sections = {s};
  armxfer::write_report(doc, dir.path());
  const std::string html = read(dir / "report.html");
  CHECK(html.find("<?xml") == std::string::npos);
  CHECK_THAT(html, Contains("<rect width=\"5\" height=\"5\"/></svg>\n<figcaption>"));
  CHECK(read(dir / "f.svg").rfind("<?xml", 0) == 0);  // the file keeps it
}

TEST_CASE("write_report: refusals name the table or figure", "[report]") {
  const io_test::TempDir dir;
  const std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\"></svg>";
  auto with_figure = [&](ReportFigure f) {
    ReportDoc doc;
    ReportSection s;
    s.heading = "sec";
    s.figures = {f};
    doc.sections = {s};
    return doc;
  };
  for (const char* bad : {"../x.svg", "sub/x.svg", ".hidden.svg", "x.png", "", "a b.svg", ".svg"}) {
    INFO(bad);
    CHECK_THAT(invalid_argument_of([&] { armxfer::write_report(with_figure({"fig", bad, svg, ""}), dir.path()); }),
               Contains("file = \"" + std::string(bad) + "\""));
  }
  CHECK_THAT(invalid_argument_of([&] { armxfer::write_report(with_figure({"fig", "x.svg", "not svg", ""}), dir.path()); }),
             Contains("no <svg"));
  ReportDoc dup = with_figure({"one", "x.svg", svg, ""});
  dup.sections[0].figures.push_back({"two", "x.svg", svg, ""});
  CHECK_THAT(invalid_argument_of([&] { armxfer::write_report(dup, dir.path()); }), Contains("used by another figure"));
  ReportDoc table_doc;
  ReportSection s;
  s.heading = "sec";
  s.tables = {Table{"Metrics", {"a", "b"}, {{"1", "2"}, {"3"}}, ""}};
  table_doc.sections = {s};
  CHECK_THAT(invalid_argument_of([&] { armxfer::write_report(table_doc, dir.path()); }),
             Contains("table \"Metrics\": row 1 has 1 cells, the header has 2"));
  table_doc.sections[0].tables = {Table{"No header", {}, {{"1"}}, ""}};
  CHECK_THAT(invalid_argument_of([&] { armxfer::write_report(table_doc, dir.path()); }), Contains("no header"));
  CHECK(dir.entries().empty());  // nothing written on a refusal
}

// Not run by default (hidden tag): CTest's eval/write_fixture_report runs `test_eval "[fixture]"`
// to write the report that eval/report_html_chromium renders in a headless browser.
TEST_CASE("write the fixture report for the chromium check", "[.][fixture]") {
  const std::filesystem::path out = std::filesystem::path(ARMXFER_BINARY_DIR) / "eval_report_fixture";
  armxfer::write_report(sample_report(), out);
  CHECK(std::filesystem::exists(out / "report.html"));
}
