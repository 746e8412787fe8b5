// Private to curvemesh_io: doubles in fixed-width fields, for formats whose readers limit a
// field's width (CalculiX reads at most 20 characters of a number, UNV has FORTRAN D25.16 columns).
#pragma once

#include <string_view>

namespace curvemesh::io::detail {

struct RealFormat {
  char exponent_letter = 'e';   // 'D' for FORTRAN D fields
  /// Always scientific, as many digits as fit (FORTRAN 1P Dw.d: a number without an exponent
  /// would be read divided by 10). Otherwise the shortest text that reads back exactly, when it fits.
  bool always_exponent = false;
};

/// The text of a number, at most 31 characters.
struct RealText {
  char chars[32];
  int size = 0;
  std::string_view view() const { return {chars, static_cast<std::size_t>(size)}; }
};

/// `x` in at most `max_chars` characters with as much precision as fits (up to the 17 significant
/// digits that read back exactly); the exponent has at least two digits and a sign.
/// Throws Error(Stage::io, ExitCode::meshing) for NaN or infinity, and when not even one
/// significant digit fits.
RealText format_real(double x, int max_chars, const RealFormat& format = {});

}  // namespace curvemesh::io::detail
