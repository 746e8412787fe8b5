#include "real_format.h"

#include <charconv>
#include <cmath>
#include <cstring>

#include "curvemesh/core/error.h"

namespace curvemesh::io::detail {
namespace {

/// Replaces the exponent letter of std::to_chars' text ("1e-05", "2.5e+300": a sign and at least
/// two digits); returns the size.
int set_exponent_letter(char* text, int size, char letter) {
  for (int i = 0; i < size; ++i)
    if (text[i] == 'e') text[i] = letter;
  return size;
}

bool scientific(double x, int decimals, int max_chars, char letter, RealText& out) {
  const auto r = std::to_chars(out.chars, out.chars + sizeof out.chars, x, std::chars_format::scientific,
                               decimals);
  const int size = static_cast<int>(r.ptr - out.chars);
  if (r.ec != std::errc() || size > max_chars) return false;
  out.size = set_exponent_letter(out.chars, size, letter);
  return true;
}

}  // namespace

RealText format_real(double x, int max_chars, const RealFormat& format) {
  CURVEMESH_VERIFY(std::isfinite(x), Stage::io, ExitCode::meshing,
                   "cannot write the non-finite number " << x << " (a mesh coordinate is not finite)");
  RealText out;
  if (!format.always_exponent) {
    const auto r = std::to_chars(out.chars, out.chars + sizeof out.chars, x);
    const int size = static_cast<int>(r.ptr - out.chars);
    if (r.ec == std::errc() && size <= max_chars) {
      out.size = set_exponent_letter(out.chars, size, format.exponent_letter);
      return out;
    }
  }
  for (int decimals = 16; decimals >= 0; --decimals)
    if (scientific(x, decimals, max_chars, format.exponent_letter, out)) return out;
  throw Error(Stage::io, ExitCode::meshing,
              "cannot write " + std::to_string(x) + " in " + std::to_string(max_chars) + " characters");
}

}  // namespace curvemesh::io::detail
