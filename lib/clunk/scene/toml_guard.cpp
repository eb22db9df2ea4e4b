#include "clunk/scene/toml_guard.hpp"

#include <algorithm>
#include <cstdio>

#include "clunk/errors.hpp"

namespace clunk {
namespace {

// ---- Pre-parse checks for five bugs of toml++ 3.3.0 (Debian 12) --------------------------------------------
//
// 1. (toml++ issue 295, fixed upstream by PR 305) is_non_ascii_horizontal_whitespace() reaches
//    TOML_UNREACHABLE (__builtin_unreachable: undefined behaviour) for the *valid* code points U+00A1-U+0499,
//    U+2C5E-U+3057 (except U+3000) and U+FBA6-U+FEFE, e.g. the file "Л" (D0 9B, U+041B). The parser asks
//    "is this whitespace?" of every character outside strings and comments (leading whitespace, value
//    terminators, the characters of a number or date up to the next terminator), and inside a multi-line
//    basic string of the first character after a backslash and any whitespace and line breaks. It never asks
//    inside comments, literal strings or the rest of basic strings (quoted keys included).
// 2. (toml++ PR 301) parse_table_header() calls parse_key() without its precondition: when the first
//    character after a header's '[' or '[[' (and spaces/tabs) is neither ']' nor a key start
//    (A-Za-z0-9_- or a quote), e.g. "[\n", "[=", "[[[a]]]", TOML_ASSERT_ASSUME fails: assert() aborts
//    without NDEBUG, and clang's -DNDEBUG build turns it into __builtin_assume (undefined behaviour).
// 3. parse_date_time() calls parse_time() after a date's 'T' or 't' without its precondition, a digit:
//    "1979-05-27Te07:32:00Z" fails TOML_ASSERT_ASSUME(is_decimal_digit(*cp)) (a date's ' ' is looked past
//    only when a digit follows it).
// 4. parse_array() calls parse_value() on a '}' where an array expects a value (after '[' or a comma):
//    "[}1]" fails TOML_ASSERT_ASSUME(!is_value_terminator(*cp)) (commas and ']' it handles itself).
// 5. parse_value() looks past a space after a 10-character value shaped like a date (YYYY-MM-DD, its '_'
//    left out) when a digit follows, and scans on after that one digit without checking for the end of the
//    value: "J = 9207-05-J= 1,": TOML_ASSERT_ASSUME(!is_value_terminator(*cp)) fails on the ','.
// 3 to 5 were found by fuzz/ once toml++ was compiled into scene.cpp with its assertions live.
//
// So before toml++ sees the text: it must be valid UTF-8; non-ASCII is allowed only inside strings and
// comments (TOML 1.0 allows it nowhere else), and not as the first character after a backslash (and
// whitespace) in a multi-line basic string; every table header has a key start or ']' after its brackets;
// a value that starts as a date and goes on with 'T' or 't' has a digit next; a date-shaped value is not
// followed by a space, one digit and the end of a value; and no '}' stands where an array expects a value.
// The scan below follows toml++'s own tokenisation closely enough that, up to the point where toml++
// reports its first error, it sees the same strings, comments and bare values.

class TextCheck {
 public:
  TextCheck(std::string_view s, const std::string& source) : s_(s), source_(source) {}

