// Names from a scene or a path in report.md: as text that Markdown shows literally, never as markup or
// raw HTML (a name `<script>` or `*x*` reads as those characters).
#pragma once

#include <cctype>
#include <string>
#include <string_view>

namespace clunk::cli {

/// `text` for a Markdown paragraph, heading or table cell: the characters that start markup or HTML
/// (\ ` * _ [ ] < > | ~, and & before a letter, digit or #) are backslash-escaped, a line break or tab is
/// a space, and any other control character is shown as '?'.
inline std::string md_escape(std::string_view text) {
  std::string s;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const auto u = static_cast<unsigned char>(c);
    const bool entity = c == '&' && i + 1 < text.size() && (std::isalnum(static_cast<unsigned char>(text[i + 1])) || text[i + 1] == '#');
    if (c == '\n' || c == '\r' || c == '\t') s += ' ';
    else if (u < 0x20 || u == 0x7f) s += '?';
    else if (std::string_view("\\`*_[]<>|~").find(c) != std::string_view::npos || entity) s += '\\', s += c;
    else s += c;
  }
  return s;
}

/// `text` for the inside of a `code span` in a table cell: a backquote (which would end the span) becomes
/// ', a bar (which would end the cell) \|, a control character ' '.
inline std::string md_code(std::string_view text) {
  std::string s;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '|') s += "\\|";
    else if (c == '`') s += '\'';
    else if (u < 0x20 || u == 0x7f) s += ' ';
    else s += c;
  }
  return s;
}

}  // namespace clunk::cli
