#include "io/figure_check.hpp"

#include <array>
#include <cctype>
#include <cstdint>
#include <vector>

namespace clunk::cli {
namespace {

// CRC-32 of the PNG specification (ISO 3309; polynomial 0xEDB88320, reflected), its table built at compile time.
constexpr std::array<std::uint32_t, 256> kCrcTable = [] {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    t[n] = c;
  }
  return t;
}();

std::uint32_t crc32(std::string_view bytes) {
  std::uint32_t c = 0xFFFFFFFFU;
  for (const char b : bytes) c = kCrcTable[(c ^ static_cast<unsigned char>(b)) & 0xFFU] ^ (c >> 8);
  return c ^ 0xFFFFFFFFU;
}

std::uint32_t big_endian32(std::string_view s, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(s[at + k]);
  return v;
}

// A recursive-descent reader of XML's well-formedness (not validity): tags nest and close, attributes are
// quoted, references are well formed, one root element, no character outside XML's.
class XmlCheck {
 public:
  explicit XmlCheck(std::string_view s) : s_(s) {}

  std::string run() {
    if (s_.empty()) return "empty";
    for (std::size_t k = 0; k < s_.size(); ++k) {
      const auto c = static_cast<unsigned char>(s_[k]);
      if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') return "control character " + std::to_string(c) + " at byte " + std::to_string(k);
    }
    if (at("\xEF\xBB\xBF")) i_ = 3;
    bool root_seen = false;
    std::vector<std::string> open;
    while (true) {
      if (open.empty()) {
        ws();
        if (done()) break;
        if (s_[i_] != '<') return "text outside the root element at byte " + std::to_string(i_);
      } else if (done()) {
        return "cut short inside <" + open.back() + ">";
      }
      std::string why;
      if (s_[i_] != '<') why = text();
      else if (at("<!--")) why = skip_past("-->") ? "" : "a comment is not closed";
      else if (at("<?")) why = skip_past("?>") ? "" : "a processing instruction is not closed";
      else if (at("<![CDATA[")) why = open.empty() ? "CDATA outside the root element" : skip_past("]]>") ? "" : "a CDATA section is not closed";
      else if (at("<!DOCTYPE")) why = root_seen ? "a DOCTYPE after the root element" : doctype();
      else if (at("</")) why = end_tag(open);
      else if (open.empty() && root_seen) why = "a second root element at byte " + std::to_string(i_);
      else why = start_tag(open), root_seen = true;
      if (!why.empty()) return why;
    }
    return root_seen ? "" : "no root element";
  }