  void run() {
    utf8();
    std::size_t i = s_.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;  // toml++ skips a leading byte-order mark
    bool key = true;     // reading a key: line start, a table header, an inline table's key
    bool header = false;
    bool fresh = true;   // nothing but blanks yet on this top-level line: '[' opens a table header
    bool run = false;    // inside a bare value (number, date, boolean): everything up to a terminator
    std::string nest;    // open arrays '[' and inline tables '{'
    bool array_value = false;  // an array expects a value here: right after its '[' or a comma in it
    while (i < s_.size()) {
      const char c = s_[i];
      if (run) {
        if (!terminator(c)) {
          if (static_cast<unsigned char>(c) >= 0x80) outside(i);
          ++i;
          continue;
        }
        run = false;
      }
      switch (c) {
        case '\n':
          if (nest.empty()) key = fresh = true, header = false;
          break;
        case ' ': case '\t': case '\r':
          break;
        case '#':
          i = std::min(s_.find('\n', i), s_.size());
          continue;
        case '"': case '\'':
          i = string(i);
          fresh = array_value = false;
          continue;
        case '[':
          if (fresh && nest.empty()) table_header(i), header = key = true;
          else if (!key) nest += '[', array_value = true;
          fresh = false;
          break;
        case '{':
          if (!key) nest += '{', key = true;
          fresh = array_value = false;
          break;
        case ']':
          if (header) header = key = false;
          else if (!nest.empty() && nest.back() == '[') nest.pop_back();
          array_value = false;
          break;
        case '}':
          if (array_value && !nest.empty() && nest.back() == '[')
            fail(i, "an array needs a value or ']' here, saw '}'");
          if (!nest.empty() && nest.back() == '{') nest.pop_back(), key = false;
          break;
        case ',':
          if (!nest.empty() && nest.back() == '{') key = true;
          array_value = !nest.empty() && nest.back() == '[';
          break;
        default:  // '=' and '.' separate keys; in a value they start one, like any other character
          if (static_cast<unsigned char>(c) >= 0x80) outside(i);
          if (c == '=' && key && !header) key = false;
          else run = !key;
          if (run) date_time_separator(i), date_space_digit(i);
          fresh = array_value = false;
      }
      ++i;
    }
  }

 private:
  static bool terminator(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ']' || c == '}' || c == ',' || c == '#';
  }

  [[noreturn]] void fail(std::size_t at, const std::string& reason) const {
    const auto line = 1 + std::count(s_.begin(), s_.begin() + static_cast<std::ptrdiff_t>(at), '\n');
    throw InputError(source_, "line " + std::to_string(line) + " (byte offset " + std::to_string(at) + ")", reason);
  }
  static std::string hex(unsigned v, int digits) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%0*X", digits, v);
    return buf;
  }
  // The code point at a non-ASCII byte (the text is valid UTF-8 by then).
  std::string code_point(std::size_t i) const {
    const auto b = [&](std::size_t k) { return static_cast<unsigned>(static_cast<unsigned char>(s_[i + k])); };
    const unsigned n = b(0) >= 0xF0 ? 4 : b(0) >= 0xE0 ? 3 : 2;
    unsigned cp = b(0) & (0x7Fu >> n);
    for (unsigned k = 1; k < n; ++k) cp = (cp << 6) | (b(k) & 0x3F);
    return "U+" + hex(cp, 4);
  }
  [[noreturn]] void outside(std::size_t i) const {
    fail(i, "non-ASCII character " + code_point(i) + " outside a string or comment");
  }

  void utf8() const {
    for (std::size_t i = 0; i < s_.size();) {
      const unsigned b = static_cast<unsigned char>(s_[i]);
      if (b < 0x80) {
        ++i;
        continue;
      }
      const std::string what = "invalid UTF-8: ";
      std::size_t n = 0;
      unsigned cp = 0, least = 0;
      if (b >= 0xC2 && b <= 0xDF) n = 2, cp = b & 0x1F, least = 0x80;
      else if (b >= 0xE0 && b <= 0xEF) n = 3, cp = b & 0x0F, least = 0x800;
      else if (b >= 0xF0 && b <= 0xF4) n = 4, cp = b & 0x07, least = 0x10000;
      else if (b <= 0xBF) fail(i, what + "continuation byte 0x" + hex(b, 2) + " without a lead byte");
      else fail(i, what + "byte 0x" + hex(b, 2) + " never occurs in UTF-8");
      for (std::size_t k = 1; k < n; ++k) {
        if (i + k >= s_.size() || (static_cast<unsigned char>(s_[i + k]) & 0xC0) != 0x80)
          fail(i, what + std::to_string(n) + "-byte sequence cut short");
        cp = (cp << 6) | (static_cast<unsigned char>(s_[i + k]) & 0x3F);
      }
      if (cp < least) fail(i, what + "overlong encoding of U+" + hex(cp, 4));
      if (cp >= 0xD800 && cp <= 0xDFFF) fail(i, what + "surrogate U+" + hex(cp, 4));
      if (cp > 0x10FFFF) fail(i, what + "code point beyond U+10FFFF");
      i += n;
    }
  }

  std::size_t run_of(std::size_t i, char q) const {
    std::size_t k = 0;
    while (i + k < s_.size() && s_[i + k] == q) ++k;
    return k;
  }

