// JSON text of an nlohmann::json value, faster than its dump() and with clunk's number format: the layout
// is dump(indent)'s, byte for byte (keys in its order, the same indentation and separators, "null" for a
// non-finite real), and every real is written from std::to_chars's shortest round-trip digits
// in nlohmann's number style (0.025, 80.0, 1e-13, 1.5e-07). dump() writes Grisu2's digits, which for about
// one real in 1100 (88 of 100,000 random doubles) have one digit more than the shortest. Strings that need
// no escaping are copied as they are; any other goes through nlohmann's own escaping (and its refusal of
// invalid UTF-8).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace clunk {

/// Appends the text of `j`: indent < 0 is compact, as dump(-1); indent >= 0 pretty-prints as dump(indent),
/// with `depth` levels of indentation already open (a member of an object being streamed: depth 1).
/// For nlohmann::json and nlohmann::ordered_json (whose members keep their insertion order).
template <class Json>
void append_json_text(std::string& out, const Json& j, int indent = -1, int depth = 0);
template <class Json>
std::string json_text(const Json& j, int indent = -1);
/// One real as json_text writes it.
void append_json_number(std::string& out, double v);

}  // namespace clunk
