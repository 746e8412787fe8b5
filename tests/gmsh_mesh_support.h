// Test support: linear meshes made by the Gmsh CLI (Debian's gmsh) from STEP files or .geo text,
// for the tests of curving a mesh made elsewhere (--mesh). Tests skip when gmsh is absent.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_support.h"

namespace curvemesh::testing {

inline const std::string kGmshBinary = "/usr/bin/gmsh";

inline bool have_gmsh() { return std::filesystem::exists(kGmshBinary); }

/// A fresh directory under the build tree for one test.
inline std::string gmsh_work_dir(const std::string& name) {
  const auto dir = std::filesystem::path(CURVEMESH_BINARY_DIR) / "test_input_mesh" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

/// Writes `text` to `path`.
inline void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

/// A .geo that merges `step` and fragments its solids (Gmsh meshes touching solids conformally only
/// then), in Gmsh's `unit` ("MM", "M", ...: the STEP file's own, so that the mesh is in the CAD's unit).
inline std::string fragment_geo(const std::string& step, const std::string& unit = "MM") {
  return "SetFactory(\"OpenCASCADE\");\nGeometry.OCCTargetUnit = \"" + unit + "\";\nMerge \"" + step +
         "\";\nCoherence;\n";
}

/// Gmsh's 3D linear mesh of `source` (a STEP or .geo file) as `out`; `format` is Gmsh's -format
/// (msh22, msh41, mesh). One thread and a fixed seed: the same mesh each time.
inline CommandResult gmsh_linear(const std::string& source, const std::string& out, const std::string& format,
                                 bool binary = false, const std::string& extra = "") {
  return run_command(kGmshBinary + " " + shell_quote(source) + " -3 -nt 1 -v 1 -format " + format +
                     (binary ? " -bin" : "") + " -setnumber Mesh.RandomSeed 1 " + extra + " -o " + shell_quote(out));
}

inline const std::string kPython = "/usr/bin/python3";

/// Whether Debian's python3 has Gmsh's module (python3-gmsh), for gmsh_boundary_layer.
inline bool have_python_gmsh() { return run_command(kPython + " -c 'import gmsh'").exit_code == 0; }

/// Gmsh's own linear boundary-layer mesh of `cad` as `out` (bench/gmsh_boundary_layer.py: Gmsh's 2D
/// BoundaryLayer field on the section of the box wall `wall` around the CAD faces `faces` ("6,7,8"),
/// 10 layers from `first` at ratio 1.2, extruded across the box in `span_layers` layers of tets),
/// in Gmsh's `unit`, on one thread.
inline CommandResult gmsh_boundary_layer(const std::string& cad, int wall, const std::string& faces, double first,
                                         int span_layers, double size, double per_circle, const std::string& unit,
                                         const std::string& out) {
  std::ostringstream command;
  command.precision(17);
  command << kPython << " " << shell_quote(std::string(CURVEMESH_SOURCE_DIR) + "/bench/gmsh_boundary_layer.py") << " "
          << shell_quote(cad) << " " << wall << " " << faces << " " << first << " " << span_layers << " " << size << " "
          << per_circle << " " << unit << " 1 " << shell_quote(out) << " -";
  return run_command(command.str());
}

}  // namespace curvemesh::testing
