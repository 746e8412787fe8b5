// Test support for the tests that run real consumers of our files: FreeCAD's freecadcmd and
// CalculiX's ccx. Both are optional test dependencies (scripts/install-deps.sh --test); tests
// skip when they are missing.
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "cli_support.h"

namespace curvemesh::testing {

/// A fresh empty directory for one test process (name + pid), under the system temp folder.
inline std::string fresh_temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("curvemesh_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

/// Whether `program` is on PATH.
inline bool have_program(const std::string& program) {
  return run_command("command -v " + shell_quote(program) + " >/dev/null").exit_code == 0;
}

/// `env` prefix that keeps FreeCAD's config, cache and temp files inside `dir`/home (FreeCAD
/// writes its config files on exit).
inline std::string freecad_env(const std::string& dir) {
  const std::string home = dir + "/home";
  std::filesystem::create_directories(home + "/tmp");
  const std::string q = shell_quote(home);
  return "env HOME=" + q + " XDG_CONFIG_HOME=" + q + " XDG_DATA_HOME=" + q + " XDG_CACHE_HOME=" + q +
         " TMPDIR=" + shell_quote(home + "/tmp") + " ";
}

/// Runs Python `script` inside freecadcmd (as `freecadcmd -c`, so an uncaught exception gives
/// exit code 1) with the working directory `dir`. Output: stdout and stderr merged.
/// `env` (VAR=value ..., quoted) is added to the environment.
inline CommandResult run_freecad_with(const std::string& dir, const std::string& env, const std::string& script) {
  const std::string path = dir + "/freecad_script.py";
  { std::ofstream(path) << script; }
  return run_command("cd " + shell_quote(dir) + " && " + freecad_env(dir) + env + " freecadcmd -c " +
                     shell_quote("exec(open(" + std::string("'") + path + "').read())"));
}
inline CommandResult run_freecad(const std::string& dir, const std::string& script) {
  return run_freecad_with(dir, "", script);
}

/// What follows `marker` on each line of `output` that holds it (FreeCAD's progress output
/// has no final newline, so a script's printed line may not start at a line start).
inline std::vector<std::string> tagged_lines(const std::string& output, const std::string& marker) {
  std::vector<std::string> lines;
  std::istringstream in(output);
  std::string line;
  while (std::getline(in, line)) {
    const auto at = line.find(marker);
    if (at != std::string::npos) lines.push_back(line.substr(at + marker.size()));
  }
  return lines;
}

/// A tagged line's whitespace-separated fields: the key and its values.
struct KeyValues {
  std::string key;
  std::vector<std::string> values;
};
inline KeyValues split_fields(const std::string& line) {
  KeyValues fields;
  std::istringstream in(line);
  in >> fields.key;
  std::string value;
  while (in >> value) fields.values.push_back(value);
  return fields;
}

/// Runs CalculiX on `dir`/`job`.inp (one thread); output merged.
inline CommandResult run_ccx(const std::string& dir, const std::string& job) {
  return run_command("cd " + shell_quote(dir) + " && env OMP_NUM_THREADS=1 CCX_NPROC_EQUATION_SOLVER=1 ccx -i " +
                     shell_quote(job));
}

/// Nodal displacements read from a ccx .dat file (*NODE PRINT ... U): one {node, ux, uy, uz}
/// per line of every "displacements" block.
struct NodeDisplacement {
  int node = 0;
  double u[3] = {0, 0, 0};
};
inline std::vector<NodeDisplacement> read_ccx_displacements(const std::string& dat_path) {
  std::vector<NodeDisplacement> result;
  std::ifstream in(dat_path);
  std::string line;
  bool in_block = false;
  while (std::getline(in, line)) {
    if (line.find("displacements") != std::string::npos) {
      in_block = true;
      continue;
    }
    if (!in_block) continue;
    std::istringstream fields(line);
    NodeDisplacement d;
    if (fields >> d.node >> d.u[0] >> d.u[1] >> d.u[2]) {
      result.push_back(d);
    } else if (!result.empty() && line.find_first_not_of(" \t\r") != std::string::npos) {
      in_block = false;  // the next block's header
    }
  }
  return result;
}

/// Lower-cased copy, for case-insensitive searches in solver output.
inline std::string lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

}  // namespace curvemesh::testing
