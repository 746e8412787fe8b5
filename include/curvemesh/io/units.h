// The length unit of a written mesh (--units): the CAD file's own unit, or a conversion to mm, m
// or in, as Gmsh converts every model to mm.
#pragma once

#include <string>
#include <vector>

namespace curvemesh::io {

struct MeshUnit {
  std::string name;             // unit of the written coordinates, e.g. "mm"
  double scale_from_file = 1;   // written coordinate = file coordinate * scale_from_file
};

/// The names `requested` may take: "file" (no conversion), "mm", "m", "in".
std::vector<std::string> mesh_unit_names();

/// The unit a mesh is written in when `requested` is asked for, for a CAD file whose unit is
/// `file_unit`, of `file_unit_in_meters` m (CadInfo::units, unit_in_meters). The same unit as the
/// file's gives a scale of exactly 1. Throws Error(Stage::cli, ExitCode::usage) for another name.
MeshUnit mesh_unit(const std::string& requested, const std::string& file_unit, double file_unit_in_meters);

}  // namespace curvemesh::io
