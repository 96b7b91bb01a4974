#pragma once
/// @file
/// @brief The study report: a document of sections with paragraphs, tables and SVG figures,
/// written as Markdown (`REPORT.md`, figures as files next to it) and as one self-contained HTML
/// page (`report.html`, every figure inlined, inline CSS, no external resources).
///
/// The HTML page carries a small inline script that, once the page is laid out, counts the
/// figures whose inlined `<svg>` has a non-empty bounding box and writes the count to
/// `document.title` (`"armxfer report: N/M figures rendered"`) and to the `data-figures-rendered`
/// attribute of `<body>` (`data-figures-total` holds M), so a headless browser can check that
/// every figure rendered.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "armxfer/core/error.hpp"
#include "armxfer/eval/escape.hpp"
#include "armxfer/eval/statistics.hpp"
#include "armxfer/io/binary.hpp"

namespace armxfer {

/// A table of already formatted cells (e.g. with `format_interval`).
struct Table {
  std::string title{};                          ///< Caption above the table (may be empty).
  std::vector<std::string> header{};            ///< Column names; required when there are rows.
  std::vector<std::vector<std::string>> rows{}; ///< Cells, each row as long as `header`.
  std::string note{};                           ///< Text under the table (may be empty).
};

/// A figure: an SVG document saved as `file` next to the report and inlined in the HTML.
struct ReportFigure {
  std::string title{};    ///< Figure title (alt text in Markdown, bold in the HTML caption).
  std::string file{};     ///< File name next to the report, e.g. `curves_push.svg`: letters,
                        ///< digits, `.`, `_`, `-` only, not starting with `.`, ending in `.svg`.
  std::string svg{};      ///< The SVG document (must contain an `<svg` element).
  std::string caption{};  ///< Text under the figure (may be empty).
};

/// One section: its paragraphs, then its tables, then its figures.
struct ReportSection {
  std::string heading{};                  ///< Section heading.
  std::vector<std::string> paragraphs{};  ///< Paragraphs of plain text.
  std::vector<Table> tables{};            ///< Tables, in order.
  std::vector<ReportFigure> figures{};    ///< Figures, in order.
};

/// The whole report.
struct ReportDoc {
  std::string title{};                   ///< Document title.
  std::vector<std::string> intro{};      ///< Paragraphs before the first section.
  std::vector<ReportSection> sections{}; ///< The sections, in order.
};

/// `"mean [lo, hi]"` with `precision` decimals, e.g. `"0.912 [0.880, 0.940]"`; only the mean when
/// an end is not finite; `"n/a"` when the mean is not finite.
///
/// @param iv        the interval
/// @param precision decimals, in [0, 17]
/// @throws std::invalid_argument for a precision outside [0, 17].
[[nodiscard]] inline std::string format_interval(const Interval& iv, int precision = 3) {
  require(precision >= 0 && precision <= 17, "format_interval: precision", precision, "must be in [0, 17]");
  auto fixed = [&](double v) {
    if (v == 0) v = 0;  // no "-0.000"
    char buf[64];
    const int n = std::snprintf(buf, sizeof buf, "%.*f", precision, v);
    std::string s(buf, static_cast<std::size_t>(std::max(n, 0)));
    if (s.find_first_not_of("-0.") == std::string::npos && s.front() == '-') s.erase(0, 1);  // "-0.000"
    return s;
  };
  if (!std::isfinite(iv.mean)) return "n/a";
  if (!std::isfinite(iv.lo) || !std::isfinite(iv.hi)) return fixed(iv.mean);
  return fixed(iv.mean) + " [" + fixed(iv.lo) + ", " + fixed(iv.hi) + "]";
}

namespace detail {

/// A Markdown table cell: `|` escaped, line breaks as spaces.
inline std::string md_cell(std::string_view text) {
  std::string out{};
  for (const char ch : text) {
    if (ch == '|') out += "\\|";
    else if (ch == '\n' || ch == '\r') out += ' ';
    else out += ch;
  }
  return out;
}

/// Text for Markdown link text / alt text: brackets and backslashes escaped, one line.
inline std::string md_alt(std::string_view text) {
  std::string out{};
  for (const char ch : text) {
    if (ch == '[' || ch == ']' || ch == '\\') out += '\\';
    out += (ch == '\n' || ch == '\r') ? ' ' : ch;
  }
  return out;
}

/// Throws unless `t` is well formed: a header when there are rows, every row as long as it.
inline void check_table(const Table& t, std::string_view where) {
  if (!t.rows.empty() && t.header.empty()) {
    throw std::invalid_argument(concat("write_report: ", where, " table \"", t.title, "\" has rows but no header"));
  }
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (t.rows[r].size() != t.header.size()) {
      throw std::invalid_argument(concat("write_report: ", where, " table \"", t.title, "\": row ", r, " has ",
                                         t.rows[r].size(), " cells, the header has ", t.header.size()));
    }
  }
}

/// Throws unless `f` has a usable file name and an SVG document.
inline void check_figure(const ReportFigure& f, std::string_view where) {
  const std::string_view name = f.file;
  bool ok = name.size() > 4 && name.front() != '.' && name.substr(name.size() - 4) == ".svg";
  for (const char ch : name) {
    const bool allowed = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
                         ch == '.' || ch == '_' || ch == '-';
    ok = ok && allowed;
  }
  if (!ok) {
    throw std::invalid_argument(concat("write_report: ", where, " figure \"", f.title, "\": file = \"", f.file,
                                       "\": must be a plain file name of letters, digits, '.', '_', '-' ending in "
                                       "\".svg\" (not starting with '.')"));
  }
  if (f.svg.find("<svg") == std::string::npos) {
    throw std::invalid_argument(concat("write_report: ", where, " figure \"", f.title, "\" (", f.file,
                                       "): svg has no <svg element"));
  }
}

/// The SVG document from its `<svg` element on (drops an XML declaration or doctype), for inlining.
inline std::string_view inline_svg(std::string_view svg) {
  svg.remove_prefix(svg.find("<svg"));
  while (!svg.empty() && (svg.back() == '\n' || svg.back() == ' ' || svg.back() == '\r' || svg.back() == '\t')) {
    svg.remove_suffix(1);
  }
  return svg;
}

/// The report as Markdown.
inline std::string report_markdown(const ReportDoc& doc) {
  // Built with append (GCC 12 warns falsely, -Wrestrict, on "literal" + std::string).
  std::string md;
  md.append("# ").append(doc.title).append("\n\n");
  for (const auto& p : doc.intro) md.append(p).append("\n\n");
  for (const auto& s : doc.sections) {
    md.append("## ").append(s.heading).append("\n\n");
    for (const auto& p : s.paragraphs) md.append(p).append("\n\n");
    for (const auto& t : s.tables) {
      if (!t.title.empty()) md.append("**").append(md_cell(t.title)).append("**\n\n");
      if (!t.header.empty()) {
        md.append("|");
        for (const auto& h : t.header) md.append(" ").append(md_cell(h)).append(" |");
        md.append("\n|");
        for (std::size_t c = 0; c < t.header.size(); ++c) md.append(" --- |");
        md.append("\n");
        for (const auto& row : t.rows) {
          md.append("|");
          for (const auto& cell : row) md.append(" ").append(md_cell(cell)).append(" |");
          md.append("\n");
        }
        md.append("\n");
      }
      if (!t.note.empty()) md.append("*").append(md_cell(t.note)).append("*\n\n");
    }
    for (const auto& f : s.figures) {
      md.append("![").append(md_alt(f.title)).append("](").append(f.file).append(")\n\n");
      if (!f.caption.empty()) md.append("*").append(md_alt(f.title)).append(".* ").append(f.caption).append("\n\n");
    }
  }
  return md;
}

/// The inline script of the HTML page (see the file description).
inline constexpr std::string_view report_script = R"JS(
(function () {
  function count() {
    var figures = document.querySelectorAll('figure.armxfer-figure');
    var rendered = 0;
    for (var i = 0; i < figures.length; ++i) {
      var svg = figures[i].querySelector('svg');
      if (!svg || typeof svg.getBBox !== 'function') continue;
      try {
        var box = svg.getBBox();
        if (box.width > 0 && box.height > 0) ++rendered;
      } catch (e) {}
    }
    document.title = 'armxfer report: ' + rendered + '/' + figures.length + ' figures rendered';
    document.body.setAttribute('data-figures-rendered', String(rendered));
    document.body.setAttribute('data-figures-total', String(figures.length));
  }
  count();
  window.addEventListener('load', count);
})();
)JS";

