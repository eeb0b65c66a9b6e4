#pragma once
/// Text helpers shared by the writers of markup (KML, SVG, HTML).
#include <string>
#include <string_view>

namespace flyloc {

/// `text` with &, <, >, ' and " escaped for XML (and HTML) text and attribute values. The
/// apostrophe becomes &#39;, which XML and every HTML version read.
[[nodiscard]] inline std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '\'': out += "&#39;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace flyloc
