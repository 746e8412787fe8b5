// One entry point for writing a tet mesh: the format follows the file extension.
#pragma once

#include <string>
#include <vector>

#include "curvemesh/core/mesh.h"
#include "curvemesh/io/msh.h"
#include "curvemesh/io/volume_mesh_data.h"

namespace curvemesh::io {

struct WriteOptions {
  /// For .msh only: version 4.1 (default) or 2.2, ASCII (default) or binary.
  MshWriteOptions msh;
  /// Every coordinate is multiplied by it (a unit conversion, see units.h).
  double scale = 1;
};

/// Extensions write_mesh accepts, with the dot, lower case: .msh .vtu .inp .unv .mesh
std::vector<std::string> supported_extensions();

/// Writes `mesh` to `path` in the format of its extension (case-insensitive):
///   .msh  Gmsh MSH (options.msh)       .vtu  VTK XML unstructured grid
///   .inp  Abaqus / CalculiX (C3D10)    .unv  I-DEAS universal
///   .mesh Medit (P2 per the paper's Appendix A + libMeshb keywords)
/// A partitioned mesh (mesh.tet_partition) goes to .msh or .vtu only.
/// Throws Error(Stage::io, ExitCode::usage) for any other extension, or a partitioned mesh in
/// another format (nothing is written),
/// Error(Stage::io, ExitCode::input) if the file cannot be written (no file is left).
void write_mesh(const std::string& path, const VolumeMeshData& mesh, const WriteOptions& options = {});
void write_mesh(const std::string& path, const QuadraticTetMesh& mesh, const WriteOptions& options = {});
void write_mesh(const std::string& path, const TetMesh& mesh, const WriteOptions& options = {});

}  // namespace curvemesh::io