  // Skips the string opening at i; returns the index after it (or of the line break ending an unterminated
  // single-line string, where toml++ stops with an error).
  std::size_t string(std::size_t i) const {
    const char q = s_[i];
    const bool multi = run_of(i, q) >= 3;
    i += multi ? 3 : 1;
    while (i < s_.size()) {
      const char c = s_[i];
      if (c == q) {
        const std::size_t k = multi ? run_of(i, q) : 1;
        if (!multi || k >= 3) return i + std::min<std::size_t>(k, 5);
        i += k;
      } else if (c == '\n' && !multi) {
        return i;
      } else if (c == '\\' && q == '"') {
        std::size_t j = i + 1;
        if (multi)
          while (j < s_.size() && (s_[j] == ' ' || s_[j] == '\t' || s_[j] == '\n' || s_[j] == '\r')) ++j;
        if (multi && j < s_.size() && static_cast<unsigned char>(s_[j]) >= 0x80)
          fail(j, "non-ASCII character " + code_point(j) +
                      " right after a backslash in a multi-line string (toml++ 3.3.0 mishandles it)");
        i = j == i + 1 ? i + 2 : j;  // an escape: skip the escaped character; a line continuation: go on there
        i = std::min(i, s_.size());
      } else {
        ++i;
      }
    }
    return i;
  }

  // A bare value at i that starts as a date (YYYY-MM-DD) and goes on with 'T' or 't' needs a digit next.
  void date_time_separator(std::size_t i) const {
    const auto digit = [&](std::size_t k) { return i + k < s_.size() && s_[i + k] >= '0' && s_[i + k] <= '9'; };
    for (std::size_t k : {0u, 1u, 2u, 3u, 5u, 6u, 8u, 9u})
      if (!digit(k)) return;
    if (s_[i + 4] != '-' || s_[i + 7] != '-' || i + 10 >= s_.size() || (s_[i + 10] != 'T' && s_[i + 10] != 't'))
      return;
    if (!digit(11)) fail(i + 10, std::string("a date-time needs the hour's digits after '") + s_[i + 10] + "'");
  }

  // A bare value at i of 10 characters besides '_', with '-' as its 5th and 8th, followed by a space, one
  // digit and the end of a value (toml++'s terminators, its vertical whitespace \v and \f included): never
  // TOML (a date-time's time has a ':').
  void date_space_digit(std::size_t i) const {
    std::string chars;
    std::size_t j = i;
    for (; j < s_.size() && !terminator(s_[j]) && chars.size() <= 10; ++j)
      if (s_[j] != '_') chars += s_[j];
    if (chars.size() != 10 || chars[4] != '-' || chars[7] != '-' || j + 2 >= s_.size() || s_[j] != ' ') return;
    const char end = s_[j + 2];
    if (s_[j + 1] >= '0' && s_[j + 1] <= '9' && (terminator(end) || end == '\v' || end == '\f'))
      fail(j + 1, "a date and a space need a time (HH:MM) after them, saw one digit");
  }

  void table_header(std::size_t i) const {
    const auto blanks = [&](std::size_t j) {
      while (j < s_.size() && (s_[j] == ' ' || s_[j] == '\t')) ++j;
      return j;
    };
    std::size_t j = blanks(i + 1);
    bool array = false;
    if (j < s_.size() && s_[j] == '[') {
      if (j != i + 1) return;  // "[ [": toml++ reports it
      array = true;
      j = blanks(j + 1);
    }
    if (j >= s_.size()) return;
    const char c = s_[j];
    if (c == ']' || c == '"' || c == '\'' || c == '_' || c == '-' || (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') ||
        (c >= 'A' && c <= 'Z'))
      return;
    std::string saw = c == '\n' ? "a line break"
                      : c == '\r' ? "a carriage return"
                      : static_cast<unsigned char>(c) >= 0x80 ? code_point(j)
                      : c > ' ' && c < 0x7F ? std::string("'") + c + "'"
                      : "U+" + hex(static_cast<unsigned char>(c), 4);
    fail(j, std::string("a table header needs a key after '") + (array ? "[[" : "[") + "', saw " + saw);
  }

  std::string_view s_;
  const std::string& source_;
};

}  // namespace

void check_toml_text(std::string_view text, const std::string& source) { TextCheck(text, source).run(); }

}  // namespace clunk
