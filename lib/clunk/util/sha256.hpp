// SHA-256 (FIPS 180-4) of a byte string, as 64 lowercase hexadecimal digits: the provenance hash of a
// scene's TOML text. Self-contained; tested against the FIPS 180-2 examples (tests/test_provenance.cpp).
#pragma once

#include <string>
#include <string_view>

namespace clunk {

std::string sha256_hex(std::string_view bytes);

}  // namespace clunk
