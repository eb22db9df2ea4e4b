// Internal to the clunk library (not installed): the check of a scene's text before toml++ parses it, for
// the inputs on which toml++ 3.3.0 (Debian 12's) reaches undefined behaviour or a failed assertion instead of
// reporting a parse error (toml_guard.cpp lists them).
//
// Removal condition: the check can go when the toml++ that the build uses parses every one of those inputs to
// a parse error of its own: a release with upstream's fixes for is_non_ascii_horizontal_whitespace() (toml++
// issue 295, PR 305) and parse_table_header() (PR 301), which 3.4.0 does not have, and for the three
// assertions of parse_time() and parse_value() listed there, which fuzz/ found and no release fixes yet.
// Check it by removing the call from parse_scene and running the cases of tests/test_scene_text.cpp and the
// fuzz/corpus/scene/toml-* seeds against a build with toml++'s assertions live (no NDEBUG): each must end in
// the one-line InputError, not an abort.
#pragma once

#include <string>
#include <string_view>

namespace clunk {

/// Throws InputError (the source, "line N (byte offset B)", the reason) where `text` is one of the inputs
/// that toml++ 3.3.0 mishandles, or is not valid UTF-8; returns on every other text, valid TOML or not.
void check_toml_text(std::string_view text, const std::string& source);

}  // namespace clunk
