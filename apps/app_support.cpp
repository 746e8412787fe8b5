#include "app_support.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/core/file_name.h"
#include "curvemesh/io/atomic_file.h"

extern char** environ;

namespace curvemesh::app {

void check_writable(const std::string& path, const char* what) {
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec) || ::access(dir.c_str(), W_OK) != 0)
    throw Error(Stage::cli, ExitCode::input,
                std::string("cannot write ") + what + " '" + path + "': directory '" + dir.string() +
                    "' does not exist or is not writable");
  if (std::filesystem::is_directory(path, ec))
    throw Error(Stage::cli, ExitCode::input, std::string("cannot write ") + what + " '" + path + "': it is a directory");
}

std::string find_program(const std::string& name) {
  const char* path = std::getenv("PATH");
  const std::string dirs = path ? path : "/usr/bin:/bin";
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string candidate = (end > start ? dirs.substr(start, end - start) : ".") + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return "";
}

std::string check_plot_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".svg" && ext != ".png")
    throw Error(Stage::cli, ExitCode::usage, "--plot '" + path + "': use a .svg or .png file");
  if (ext == ".svg") return "";
  const std::string converter = find_program("rsvg-convert");
  if (converter.empty())
    throw Error(Stage::cli, ExitCode::usage,
                "--plot " + path + ": PNG output needs rsvg-convert (Debian package librsvg2-bin); "
                "use a .svg file or install it");
  return converter;
}

namespace {

// SVG -> PNG through rsvg-convert; the PNG appears atomically at `path`.
void write_png(const std::string& path, const std::string& svg, const std::string& converter) {
  const std::filesystem::path tmp = std::filesystem::temp_directory_path();
  std::string svg_path = (tmp / "curvemesh-plot-XXXXXX.svg").string();
  const int fd = ::mkstemps(svg_path.data(), 4);
  if (fd < 0) throw Error(Stage::io, ExitCode::input, "cannot create a temporary SVG in " + tmp.string());
  ::close(fd);
  const std::string png_path = svg_path.substr(0, svg_path.size() - 4) + ".png";
  struct Cleanup {
    std::string a, b;
    ~Cleanup() { std::remove(a.c_str()), std::remove(b.c_str()); }
  } cleanup{svg_path, png_path};
  io::write_file_atomically(svg_path, [&](io::AtomicFile& f) { f.write(svg); });
  std::vector<std::string> args{converter, "-f", "png", "-o", png_path, svg_path};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  int status = 0;
  if (::posix_spawn(&pid, converter.c_str(), nullptr, nullptr, argv.data(), environ) != 0 ||
      ::waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw Error(Stage::io, ExitCode::input, "rsvg-convert failed to write the PNG for '" + path + "'");
  std::ifstream in(png_path, std::ios::binary);
  const std::string png((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (png.size() < 8) throw Error(Stage::io, ExitCode::input, "rsvg-convert wrote no PNG");
  io::write_file_atomically(path, [&](io::AtomicFile& f) { f.write(png); });
}

}  // namespace

void write_plot(const std::string& path, const std::string& svg, const std::string& converter) {
  if (converter.empty())
    io::write_file_atomically(path, [&](io::AtomicFile& f) { f.write(svg); });
  else
    write_png(path, svg, converter);
}

}  // namespace curvemesh::app
