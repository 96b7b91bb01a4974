// Helpers shared by the eval tests: error-message capture, substring counts, a tag-balance check
// for the SVG and HTML the eval layer writes.
#pragma once
#include "../error_message.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace eval_test {

using armxfer_test::invalid_argument_of;

// Number of non-overlapping occurrences of `needle` in `hay`.
inline std::size_t count(std::string_view hay, std::string_view needle) {
  std::size_t n = 0;
  for (std::size_t at = hay.find(needle); at != std::string_view::npos; at = hay.find(needle, at + needle.size())) ++n;
  return n;
}

inline std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

// Empty when every start tag in `doc` has its matching end tag, properly nested (self-closing
// tags, `<?...?>`, `<!...>`, and HTML void elements are skipped); otherwise what went wrong.
// Text inside <script> and <style> is skipped.
inline std::string tag_balance_error(std::string_view doc) {
  static const std::vector<std::string> void_elements = {"meta", "br", "hr", "img", "input", "link"};
  std::vector<std::string> stack;
  std::size_t i = 0;
  while ((i = doc.find('<', i)) != std::string_view::npos) {
    if (doc.substr(i, 2) == "<?" || doc.substr(i, 2) == "<!") {
      const std::size_t e = doc.find('>', i);
      if (e == std::string_view::npos) return "unterminated <? or <!";
      i = e + 1;
      continue;
    }
    const std::size_t e = doc.find('>', i);
    if (e == std::string_view::npos) return "unterminated tag at " + std::to_string(i);
    const std::string_view tag = doc.substr(i + 1, e - i - 1);
    i = e + 1;
    if (tag.empty()) return "empty tag";
    if (tag.front() == '/') {
      const std::string name(tag.substr(1));
      if (stack.empty()) return "</" + name + "> without a start tag";
      if (stack.back() != name) return "</" + name + "> closes <" + stack.back() + ">";
      stack.pop_back();
      continue;
    }
    if (tag.back() == '/') continue;
    const std::size_t name_end = tag.find_first_of(" \t\n\r");
    const std::string name(tag.substr(0, name_end));
    if (std::find(void_elements.begin(), void_elements.end(), name) != void_elements.end()) continue;
    stack.push_back(name);
    if (name == "script" || name == "style") {
      const std::size_t close = doc.find("</" + name + ">", i);
      if (close == std::string_view::npos) return "<" + name + "> not closed";
      i = close;
    }
  }
  if (!stack.empty()) return "<" + stack.back() + "> not closed";
  return {};
}

// Checks the common contract of a standalone chart: one <svg> with xmlns, viewBox, width,
// height and a <title>, balanced tags, and no NaN or infinity anywhere.
inline void check_standalone_svg(const std::string& svg) {
  INFO(svg.substr(0, 400));
  CHECK(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0) == 0);
  CHECK(count(svg, "<svg") == 1);
  CHECK(count(svg, "</svg>") == 1);
  CHECK(svg.find("viewBox=\"0 0 ") != std::string::npos);
  CHECK(svg.find(" width=\"") != std::string::npos);
  CHECK(svg.find(" height=\"") != std::string::npos);
  CHECK(count(svg, "<title>") == 1);
  CHECK(tag_balance_error(svg).empty());
  const std::string l = lower(svg);
  CHECK(l.find("nan") == std::string::npos);
  CHECK(l.find("inf") == std::string::npos);
}

}  // namespace eval_test
