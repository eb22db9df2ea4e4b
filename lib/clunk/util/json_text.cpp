#include "clunk/util/json_text.hpp"

#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace clunk {

void append_json_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  if (std::signbit(v)) {
    out += '-';
    v = -v;
  }
  if (v == 0.0) {
    out += "0.0";
    return;
  }
  // Shortest digits d.ddd and exponent X from to_chars; value = D 10^(X - k + 1) with D the k digits.
  char sci[32];
  const auto r = std::to_chars(sci, sci + sizeof sci, v, std::chars_format::scientific);
  char digits[24];
  int k = 0;
  const char* p = sci;
  for (; p != r.ptr && *p != 'e'; ++p)
    if (*p != '.') digits[k++] = *p;
  int X = 0;
  std::from_chars(p + (p[1] == '+' ? 2 : 1), r.ptr, X);
  // nlohmann's format_buffer (kMinExp -4, kMaxExp 15): n is the position of the decimal point.
  const int n = X + 1;
  if (k <= n && n <= 15) {  // an integer: digits, zeros, ".0"
    out.append(digits, static_cast<std::size_t>(k));
    out.append(static_cast<std::size_t>(n - k), '0');
    out += ".0";
  } else if (0 < n && n <= 15) {  // a point inside the digits
    out.append(digits, static_cast<std::size_t>(n));
    out += '.';
    out.append(digits + n, static_cast<std::size_t>(k - n));
  } else if (-4 < n && n <= 0) {  // 0.000ddd
    out += "0.";
    out.append(static_cast<std::size_t>(-n), '0');
    out.append(digits, static_cast<std::size_t>(k));
  } else {  // d.ddde+XX, the exponent signed and of at least two digits
    out += digits[0];
    if (k > 1) {
      out += '.';
      out.append(digits + 1, static_cast<std::size_t>(k - 1));
    }
    const int e = n - 1;
    out += 'e';
    out += e < 0 ? '-' : '+';
    const int a = e < 0 ? -e : e;
    if (a < 10) out += '0';
    char eb[8];
    const auto er = std::to_chars(eb, eb + sizeof eb, a);
    out.append(eb, er.ptr);
  }
}

namespace {

void append_string(std::string& out, const std::string& s) {
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c > 0x7e || c == '"' || c == '\\') {
      out += nlohmann::json(s).dump();  // escaping and UTF-8 checks exactly as nlohmann's
      return;
    }
  }
  out += '"';
  out += s;
  out += '"';
}

template <class Int>
void append_integer(std::string& out, Int v) {
  char b[24];
  const auto r = std::to_chars(b, b + sizeof b, v);
  out.append(b, r.ptr);
}

void newline(std::string& out, int indent, int level) {
  out += '\n';
  out.append(static_cast<std::size_t>(indent) * static_cast<std::size_t>(level), ' ');
}

template <class Json>
void append_value(std::string& out, const Json& j, int indent, int level) {
  using t = nlohmann::json::value_t;
  switch (j.type()) {
    case t::null: out += "null"; return;
    case t::boolean: out += j.template get<bool>() ? "true" : "false"; return;
    case t::number_integer: append_integer(out, j.template get<std::int64_t>()); return;
    case t::number_unsigned: append_integer(out, j.template get<std::uint64_t>()); return;
    case t::number_float: append_json_number(out, j.template get<double>()); return;
    case t::string: append_string(out, j.template get_ref<const std::string&>()); return;
    case t::object: {
      if (j.empty()) {
        out += "{}";
        return;
      }
      out += '{';
      bool first = true;
      for (auto it = j.begin(); it != j.end(); ++it) {
        if (!first) out += ',';
        first = false;
        if (indent >= 0) newline(out, indent, level + 1);
        append_string(out, it.key());
        out += indent >= 0 ? ": " : ":";
        append_value(out, it.value(), indent, level + 1);
      }
      if (indent >= 0) newline(out, indent, level);
      out += '}';
      return;
    }
    case t::array: {
      if (j.empty()) {
        out += "[]";
        return;
      }
      out += '[';
      bool first = true;
      for (const Json& e : j) {
        if (!first) out += ',';
        first = false;
        if (indent >= 0) newline(out, indent, level + 1);
        append_value(out, e, indent, level + 1);
      }
      if (indent >= 0) newline(out, indent, level);
      out += ']';
      return;
    }
    case t::binary:
    case t::discarded: break;
  }
  throw std::logic_error("json_text: a binary or discarded value");
}

}  // namespace

template <class Json>
void append_json_text(std::string& out, const Json& j, int indent, int depth) {
  append_value(out, j, indent, depth);
}

template <class Json>
std::string json_text(const Json& j, int indent) {
  std::string out;
  append_json_text(out, j, indent);
  return out;
}

template void append_json_text(std::string&, const nlohmann::json&, int, int);
template void append_json_text(std::string&, const nlohmann::ordered_json&, int, int);
template std::string json_text(const nlohmann::json&, int);
template std::string json_text(const nlohmann::ordered_json&, int);

}  // namespace clunk
