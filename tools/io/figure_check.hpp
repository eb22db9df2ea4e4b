// Whether a rendered figure is whole. gnuplot exits 0 when a write fails (a full disk, a file-size limit)
// and leaves an empty or cut file, so every figure is read back after it is rendered: a PNG must have its
// signature, an IHDR first, every chunk whole with its CRC right, and IEND last with nothing after it; an
// SVG must be well-formed XML (one root element, every tag closed, only XML characters).
#pragma once

#include <string>
#include <string_view>

namespace clunk::cli {

/// Why `bytes` are not a whole PNG file, or an empty string if they are.
std::string png_problem(std::string_view bytes);

/// Why `text` is not a well-formed XML document, or an empty string if it is.
std::string xml_problem(std::string_view text);

/// The check for a figure file by its extension (.png, .svg; any other: not empty); empty if whole.
std::string figure_problem(const std::string& name, std::string_view bytes);

}  // namespace clunk::cli
