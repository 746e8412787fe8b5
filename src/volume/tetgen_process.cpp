#include "volume/tetgen_process.h"

#include <spawn.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <vector>

#include "curvemesh/core/deadline.h"
#include "curvemesh/core/error.h"
#include "volume/tetgen_protocol.h"

extern char** environ;

namespace curvemesh {
namespace {

namespace tp = tetgen_protocol;

[[noreturn]] void fail(const std::string& message) {
  throw Error(Stage::volume, ExitCode::meshing, "volume meshing: " + message);
}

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

std::string read_text(std::FILE* f) {
  const int fd = ::fileno(f);
  const off_t size = ::lseek(fd, 0, SEEK_END);
  constexpr off_t kMax = 64 * 1024;
  if (size <= 0) return {};
  off_t start = size > kMax ? size - kMax : 0;
  std::string text(static_cast<size_t>(size - start), '\0');
  if (!tp::read_all(fd, &text[0], text.size(), start)) return {};
  return text;
}

bool write_input(const SurfaceMesh& s, const VolumeOptions& o, int fd) {
  tp::InputHeader h;
  h.points = s.vertices.rows();
  h.triangles = s.triangles.rows();
  const std::string sw = tetgen_switches(o);
  h.switches_length = static_cast<std::int64_t>(sw.size());
  h.max_volume = o.max_volume;
  h.radius_edge_ratio = o.radius_edge_ratio;
  h.min_dihedral_deg = o.min_dihedral_deg;
  h.optimisation_level = o.optimisation_level;
  return tp::write_all(fd, &h, sizeof h) && tp::write_all(fd, sw.data(), sw.size()) &&  // row-major arrays
         tp::write_all(fd, s.vertices.data(), sizeof(double) * s.vertices.size()) &&
         tp::write_all(fd, s.triangles.data(), sizeof(int) * s.triangles.size());
}

bool executable(const std::filesystem::path& path) { return ::access(path.c_str(), X_OK) == 0; }

// The helper executable (VolumeOptions::tetgen_helper): a given one must exist; otherwise the first
// found of next to the running binary, the install layout relative to it (bin/ -> libexec/curvemesh/,
// so a relocated install works), the configured install prefix (programs linking the installed
// library), this build tree's (programs linking it from outside its bin/).
std::string helper_path(const VolumeOptions& options) {
  if (!options.tetgen_helper.empty()) {
    if (!executable(options.tetgen_helper)) fail("the TetGen helper " + options.tetgen_helper + " is not an executable");
    return options.tetgen_helper;
  }
  std::vector<std::filesystem::path> candidates;
  char exe[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    const std::filesystem::path dir = std::filesystem::path(std::string(exe, n)).parent_path();
    candidates.push_back(dir / "curvemesh-tetgen");
    candidates.push_back((dir / CURVEMESH_TETGEN_FROM_BIN / "curvemesh-tetgen").lexically_normal());
  }
  const std::filesystem::path installed = CURVEMESH_TETGEN_INSTALLED;
  candidates.push_back(installed);
  candidates.push_back(CURVEMESH_TETGEN_HELPER);
  for (const auto& path : candidates)
    if (executable(path)) return path.string();
  fail("no curvemesh-tetgen next to the program, in " CURVEMESH_TETGEN_FROM_BIN " from it, at " + installed.string() +
       " or in this build (set VolumeOptions::tetgen_helper)");
}

// posix_spawn, not fork: after fork() a multi-threaded parent's child may only make
// async-signal-safe calls, which TetGen does not. stdin = input, stdout/stderr = log, fd 3 = result.
pid_t spawn_helper(const std::string& path, int input_fd, int log_fd, int result_fd) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, input_fd, STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log_fd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log_fd, STDERR_FILENO);
  posix_spawn_file_actions_adddup2(&actions, result_fd, tp::kResultFd);
  std::string arg0 = path;
  char* argv[] = {&arg0[0], nullptr};
  pid_t pid = -1;
  const int err = ::posix_spawn(&pid, path.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (err != 0) fail("cannot start the TetGen helper " + path + ": " + std::strerror(err));
  return pid;
}

struct TempFile {
  std::FILE* f = std::tmpfile();
  ~TempFile() {
    if (f) std::fclose(f);
  }
};

// Waits for the helper; at options' deadline it is killed and a time-limit error thrown.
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

}  // namespace

TetgenOutput run_tetgen(const SurfaceMesh& surface, const VolumeOptions& options) {
  TempFile input, result, printed;
  if (!input.f || !result.f || !printed.f) fail("cannot create a temporary file for TetGen");
  if (!write_input(surface, options, ::fileno(input.f))) fail("cannot write TetGen's input file");
  TetgenOutput o;
  o.helper = helper_path(options);
  const pid_t pid = spawn_helper(o.helper, ::fileno(input.f), ::fileno(printed.f), ::fileno(result.f));
  const int status = wait_for_child(pid, options.deadline);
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
  tp::ResultHeader h, expect;
  if (!tp::read_all(fd, &h, sizeof h, at) || h.magic != expect.magic)
    fail("TetGen process returned no result" + said);
  if (h.status != 0) fail(std::string(reason(h.status)) + said);
  o.points.resize(h.points, 3);
  o.tets.resize(h.tets, 4);
  o.neighbors.resize(h.tets, 4);
  o.attributes.resize(h.tets);
  if (!tp::read_all(fd, o.points.data(), sizeof(double) * 3 * h.points, at) ||
      !tp::read_all(fd, o.tets.data(), sizeof(int) * 4 * h.tets, at) ||
      !tp::read_all(fd, o.neighbors.data(), sizeof(int) * 4 * h.tets, at) ||
      !tp::read_all(fd, o.attributes.data(), sizeof(double) * h.tets, at))
    fail("TetGen process returned a truncated result");
  return o;
}

}  // namespace curvemesh
