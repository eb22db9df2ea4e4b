// SHA-256 (FIPS 180-4) of a byte string, as 64 lowercase hexadecimal digits: the provenance hash of a
// scene's TOML text. Self-contained; tested against the FIPS 180-2 examples (tests/test_provenance.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace clunk {

std::string sha256_hex(std::string_view bytes);

/// The same hash fed a piece at a time (a table row by row): hex() after update(a), update(b) is
/// sha256_hex(a + b).
class Sha256 {
 public:
  Sha256();
  void update(std::string_view bytes);
  std::string hex() const;

 private:
  std::array<std::uint32_t, 8> h_;
  std::array<unsigned char, 64> block_{};
  std::size_t held_ = 0;
  std::uint64_t length_ = 0;
};

}  // namespace clunk
