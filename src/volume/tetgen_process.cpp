#include "volume/tetgen_process.h"

#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <new>
#include <sstream>

#define TETLIBRARY
#include <tetgen.h>

#include "curvemesh/core/deadline.h"
#include "curvemesh/core/error.h"

namespace curvemesh {
namespace {

[[noreturn]] void fail(const std::string& message) {
  throw Error(Stage::volume, ExitCode::meshing, "volume meshing: " + message);
}

// Layout of the result file written by the child.
struct Header {
  std::int64_t magic = 0x746574676e31;  // "tetgn1"
  std::int64_t status = 0;              // 0 ok, TetGen's thrown code, or kOtherException
  std::int64_t points = 0, tets = 0;
};
constexpr std::int64_t kOtherException = 1000;

const char* reason(std::int64_t code) {
  switch (code) {
    case 1: return "TetGen ran out of memory";
    case 2: return "TetGen internal error";
    case 3: return "the surface is self-intersecting (TetGen code 3)";
    case 4: return "a very small input feature size was detected (TetGen code 4)";
    case 5: return "two very close input facets were detected (TetGen code 5)";
    case 10: return "TetGen rejected the input PLC (code 10)";
    default: return "TetGen failed";
  }
}

// Known TetGen messages that explain a crash on its error path.
std::string diagnose(const std::string& printed) {
  if (printed.find("intersect") != std::string::npos) return "the surface is self-intersecting";
  if (printed.find("too close") != std::string::npos || printed.find("very close") != std::string::npos)
    return "two input facets or points are too close";
  if (printed.find("small input feature") != std::string::npos)
    return "a very small input feature size was detected";
  return "TetGen crashed (the surface is probably invalid: self-intersecting or not a PLC)";
}

std::string tail_lines(const std::string& text, size_t count) {
  std::vector<std::string> lines;
  std::istringstream is(text);
  for (std::string line; std::getline(is, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  std::string out;
  for (size_t i = lines.size() > count ? lines.size() - count : 0; i < lines.size(); ++i)
    out += (out.empty() ? "" : " | ") + lines[i];
  return out;
}

bool write_all(int fd, const void* data, size_t bytes) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd, p, bytes);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    bytes -= static_cast<size_t>(n);
  }
  return true;
}

bool read_all(int fd, void* data, size_t bytes, off_t& offset) {
  char* p = static_cast<char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::pread(fd, p, bytes, offset);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    offset += n;
    bytes -= static_cast<size_t>(n);
  }
  return true;
}

std::string read_text(std::FILE* f) {
  const int fd = ::fileno(f);
  const off_t size = ::lseek(fd, 0, SEEK_END);
  constexpr off_t kMax = 64 * 1024;
  if (size <= 0) return {};
  off_t start = size > kMax ? size - kMax : 0;
  std::string text(static_cast<size_t>(size - start), '\0');
  if (!read_all(fd, &text[0], text.size(), start)) return {};
  return text;
}

void fill_input(const SurfaceMesh& s, tetgenio& in) {
  in.firstnumber = 0;
  in.numberofpoints = static_cast<int>(s.vertices.rows());
  in.pointlist = new REAL[3 * in.numberofpoints];
  for (int v = 0; v < in.numberofpoints; ++v)
    for (int j = 0; j < 3; ++j) in.pointlist[3 * v + j] = s.vertices(v, j);
  in.numberoffacets = static_cast<int>(s.triangles.rows());
  in.facetlist = new tetgenio::facet[in.numberoffacets];
  in.facetmarkerlist = new int[in.numberoffacets];
  for (int t = 0; t < in.numberoffacets; ++t) {
    tetgenio::facet& f = in.facetlist[t];
    f.numberofholes = 0;
    f.holelist = nullptr;
    f.numberofpolygons = 1;
    f.polygonlist = new tetgenio::polygon[1];
    f.polygonlist[0].numberofvertices = 3;
    f.polygonlist[0].vertexlist = new int[3];
    for (int j = 0; j < 3; ++j) f.polygonlist[0].vertexlist[j] = s.triangles(t, j);
    in.facetmarkerlist[t] = t + 1;  // distinct markers: TetGen never merges two triangles
  }
}

