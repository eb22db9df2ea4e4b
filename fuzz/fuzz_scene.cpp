// libFuzzer target: bytes -> parse_scene (the text checks, toml++, the validator, the static initial state).
// InputError and NumericalError are the documented outcomes of bad input; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "clunk/errors.hpp"
#include "clunk/scene/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)clunk::parse_scene(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.toml");
  } catch (const clunk::InputError&) {
  } catch (const clunk::NumericalError&) {
  }
  return 0;
}
