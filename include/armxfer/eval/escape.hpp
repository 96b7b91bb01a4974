#pragma once
/// @file
/// @brief Escaping of text for XML, SVG and HTML output.
#include <string>
#include <string_view>

namespace armxfer {

/// Text with the XML special characters `& < > " '` replaced by entities, and control
/// characters that XML 1.0 forbids replaced by spaces. Safe in element content and in quoted
/// attribute values, in XML, SVG and HTML.
[[nodiscard]] inline std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: {
        const auto u = static_cast<unsigned char>(ch);
        out += (u < 0x20 && u != '\t' && u != '\n' && u != '\r') ? ' ' : ch;
      }
    }
  }
  return out;
}

}  // namespace armxfer
