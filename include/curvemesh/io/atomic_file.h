// Atomic file output: bytes go to a temporary file in the destination's directory, which is
// flushed to disk (fsync) and renamed onto the destination only when everything was written.
// A failed or abandoned write leaves no file (and no temporary) behind, and never clobbers an
// existing destination.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace curvemesh::io {

/// A buffered, write-only file that appears at `path` only on commit().
/// Every failure throws Error(Stage::io, ExitCode::input, "cannot write <path>: <reason>") and
/// removes the temporary file.
class AtomicFile {
 public:
  /// Creates the temporary file "<dir>/.<name>.tmp-XXXXXX" next to `path`.
  explicit AtomicFile(const std::string& path);
  /// Removes the temporary file if commit() was not reached.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, std::size_t bytes) {
    if (buffer_.size() + bytes > kCapacity) flush_buffer();
    if (bytes > kCapacity) {
      write_through(data, bytes);
    } else {
      buffer_.append(static_cast<const char*>(data), bytes);
    }
  }
  void write(std::string_view text) { write(text.data(), text.size()); }

  /// Flushes, fsyncs, closes and renames onto the destination. Call once, at the end.
  void commit();

  const std::string& path() const { return path_; }

 private:
  static constexpr std::size_t kCapacity = std::size_t(1) << 20;
  void flush_buffer();
  void write_through(const void* data, std::size_t bytes);
  [[noreturn]] void fail(const std::string& reason);

  std::string path_;
  std::string temp_path_;
  std::string buffer_;
  int fd_ = -1;
  bool committed_ = false;
};

/// Writes `path` atomically: calls `fill(file)` then commits. If `fill` throws, the temporary
/// file is removed and the exception propagates.
void write_file_atomically(const std::string& path, const std::function<void(AtomicFile&)>& fill);

}  // namespace curvemesh::io
