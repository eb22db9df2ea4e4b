// The text checks in front of toml++ 3.3.0 (lib/clunk/scene/toml_guard.cpp): invalid UTF-8, and the inputs on
// which that toml++ reaches __builtin_unreachable (upstream issue 295, PR 305) or fails an assertion in
// parse_key (PR 301), parse_time or parse_value (three, found by fuzz/). Each is rejected
// with one InputError naming the file, the line, the byte offset and the reason; non-ASCII where toml++
// handles it (strings, comments, quoted keys) still parses.
#include <doctest/doctest.h>

#include <string>

#include "clunk/errors.hpp"
#include "clunk/scene/scene.hpp"

using namespace clunk;

namespace {
const std::string kScene = R"([[inertia]]
name = "A"
J = 0.1
[[element]]
name = "k"
from = "A"
to = "ground"
k = 1000.0
)";

void rejects(const std::string& text, const std::string& message) {
  CAPTURE(text);
  CHECK_THROWS_WITH_AS(parse_scene(text, "x.toml"), message.c_str(), InputError);
}
}  // namespace

TEST_CASE("invalid UTF-8 is rejected with its line, byte offset and reason") {
  rejects("\xD0", "x.toml: line 1 (byte offset 0): invalid UTF-8: 2-byte sequence cut short");
  rejects("\x9B", "x.toml: line 1 (byte offset 0): invalid UTF-8: continuation byte 0x9B without a lead byte");
  rejects("a = 1\n# \xC0\x80", "x.toml: line 2 (byte offset 8): invalid UTF-8: byte 0xC0 never occurs in UTF-8");
  rejects("# \xE0\x80\x80", "x.toml: line 1 (byte offset 2): invalid UTF-8: overlong encoding of U+0000");
  rejects("# \xED\xA0\x80", "x.toml: line 1 (byte offset 2): invalid UTF-8: surrogate U+D800");
  rejects("# \xF4\x90\x80\x80", "x.toml: line 1 (byte offset 2): invalid UTF-8: code point beyond U+10FFFF");
  rejects("name = \"\xE2\x82\"", "x.toml: line 1 (byte offset 8): invalid UTF-8: 3-byte sequence cut short");
}

TEST_CASE("the inputs on which toml++ 3.3.0 reaches __builtin_unreachable are rejected") {
  // Valid UTF-8 (U+041B, U+032A) where toml++ asks whether a character is whitespace.
  rejects("\xD0\x9B", "x.toml: line 1 (byte offset 0): non-ASCII character U+041B outside a string or comment");
  rejects("\xCC\xAA", "x.toml: line 1 (byte offset 0): non-ASCII character U+032A outside a string or comment");
  rejects("a = \"x\"\xD0\x9B", "x.toml: line 1 (byte offset 7): non-ASCII character U+041B outside a string or comment");
  // A number is read up to the next terminator, quotes included.
  rejects("a = 1\"\xD0\x9B\"", "x.toml: line 1 (byte offset 6): non-ASCII character U+041B outside a string or comment");
  rejects("a = 1=\"\xD0\x9B\"", "x.toml: line 1 (byte offset 7): non-ASCII character U+041B outside a string or comment");
  // In a multi-line basic string, the first character after a backslash and whitespace (valid TOML here).
  rejects("name = \"\"\"x\\\n   \xD0\x9B\"\"\"",
          "x.toml: line 2 (byte offset 16): non-ASCII character U+041B right after a backslash in a multi-line "
          "string (toml++ 3.3.0 mishandles it)");
  rejects("name = \"\"\"\\\xD0\x9B\"\"\"",
          "x.toml: line 1 (byte offset 11): non-ASCII character U+041B right after a backslash in a multi-line "
          "string (toml++ 3.3.0 mishandles it)");
}

TEST_CASE("table headers on which toml++ 3.3.0 fails parse_key's assertion are rejected") {
  rejects("[\n", "x.toml: line 1 (byte offset 1): a table header needs a key after '[', saw a line break");
  rejects("[ \t=]", "x.toml: line 1 (byte offset 3): a table header needs a key after '[', saw '='");
  rejects("[[[a]]]", "x.toml: line 1 (byte offset 2): a table header needs a key after '[[', saw '['");
  rejects("[[ .a]]", "x.toml: line 1 (byte offset 3): a table header needs a key after '[[', saw '.'");
  rejects(kScene + "  [\r\n", "x.toml: line 9 (byte offset 93): a table header needs a key after '[', saw a carriage return");
  // toml++ reports these itself.
  CHECK_THROWS_AS(parse_scene("[", "x.toml"), InputError);
  CHECK_THROWS_AS(parse_scene("[]", "x.toml"), InputError);
  CHECK_THROWS_AS(parse_scene("[ [a]]", "x.toml"), InputError);
}

