// Private to curvemesh_io: a cursor over a whole file loaded in memory, reading ASCII tokens
// (std::from_chars, exact for doubles) or raw little-endian binary values.
#pragma once

#include <charconv>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "curvemesh/core/error.h"

namespace curvemesh::io::detail {

/// Loads a whole file; throws Error(io, input, "cannot read <path>: <reason>").
std::string load_file(const std::string& path);

class Cursor {
 public:
  Cursor(const std::string& data, const std::string& path) : data_(data), path_(path) {}

  [[noreturn]] void fail(const std::string& what) const;

  bool at_end() {
    skip_space();
    return pos_ >= data_.size();
  }
  void skip_space() {
    while (pos_ < data_.size() && is_space(data_[pos_])) ++pos_;
  }
  /// Next whitespace-delimited token (empty at end of file).
  std::string_view token() {
    skip_space();
    const std::size_t start = pos_;
    while (pos_ < data_.size() && !is_space(data_[pos_])) ++pos_;
    return std::string_view(data_).substr(start, pos_ - start);
  }
  /// Rest of the current line (without the newline), then moves past the newline.
  std::string_view line() {
    const std::size_t start = pos_;
    while (pos_ < data_.size() && data_[pos_] != '\n') ++pos_;
    std::string_view s = std::string_view(data_).substr(start, pos_ - start);
    if (pos_ < data_.size()) ++pos_;
    if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
    return s;
  }
  /// Moves past the end of the current line.
  void skip_line() { line(); }

  template <typename T>
  T integer() {
    skip_space();
    T v{};
    const char* b = data_.data() + pos_;
    const char* e = data_.data() + data_.size();
    if (b < e && *b == '+') ++b;
    const auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc()) fail("expected an integer");
    pos_ = static_cast<std::size_t>(r.ptr - data_.data());
    return v;
  }
  double real() {
    skip_space();
    double v = 0;
    const char* b = data_.data() + pos_;
    const char* e = data_.data() + data_.size();
    if (b < e && *b == '+') ++b;
    const auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc()) fail("expected a number");
    pos_ = static_cast<std::size_t>(r.ptr - data_.data());
    return v;
  }
  template <typename T>
  T binary() {
    if (pos_ + sizeof(T) > data_.size()) fail("unexpected end of file");
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  /// Moves past "$End<name>" (searching forward).
  void skip_section(std::string_view name);
  /// Expects the token "$End<name>".
  void expect_end(std::string_view name);

  std::size_t position() const { return pos_; }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }
  const std::string& data_;
  const std::string& path_;
  std::size_t pos_ = 0;
};

}  // namespace curvemesh::io::detail