// Child side: mesh, write header + arrays to `fd`. Never returns.
[[noreturn]] void child_main(const SurfaceMesh& surface, const VolumeOptions& o, int fd) {
  Header h;
  tetgenio in, out;
  try {
    fill_input(surface, in);
    tetgenbehavior b;
    std::string sw = tetgen_switches(o);
    std::vector<char> buf(sw.begin(), sw.end());
    buf.push_back('\0');
    if (!b.parse_commandline(buf.data())) throw 10;
    // Exact values (the string carries them only with %g precision).
    if (o.max_volume > 0) b.maxvolume = o.max_volume;
    if (o.radius_edge_ratio > 0) b.minratio = o.radius_edge_ratio;
    if (o.min_dihedral_deg > 0) b.mindihedral = o.min_dihedral_deg;
    b.optlevel = o.optimisation_level;
    tetrahedralize(&b, &in, &out);
    if (out.numberofcorners != 4 || out.numberoftetrahedronattributes < 1 ||
        (out.numberoftetrahedra > 0 && (!out.tetrahedronlist || !out.neighborlist ||
                                        !out.tetrahedronattributelist)))
      throw 2;
    h.points = out.numberofpoints;
    h.tets = out.numberoftetrahedra;
  } catch (int code) {
    h.status = code == 0 ? kOtherException : code;
  } catch (const std::bad_alloc&) {
    h.status = 1;
  } catch (...) {
    h.status = kOtherException;
  }
  bool ok = write_all(fd, &h, sizeof h);
  if (ok && h.status == 0) {
    ok = write_all(fd, out.pointlist, sizeof(REAL) * 3 * h.points) &&
         write_all(fd, out.tetrahedronlist, sizeof(int) * 4 * h.tets) &&
         write_all(fd, out.neighborlist, sizeof(int) * 4 * h.tets);
    const int na = out.numberoftetrahedronattributes;
    std::vector<double> attr(h.tets);
    for (std::int64_t t = 0; t < h.tets; ++t) attr[t] = out.tetrahedronattributelist[na * t];
    ok = ok && write_all(fd, attr.data(), sizeof(double) * attr.size());
  }
  ::_exit(ok ? 0 : 3);  // no atexit handlers, no stdio flush of the parent's buffers
}

// Waits for the child; at options' deadline it is killed and a time-limit error thrown.
int wait_for_child(pid_t pid, const Deadline& deadline) {
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, deadline.limit_seconds > 0 ? WNOHANG : 0);
    if (done == pid) return status;
    if (done < 0 && errno != EINTR) fail(std::string("waitpid failed: ") + std::strerror(errno));
    if (done == 0 && expired(deadline)) {
      ::kill(pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      throw time_limit_error(deadline, Stage::volume, "TetGen killed");
    }
    if (done == 0) ::usleep(10000);
  }
}

struct TempFile {
  std::FILE* f = std::tmpfile();
  ~TempFile() {
    if (f) std::fclose(f);
  }
};

}  // namespace

TetgenOutput run_tetgen(const SurfaceMesh& surface, const VolumeOptions& options) {
  TempFile result, printed;
  if (!result.f || !printed.f) fail("cannot create a temporary file for TetGen");
  std::fflush(stdout);  // nothing of the parent's stdout buffer must reach the child
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) fail(std::string("cannot fork the TetGen process: ") + std::strerror(errno));
  if (pid == 0) {
    const int log_fd = ::fileno(printed.f);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    std::setvbuf(stdout, nullptr, _IONBF, 0);  // keep TetGen's last words even if it crashes
    child_main(surface, options, ::fileno(result.f));
  }
  const int status = wait_for_child(pid, options.deadline);
  TetgenOutput o;
  o.printed = read_text(printed.f);
  const std::string tail = tail_lines(o.printed, 3);
  const std::string said = tail.empty() ? "" : " [TetGen: " + tail + "]";
  if (WIFSIGNALED(status))
    fail(diagnose(o.printed) + " (TetGen process killed by signal " +
         std::to_string(WTERMSIG(status)) + ")" + said);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    fail("TetGen process exited with status " + std::to_string(WEXITSTATUS(status)) + said);

  const int fd = ::fileno(result.f);
  off_t at = 0;
  Header h, expect;
  if (!read_all(fd, &h, sizeof h, at) || h.magic != expect.magic)
    fail("TetGen process returned no result" + said);
  if (h.status != 0) fail(std::string(reason(h.status)) + said);
  o.points.resize(h.points, 3);
  o.tets.resize(h.tets, 4);
  o.neighbors.resize(h.tets, 4);
  o.attributes.resize(h.tets);
  if (!read_all(fd, o.points.data(), sizeof(double) * 3 * h.points, at) ||
      !read_all(fd, o.tets.data(), sizeof(int) * 4 * h.tets, at) ||
      !read_all(fd, o.neighbors.data(), sizeof(int) * 4 * h.tets, at) ||
      !read_all(fd, o.attributes.data(), sizeof(double) * h.tets, at))
    fail("TetGen process returned a truncated result");
  return o;
}

}  // namespace curvemesh
