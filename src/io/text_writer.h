// Private to curvemesh_io: fast text/binary formatting on top of AtomicFile.
// Doubles are written in the shortest form that reads back to the same value (std::to_chars),
// so ASCII round trips are exact.
#pragma once

#include <charconv>
#include <cstdint>
#include <cstring>
#include <string_view>
#include <type_traits>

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
  /// Writes `value` as fixed-width scientific text, e.g. for column formats (UNV).
  void scientific(double value, int precision, int width) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::scientific,
                                 precision);
    const int len = static_cast<int>(r.ptr - buf);
    for (int i = len; i < width; ++i) file_.write(" ", 1);
    file_.write(buf, static_cast<std::size_t>(len));
  }
  /// Writes an integer right-aligned in `width` columns.
  void padded(long long value, int width) {
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof buf, value);
    const int len = static_cast<int>(r.ptr - buf);
    for (int i = len; i < width; ++i) file_.write(" ", 1);
    file_.write(buf, static_cast<std::size_t>(len));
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
