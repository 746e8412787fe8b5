// Private to curvemesh_io: fast text/binary formatting on top of AtomicFile.
// Doubles are written in the shortest form that reads back to the same value (std::to_chars),
// so ASCII round trips are exact.
#pragma once

#include <charconv>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <type_traits>

#include "curvemesh/core/error.h"
#include "curvemesh/io/atomic_file.h"

namespace curvemesh::io::detail {

class TextWriter {
 public:
  explicit TextWriter(AtomicFile& file) : file_(file) {}

  TextWriter& operator<<(std::string_view s) {
    file_.write(s);
    return *this;
  }
  TextWriter& operator<<(const char* s) { return *this << std::string_view(s); }
  TextWriter& operator<<(char c) {
    file_.write(&c, 1);
    return *this;
  }
  template <typename T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, char> &&
                                             !std::is_same_v<T, bool>, int> = 0>
  TextWriter& operator<<(T value) {
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, value);
    file_.write(buf, static_cast<std::size_t>(r.ptr - buf));
    return *this;
  }
  TextWriter& operator<<(double value) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, value);
    file_.write(buf, static_cast<std::size_t>(r.ptr - buf));
    return *this;
  }
  /// Writes `text` right-aligned in `width` columns.
  void padded(std::string_view text, int width) {
    for (int i = static_cast<int>(text.size()); i < width; ++i) file_.write(" ", 1);
    file_.write(text);
  }
  /// Writes an integer right-aligned in `width` columns, at least one blank before it (column
  /// formats such as UNV's I10 are also read split on blanks); throws Error(io, meshing) when it
  /// does not fit.
  void padded(long long value, int width) {
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, value);
    const int len = static_cast<int>(r.ptr - buf);
    CURVEMESH_VERIFY(len < width, Stage::io, ExitCode::meshing,
                     "the number " << value << " does not fit in a field of " << width << " columns");
    padded(std::string_view(buf, static_cast<std::size_t>(len)), width);
  }
  /// Raw native-endian (little-endian on every supported machine) bytes of a value.
  template <typename T>
  void binary(T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    file_.write(&value, sizeof(T));
  }

 private:
  AtomicFile& file_;
};

}  // namespace curvemesh::io::detail
