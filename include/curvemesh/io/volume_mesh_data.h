// The plain mesh data every writer of curvemesh_io takes and every reader returns.
// TetMesh and QuadraticTetMesh (core/mesh.h) convert to and from it, so each format has one
// implementation for both orders.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <string>

#include "curvemesh/core/mesh.h"

namespace curvemesh::io {

/// The highest order validate() accepts (Gmsh types 30 / 23, VTK Lagrange, libMeshb's P4 keywords).
inline constexpr int kMaxWriteOrder = 4;

/// Row-major index matrix with 3, 4, 6 or 10 columns (read_msh: also 10, 15 / 20, 35 at orders 3, 4).
using IndexMatrix = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A linear or quadratic tet mesh with its CAD tags, nodes in the internal order (core/mesh.h).
struct VolumeMeshData {
  int order = 1;            // 1: 4-node tets, 3-node triangles; 2: 10-node tets, 6-node triangles;
                            // 3, 4: 20/35-node tets, 10/15-node triangles (read_msh; written as .msh,
                            // .vtu and .mesh; .inp and .unv refuse them; the conversions to
                            // TetMesh / QuadraticTetMesh take orders 1 and 2)
  Points nodes;             // #N by 3 (P2: Lagrange points)
  IndexMatrix tets;         // #T by 4 (order 1) or 10 (order 2), 0-based into nodes
  Tags tet_region;          // #T, 1-based solid (region) id
  IndexMatrix triangles;    // #F by 3 or 6, boundary/interface triangles
  Tags triangle_face;       // #F, 1-based CAD face id
  /// Optional per-node classification (#N each, or both empty): dim 0..3 and 1-based entity id.
  /// Readers fill it from MSH 4.1 node blocks; writers do not need it.
  Tags node_dim;
  Tags node_entity;
  /// Optional (#T or empty): the tet's partition 1..P (io/partition.h). The .msh and .vtu writers
  /// write it (boundary triangles take their tet's); the other writers refuse a partitioned mesh.
  Tags tet_partition;
  /// Optional group names by tag (a mesh read with --mesh keeps its physical names, the boundary
  /// layer's region is "boundary_layer"); a tag without a name is written as solid_<tag> /
  /// face_<tag> (group_name).
  std::map<int, std::string> region_names, face_names;
  /// Optional (#S by order + 1, ends then the inner nodes as Gmsh's lines; or empty): mesh edges on
  /// CAD edges, each with its CAD edge in line_curve. Only the .msh writer writes them (group
  /// edge_<id>); a partitioned mesh has none.
  IndexMatrix lines;
  Tags line_curve;

  int nodes_per_tet() const { return (order + 1) * (order + 2) * (order + 3) / 6; }
  int nodes_per_triangle() const { return (order + 1) * (order + 2) / 2; }
};

/// Linear volume elements other than tets, as a reader found them (0-based node indices).
/// Prisms: triangle 0 1 2, then 3 4 5 with node i + 3 joined to node i (Gmsh and Medit order);
/// pyramids: quadrilateral 0 1 2 3, then the apex 4. Region tags as VolumeMeshData::tet_region.
struct MixedVolumeElements {
  IndexMatrix prisms = IndexMatrix(0, 6);
  Tags prism_region, prism_entity;      // entity: Gmsh's elementary tag (Medit: the ref)
  IndexMatrix pyramids = IndexMatrix(0, 5);
  Tags pyramid_region, pyramid_entity;
  std::size_t other = 0;  // hexahedra and high-order non-tet volume elements (not kept)
};

/// Copies a linear mesh (order 1). Node classification comes from vertex_on.dim/entity.
VolumeMeshData to_volume_mesh_data(const TetMesh& mesh);
/// Copies a quadratic mesh (order 2). Node classification comes from node_dim/node_entity.
VolumeMeshData to_volume_mesh_data(const QuadraticTetMesh& mesh);
/// Copies a mesh of order 3 or 4 (mesh.order).
VolumeMeshData to_volume_mesh_data(const HighOrderTetMesh& mesh);

/// Converts back (order must be 2, else Error(io, input)). node_dim/node_entity are copied when
/// present, otherwise derived: nodes of a triangle get (2, its CAD face), others (3, region).
QuadraticTetMesh to_quadratic_tet_mesh(const VolumeMeshData& data);
/// Converts back (order must be 1). Fills vertices, tets, tet_region, boundary_triangles,
/// boundary_face and vertex_on.dim/entity (as above; param zero). Curve segments stay empty.
TetMesh to_tet_mesh(const VolumeMeshData& data);

/// Checks the order (1..kMaxWriteOrder), shapes and index ranges; throws Error(Stage::io, ExitCode::input) naming the defect.
void validate(const VolumeMeshData& data);

/// The name the writers give region (face = false) or CAD-face group `tag`: its entry in
/// region_names / face_names, else solid_<tag> / face_<tag>. identifier = true (Abaqus, UNV):
/// characters other than letters, digits and '_' become '_', and a name that does not start with
/// a letter gets the prefix "g_".
std::string group_name(const VolumeMeshData& data, bool face, int tag, bool identifier = false);

}  // namespace curvemesh::io