TEST_CASE("dates and arrays on which toml++ 3.3.0 fails parse_time's or parse_value's assertion are rejected") {
  // A date going on with 'T' or 't' but no hour (fuzz/: "from = 1979-05-27Te07:32:00Z").
  rejects("a = 1979-05-27Te07:32:00Z", "x.toml: line 1 (byte offset 14): a date-time needs the hour's digits after 'T'");
  rejects("a = [1979-05-27t]", "x.toml: line 1 (byte offset 15): a date-time needs the hour's digits after 't'");
  rejects("a = 1979-05-27T", "x.toml: line 1 (byte offset 14): a date-time needs the hour's digits after 'T'");
  // A '}' where an array expects a value: after '[' or a comma, across blanks, line breaks and comments.
  rejects("a = [}60.0]", "x.toml: line 1 (byte offset 5): an array needs a value or ']' here, saw '}'");
  rejects("a = [1, }]", "x.toml: line 1 (byte offset 8): an array needs a value or ']' here, saw '}'");
  rejects("a = [[ # c\n }]]", "x.toml: line 2 (byte offset 12): an array needs a value or ']' here, saw '}'");
  rejects("a = {b = [{c = 1}, }]}", "x.toml: line 1 (byte offset 19): an array needs a value or ']' here, saw '}'");
  // A date-shaped value, a space, one digit and the end of the value (fuzz/: "J= 9207-05-J= 1,-27900").
  rejects("J= 9207-05-J= 1,-27900", "x.toml: line 1 (byte offset 14): a date and a space need a time (HH:MM) after them, saw one digit");
  rejects("a = [1979-05-27 0]", "x.toml: line 1 (byte offset 16): a date and a space need a time (HH:MM) after them, saw one digit");
  rejects("a = 19_79-05-27 0\n", "x.toml: line 1 (byte offset 16): a date and a space need a time (HH:MM) after them, saw one digit");
  // toml++ ends a value at its vertical whitespace \v and \f as well (fuzz/: "J = 9207-05-J= 0\v").
  rejects("J = 9207-05-J= 0\vk", "x.toml: line 1 (byte offset 15): a date and a space need a time (HH:MM) after them, saw one digit");
  rejects("a = 1979-05-27 0\f", "x.toml: line 1 (byte offset 15): a date and a space need a time (HH:MM) after them, saw one digit");
  // toml++ reports these itself: a '}' after an array's value, a space after a date, a date-like key.
  CHECK_THROWS_WITH_AS(parse_scene("a = [1}]", "x.toml"),
                       "x.toml: line 1: Error while parsing array: expected comma or closing ']', saw '}'", InputError);
  CHECK_THROWS_AS(parse_scene("a = 1979-05-27 x", "x.toml"), InputError);
  CHECK_THROWS_WITH_AS(parse_scene("a = 1979-05-27 0", "x.toml"),
                       "x.toml: line 1: Error while parsing key-value pair: expected a comment or whitespace, saw '0'", InputError);
  CHECK_THROWS_WITH_AS(parse_scene("1979-05-27Tx = 1\n" + kScene, "x.toml"), "x.toml: 1979-05-27Tx: unknown key", InputError);
  // Well-formed values of these shapes still reach the validator.
  CHECK_THROWS_WITH_AS(parse_scene("a = {b = [1, {c = 2}, [3]], d = [[], {}], t = 1979-05-27T07:32:00Z}\n" + kScene, "x.toml"),
                       "x.toml: a: unknown key", InputError);
}

TEST_CASE("non-ASCII text in strings and comments, spaced headers and a byte-order mark still parse") {
  const std::string text = "\xEF\xBB\xBF# \xCE\xB8, \xCF\x88 \xE2\x80\x94 comments are fine\n"
                           "name = \"\xD0\x9A\xD1\x80\xD0\xB8\xD0\xB2\xD0\xBE\xD1\x88\xD0\xB8\xD0\xBF \xC3\xA9\"\n"
                           "reference = '''\n\xD0\x9B\n'''\n" +
                           kScene + "[ time ]\nt_end = 0.1\n";
  const Scene sc = parse_scene(text, "x.toml");
  CHECK(sc.name == "\xD0\x9A\xD1\x80\xD0\xB8\xD0\xB2\xD0\xBE\xD1\x88\xD0\xB8\xD0\xBF \xC3\xA9");
  CHECK(sc.reference == "\xD0\x9B\n");
  CHECK(sc.t_end_s == 0.1);
  // A quoted non-ASCII key reaches the validator (toml++ parses it safely).
  CHECK_THROWS_WITH_AS(parse_scene("\"\xD0\x9B\" = 1\n" + kScene, "x.toml"), "x.toml: \xD0\x9B: unknown key", InputError);
}