/// The inline style sheet of the HTML page.
inline constexpr std::string_view report_css = R"CSS(
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; color: #222; background: #fff;
       max-width: 1100px; margin: 0 auto; padding: 24px; line-height: 1.5; }
h1 { font-size: 1.8em; border-bottom: 2px solid #0072B2; padding-bottom: 4px; }
h2 { font-size: 1.35em; margin-top: 2em; border-bottom: 1px solid #ddd; padding-bottom: 2px; }
nav.toc ol { padding-left: 1.5em; }
table.armxfer-table { border-collapse: collapse; margin: 1em 0; font-size: 0.92em; }
table.armxfer-table caption { text-align: left; font-weight: bold; padding-bottom: 4px; }
table.armxfer-table th, table.armxfer-table td { border: 1px solid #ccc; padding: 4px 10px; text-align: left; }
table.armxfer-table th { background: #f2f2f2; }
table.armxfer-table tbody tr:nth-child(even) { background: #fafafa; }
p.note { font-size: 0.88em; color: #555; margin-top: -0.5em; }
figure.armxfer-figure { margin: 1.5em 0; }
figure.armxfer-figure svg { max-width: 100%; height: auto; display: block; border: 1px solid #eee; }
figure.armxfer-figure figcaption { font-size: 0.92em; color: #333; margin-top: 6px; }
)CSS";

/// The report as one self-contained HTML page.
inline std::string report_html(const ReportDoc& doc) {
  std::size_t figures = 0;
  for (const auto& s : doc.sections) figures += s.figures.size();
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
                  "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>";
  h += xml_escape(doc.title);
  h += "</title>\n<style>";
  h += report_css;
  h += "</style>\n</head>\n<body data-figures-total=\"" + std::to_string(figures) + "\">\n<h1>";
  h += xml_escape(doc.title);
  h += "</h1>\n";
  for (const auto& p : doc.intro) h += "<p>" + xml_escape(p) + "</p>\n";
  if (doc.sections.size() > 1) {
    h += "<nav class=\"toc\"><ol>\n";
    for (std::size_t i = 0; i < doc.sections.size(); ++i) {
      h += "<li><a href=\"#section-" + std::to_string(i + 1) + "\">" + xml_escape(doc.sections[i].heading) +
           "</a></li>\n";
    }
    h += "</ol></nav>\n";
  }
  for (std::size_t i = 0; i < doc.sections.size(); ++i) {
    const ReportSection& s = doc.sections[i];
    h += "<section id=\"section-" + std::to_string(i + 1) + "\">\n<h2>" + xml_escape(s.heading) + "</h2>\n";
    for (const auto& p : s.paragraphs) h += "<p>" + xml_escape(p) + "</p>\n";
    for (const auto& t : s.tables) {
      h += "<table class=\"armxfer-table\">\n";
      if (!t.title.empty()) h += "<caption>" + xml_escape(t.title) + "</caption>\n";
      if (!t.header.empty()) {
        h += "<thead><tr>";
        for (const auto& c : t.header) h += "<th>" + xml_escape(c) + "</th>";
        h += "</tr></thead>\n";
      }
      h += "<tbody>\n";
      for (const auto& row : t.rows) {
        h += "<tr>";
        for (const auto& c : row) h += "<td>" + xml_escape(c) + "</td>";
        h += "</tr>\n";
      }
      h += "</tbody>\n</table>\n";
      if (!t.note.empty()) h += "<p class=\"note\">" + xml_escape(t.note) + "</p>\n";
    }
    for (const auto& f : s.figures) {
      h += "<figure class=\"armxfer-figure\" data-file=\"" + xml_escape(f.file) + "\">\n";
      h += inline_svg(f.svg);
      h += "\n<figcaption><strong>" + xml_escape(f.title) + ".</strong>";
      if (!f.caption.empty()) h += " " + xml_escape(f.caption);
      h += "</figcaption>\n</figure>\n";
    }
    h += "</section>\n";
  }
  h += "<script>";
  h += report_script;
  h += "</script>\n</body>\n</html>\n";
  return h;
}

}  // namespace detail

/// Writes the report into directory `dir` (created if missing): every figure's `svg` as
/// `dir/file`, then `dir/REPORT.md` (Markdown: `#`/`##` headings, paragraphs as given, pipe
/// tables, figures as `![title](file)` with the caption under them), then `dir/report.html` (one
/// self-contained page: inline CSS, every SVG inlined in a `<figure class="armxfer-figure">`,
/// every table, all text HTML-escaped, no external resources, and the figure-counting script
/// described in this file's description). Each file is written atomically (`write_file_atomic`).
///
/// @param doc the report
/// @param dir the output directory
/// @throws std::invalid_argument for a malformed table (row length, rows without header), a bad
///         figure file name (see `ReportFigure::file`), two figures with the same file, a figure
///         without `<svg`; `IoError` when the directory or a file cannot be written.
inline void write_report(const ReportDoc& doc, const std::filesystem::path& dir) {
  std::set<std::string> files;
  for (std::size_t i = 0; i < doc.sections.size(); ++i) {
    const std::string where = concat("section ", i, " (\"", doc.sections[i].heading, "\")");
    for (const auto& t : doc.sections[i].tables) detail::check_table(t, where);
    for (const auto& f : doc.sections[i].figures) {
      detail::check_figure(f, where);
      if (!files.insert(f.file).second) {
        throw std::invalid_argument(concat("write_report: ", where, " figure \"", f.title, "\": file = \"", f.file,
                                           "\" is used by another figure"));
      }
    }
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(concat("write_report: cannot create directory ", dir, ": ", ec.message()));
  for (const auto& s : doc.sections) {
    for (const auto& f : s.figures) write_file_atomic(dir / f.file, std::string_view(f.svg));
  }
  write_file_atomic(dir / "REPORT.md", std::string_view(detail::report_markdown(doc)));
  write_file_atomic(dir / "report.html", std::string_view(detail::report_html(doc)));
}

}  // namespace armxfer
