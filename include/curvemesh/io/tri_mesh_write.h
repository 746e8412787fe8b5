// Writers of curved P2 triangle meshes (core/tri_mesh.h): --surface-only and 2D domains.
// The format follows the extension, as write_mesh's (io/write_mesh.h):
//   .msh  Gmsh MSH 4.1 or 2.2, ASCII or binary (write_msh): triangles type 9 on their CAD face's
//         entity (a 2D boundary layer's on its own, group "boundary_layer"), the mesh edges on CAD
//         edges as type 8 lines on the curve's entity; physical groups face_<id> (dim 2) and
//         edge_<id> (dim 1). MSH 4.1 node blocks: the triangles' entities.
//   .vtu  VTK_QUADRATIC_TRIANGLE cells, cell data cad_face (write_vtu)
//   .mesh Medit TrianglesP2 with Order 2 and TrianglesP2Ordering (write_medit)
//   .unv  descriptor 92 (write_unv)
//   .inp  *ELEMENT TYPE=S6 (a surface) or CPE6 / CPS6 (a planar mesh), ELSET face_<id> (and
//         boundary_layer); NSET
//         face_<id> and edge_<id>. Plane elements must lie in a plane z = constant and are written
//         counter-clockwise seen from +z (CalculiX's convention), else Error(io, usage).
// Node orders: io/node_ordering.h. Writes atomically; Error(io, input) if the file cannot be written.
#pragma once

#include <string>

#include "curvemesh/core/tri_mesh.h"
#include "curvemesh/io/msh.h"

namespace curvemesh::io {

struct TriWriteOptions {
  MshVersion msh_version = MshVersion::v41;
  bool binary = false;                       // binary MSH
  bool plane_stress = false;                 // planar .inp: CPS6 instead of CPE6
  double scale = 1;                          // every coordinate is multiplied by it
};

void write_tri_mesh(const std::string& path, const QuadraticTriMesh& mesh, const TriWriteOptions& options = {});

}  // namespace curvemesh::io
