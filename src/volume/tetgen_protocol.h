// Private: the files exchanged with the TetGen helper process (apps/curvemesh_tetgen.cpp).
// Input (its stdin): InputHeader, the switch string, points (#P x 3 doubles), triangles (#T x 3
// ints). Result (its fd 3): ResultHeader, then when status is 0: points (#P x 3 doubles), tets and
// neighbours (#T x 4 ints each), region attributes (#T doubles). Same machine, native layout.
#pragma once

#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>

namespace curvemesh::tetgen_protocol {

struct InputHeader {
  std::int64_t magic = 0x746574696e31;  // "tetin1"
  std::int64_t points = 0, triangles = 0;
  std::int64_t switches_length = 0;  // chars, no terminating zero
  // Exact values (the switch string carries them only with %g precision); <= 0: not set.
  double max_volume = 0, radius_edge_ratio = 0, min_dihedral_deg = 0;
  std::int64_t optimisation_level = 2;
};

struct ResultHeader {
  std::int64_t magic = 0x746574676e31;  // "tetgn1"
  std::int64_t status = 0;              // 0 ok, TetGen's thrown code, or kOtherException
  std::int64_t points = 0, tets = 0;
};
constexpr std::int64_t kOtherException = 1000;

/// The helper's file descriptor for the result (stdin is the input, stdout/stderr TetGen's log).
constexpr int kResultFd = 3;
/// Helper exit codes besides 0: the input could not be read / the result could not be written.
constexpr int kExitBadInput = 2, kExitWriteFailed = 3;

inline bool write_all(int fd, const void* data, std::size_t bytes) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd, p, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return true;
}

/// Reads `bytes` at `offset` (advanced), whatever the descriptor's own file position.
inline bool read_all(int fd, void* data, std::size_t bytes, off_t& offset) {
  char* p = static_cast<char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::pread(fd, p, bytes, offset);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    offset += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace curvemesh::tetgen_protocol