 private:
  bool done() const { return i_ >= s_.size(); }
  bool at(std::string_view w) const { return s_.compare(i_, w.size(), w) == 0; }
  void ws() {
    while (!done() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) ++i_;
  }
  bool skip_past(std::string_view end) {
    const std::size_t k = s_.find(end, i_);
    if (k == std::string_view::npos) return false;
    i_ = k + end.size();
    return true;
  }
  static bool name_char(unsigned char c, bool first) {
    const bool letter = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == ':' || c >= 0x80;
    return letter || (!first && ((c >= '0' && c <= '9') || c == '-' || c == '.'));
  }
  bool name(std::string* out) {
    const std::size_t begin = i_;
    while (!done() && name_char(static_cast<unsigned char>(s_[i_]), i_ == begin)) ++i_;
    *out = std::string(s_.substr(begin, i_ - begin));
    return i_ > begin;
  }
  // At '&': a named or numeric character reference ended by ';'.
  bool reference() {
    ++i_;
    std::string n;
    if (!done() && s_[i_] == '#') {
      ++i_;
      const bool hex = !done() && s_[i_] == 'x';
      if (hex) ++i_;
      const std::size_t begin = i_;
      while (!done() && (hex ? std::isxdigit(static_cast<unsigned char>(s_[i_])) : std::isdigit(static_cast<unsigned char>(s_[i_])))) ++i_;
      if (i_ == begin) return false;
    } else if (!name(&n)) {
      return false;
    }
    if (done() || s_[i_] != ';') return false;
    ++i_;
    return true;
  }
  std::string text() {
    while (!done() && s_[i_] != '<')
      if (s_[i_] != '&') ++i_;
      else if (!reference()) return "a malformed reference at byte " + std::to_string(i_);
    return "";
  }
  std::string doctype() {
    i_ += 9;
    while (!done()) {
      const char c = s_[i_++];
      if (c == '>') return "";
      if (c == '[' && !skip_past("]")) break;
      if ((c == '"' || c == '\'') && !skip_past(std::string_view(&c, 1))) break;
    }
    return "the DOCTYPE is not closed";
  }
  std::string end_tag(std::vector<std::string>& open) {
    i_ += 2;
    std::string n;
    if (!name(&n)) return "a malformed end tag at byte " + std::to_string(i_);
    ws();
    if (done() || s_[i_] != '>') return "the end tag </" + n + "> is not closed";
    ++i_;
    if (open.empty() || open.back() != n) return "the end tag </" + n + "> closes " + (open.empty() ? std::string("nothing") : "<" + open.back() + ">");
    open.pop_back();
    return "";
  }
  std::string start_tag(std::vector<std::string>& open) {
    ++i_;
    std::string n;
    if (!name(&n)) return "a malformed tag at byte " + std::to_string(i_);
    while (true) {
      const std::size_t before = i_;
      ws();
      if (done()) return "the tag <" + n + "> is not closed";
      if (at("/>")) {
        i_ += 2;
        return "";
      }
      if (s_[i_] == '>') {
        ++i_;
        open.push_back(n);
        return "";
      }
      std::string a;
      if (i_ == before || !name(&a)) return "a malformed attribute in <" + n + "> at byte " + std::to_string(i_);
      ws();
      if (done() || s_[i_] != '=') return "the attribute " + a + " of <" + n + "> has no value";
      ++i_;
      ws();
      if (done() || (s_[i_] != '"' && s_[i_] != '\'')) return "the attribute " + a + " of <" + n + "> is not quoted";
      const char quote = s_[i_++];
      while (!done() && s_[i_] != quote)
        if (s_[i_] == '<') return "'<' in the attribute " + a + " of <" + n + ">";
        else if (s_[i_] != '&') ++i_;
        else if (!reference()) return "a malformed reference in the attribute " + a + " of <" + n + ">";
      if (done()) return "the attribute " + a + " of <" + n + "> is not closed";
      ++i_;
    }
  }

  std::string_view s_;
  std::size_t i_ = 0;
};

}  // namespace

std::string png_problem(std::string_view s) {
  if (s.empty()) return "empty";
  if (s.size() < 8 || s.substr(0, 8) != "\x89PNG\r\n\x1a\n") return "no PNG signature";
  bool idat = false;
  for (std::size_t at = 8;;) {
    if (s.size() - at < 12) return "cut short (no IEND chunk)";
    const std::uint32_t length = big_endian32(s, at);
    if (length > 0x7FFFFFFFU || s.size() - at - 12 < length) return "cut short inside a chunk";
    const std::string type(s.substr(at + 4, 4));
    if (big_endian32(s, at + 8 + length) != crc32(s.substr(at + 4, 4 + std::size_t{length}))) return "the " + type + " chunk's CRC is wrong";
    if (at == 8 && type != "IHDR") return "no IHDR chunk first";
    idat = idat || type == "IDAT";
    at += 12 + std::size_t{length};
    if (type == "IEND") return !idat ? "no image data" : at != s.size() ? "bytes after the IEND chunk" : "";
  }
}

std::string xml_problem(std::string_view text) { return XmlCheck(text).run(); }

std::string figure_problem(const std::string& name, std::string_view bytes) {
  const auto ends_with = [&](std::string_view tail) { return name.size() >= tail.size() && name.compare(name.size() - tail.size(), tail.size(), tail) == 0; };
  if (ends_with(".png")) return png_problem(bytes);
  if (ends_with(".svg")) return xml_problem(bytes);
  return bytes.empty() ? "empty" : "";
}

}  // namespace clunk::cli
