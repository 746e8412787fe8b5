#include "curvemesh/io/write_mesh.h"

#include <algorithm>
#include <cctype>

#include "curvemesh/core/error.h"
#include "curvemesh/core/file_name.h"
#include "curvemesh/io/formats.h"

namespace curvemesh::io {
namespace {

}  // namespace

std::vector<std::string> supported_extensions() { return {".msh", ".vtu", ".inp", ".unv", ".mesh"}; }

void write_mesh(const std::string& path, const VolumeMeshData& mesh, const WriteOptions& options) {
  if (options.scale != 1) {
    VolumeMeshData scaled = mesh;
    scaled.nodes *= options.scale;
    WriteOptions unscaled = options;
    unscaled.scale = 1;
    write_mesh(path, scaled, unscaled);
    return;
  }
  const std::string ext = lower_extension(path);
  CURVEMESH_VERIFY(mesh.tet_partition.size() == 0 || ext == ".msh" || ext == ".vtu", Stage::io, ExitCode::usage,
                   "a partitioned mesh is written as .msh or .vtu only, not " << (ext.empty() ? path : ext));
  if (ext == ".msh") {
    write_msh(path, mesh, options.msh);
  } else if (ext == ".vtu") {
    write_vtu(path, mesh);
  } else if (ext == ".inp") {
    write_abaqus(path, mesh);
  } else if (ext == ".unv") {
    write_unv(path, mesh);
  } else if (ext == ".mesh") {
    write_medit(path, mesh);
  } else {
    std::string list;
    for (const auto& e : supported_extensions()) list += (list.empty() ? "" : " ") + e;
    throw Error(Stage::io, ExitCode::usage,
                "unknown output format '" + (ext.empty() ? std::string("(no extension)") : ext) +
                    "' for " + path + "; supported: " + list);
  }
}

void write_mesh(const std::string& path, const QuadraticTetMesh& mesh, const WriteOptions& options) {
  write_mesh(path, to_volume_mesh_data(mesh), options);
}

void write_mesh(const std::string& path, const TetMesh& mesh, const WriteOptions& options) {
  write_mesh(path, to_volume_mesh_data(mesh), options);
}

}  // namespace curvemesh::io
