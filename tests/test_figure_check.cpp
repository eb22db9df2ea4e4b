// The read-back check of rendered figures (tools/io/figure_check.hpp): a whole PNG and a well-formed SVG pass,
// and a file cut at any byte (what gnuplot leaves on a full disk, exiting 0) or changed in one byte fails.
#include <doctest/doctest.h>

#include <string>

#include "io/figure_check.hpp"

using clunk::cli::figure_problem;
using clunk::cli::png_problem;
using clunk::cli::xml_problem;

namespace {

// A 1 x 1 grey PNG whose chunk CRCs were computed independently (Python's zlib.crc32):
// IHDR (1, 1, depth 8, grey), IDAT (zlib of filter 0 and the pixel 0x7f), IEND (its CRC AE 42 60 82).
const std::string kPng(
    "\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52\x00\x00\x00\x01\x00\x00\x00\x01\x08\x00\x00\x00\x00\x3a\x7e"
    "\x9b\x55\x00\x00\x00\x0a\x49\x44\x41\x54\x78\x9c\x63\xa8\x07\x00\x00\x81\x00\x80\xd3\x94\x53\x4a\x00\x00\x00\x00\x49\x45\x4e"
    "\x44\xae\x42\x60\x82",
    67);

// The constructs gnuplot's SVG terminal writes: a declaration, a DOCTYPE with its public id, comments,
// nested groups, quoted attributes with references, text, a CDATA style sheet.
const std::string kSvg =
    "<?xml version=\"1.0\" encoding=\"utf-8\"  standalone=\"no\"?>\n"
    "<!DOCTYPE svg PUBLIC \"-//W3C//DTD SVG 1.1//EN\" \"http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd\">\n"
    "<svg width=\"600\" height=\"480\" xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\">\n"
    "<title>Gnuplot &amp; &#x3c;clunk&#62;</title>\n<!-- a comment -->\n"
    "<style type=\"text/css\"><![CDATA[ .t { font: 10px 'DejaVu Sans'; } ]]></style>\n"
    "<g id='gnuplot_canvas'>\n\t<rect x=\"0\" y=\"0\" width=\"600\" height=\"480\" fill=\"none\"/>\n"
    "\t<path stroke='rgb(148,   0, 211)' d='M80.2,422.0 L574.3,422.0 '/>\n\t<text><tspan>t (s)</tspan></text>\n</g>\n</svg>\n";

}  // namespace

TEST_CASE("figure check: a whole PNG passes, a cut or changed one fails") {
  CHECK(png_problem(kPng) == "");
  CHECK(figure_problem("fig.png", kPng) == "");
  for (std::size_t n = 0; n < kPng.size(); ++n) CHECK_MESSAGE(png_problem(kPng.substr(0, n)) != "", "cut at byte ", n);
  for (std::size_t i = 0; i < kPng.size(); ++i) {
    std::string changed = kPng;
    changed[i] = static_cast<char>(changed[i] ^ 0x01);
    CHECK_MESSAGE(png_problem(changed) != "", "byte ", i, " changed");
  }
  CHECK(png_problem(kPng + "x") == "bytes after the IEND chunk");
  CHECK(png_problem(kPng.substr(0, 50)) == "cut short inside a chunk");
  CHECK(png_problem(kPng.substr(0, 33)) == "cut short (no IEND chunk)");
  CHECK(png_problem("") == "empty");
}

TEST_CASE("figure check: a well-formed SVG passes, a cut or malformed one fails") {
  CHECK(xml_problem(kSvg) == "");
  CHECK(figure_problem("fig.svg", kSvg) == "");
  const std::size_t end = kSvg.rfind("</svg>") + 6;  // the document is whole from here on
  for (std::size_t n = 0; n < end; ++n) CHECK_MESSAGE(xml_problem(kSvg.substr(0, n)) != "", "cut at byte ", n);
  CHECK(xml_problem(kSvg.substr(0, end)) == "");
  CHECK(xml_problem("<a><b></a></b>") == "the end tag </a> closes <b>");
  CHECK(xml_problem("<a x=1/>") == "the attribute x of <a> is not quoted");
  CHECK(xml_problem("<a>&</a>") != "");
  CHECK(xml_problem("<a>x &amp y</a>") != "");
  CHECK(xml_problem("<a/><b/>") != "");
  CHECK(xml_problem("x<a/>") != "");
  CHECK(xml_problem("<a x='<'/>") != "");
  CHECK(xml_problem("<a>\x1b[31m</a>") == "control character 27 at byte 3");
  CHECK(xml_problem(std::string("<a>\0</a>", 8)) == "control character 0 at byte 3");
  CHECK(xml_problem("") == "empty");
  CHECK(xml_problem("<?xml version=\"1.0\"?>") == "no root element");
}

TEST_CASE("figure check: another kind of file only needs to be non-empty") {
  CHECK(figure_problem("fig.pdf", "") == "empty");
  CHECK(figure_problem("fig.pdf", "%PDF") == "");
}
