// pipeline, private: the pieces of classify_input_mesh (classify_faces.cpp, classify_mesh.cpp).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/error.h"
#include "curvemesh/core/mesh.h"
#include "curvemesh/pipeline/pipeline.h"

namespace curvemesh::pipeline_detail {

/// A distance of a node to the CAD counts as "on it" up to kNodeTolerance x the node's local edge
/// length, or to a face up to kCadToleranceFactor x the face's OpenCASCADE tolerance (the edges'
/// 3D curves, where Gmsh puts its nodes, may stray that far from the surface: crankshaft_fillets,
/// 0.008 in); a triangle's centroid (or an edge's midpoint) up to kCentroidTolerance x its longest
/// edge (the sagitta of a straight facet on a curved face).
inline constexpr double kNodeTolerance = 0.1;
inline constexpr double kCadToleranceFactor = 2;
inline constexpr double kCentroidTolerance = 0.5;

/// The faces of the tets that bound a group of the input: faces of one tet, and faces between tets
/// of different groups. Each is oriented out of `inside` (a tet); `outside` is -1 for an outer face.
struct CandidateFaces {
  Tris tris;
  std::vector<int> inside, outside;
};
CandidateFaces candidate_faces(const Tets& tets, const Tags& group);

/// Per vertex: the mean length of the candidate faces' edges at it (0 off them).
std::vector<double> local_edge_length(const Points& nodes, const Tris& tris);

/// The CAD face of each candidate face (0: none), and the parameters of its centroid's projection.
struct FaceClassification {
  std::vector<int> face;                    // 0 where none fits: `nearest` is the nearest CAD face
  std::vector<int> nearest;
  std::vector<double> misfit;               // distance to `nearest` over the tolerance (<= 1: fits)
  std::vector<Eigen::Vector2d> centroid_uv;
  std::vector<char> by_tag;
};
/// `hint[f]` (0: none) is tried first (a Gmsh entity tag), and kept when it fits and every other
/// triangle of that tag fits it too; else every face whose box holds the triangle, the nearest
/// that fits.
FaceClassification classify_faces(const CadModel& cad, const Points& nodes, const Tris& tris,
                                  const std::vector<double>& h, const std::vector<int>& hint, int threads);
/// Throws Error(volume, input) naming how many of the triangles with `needed` set have no CAD
/// face, and where.
void check_classified(const CadModel& cad, const Points& nodes, const Tris& tris, const FaceClassification& faces,
                      const std::vector<char>& needed);

/// The boundary of the mesh: triangles oriented out of face_solids(face)[0], with their CAD face
/// and their row among the candidate faces.
struct Boundary {
  Tris tris;
  Tags face;
  std::vector<int> candidate;
};

/// Fills mesh->curve_segments / segment_curve (the boundary edges on CAD edges: between two CAD
/// faces, or on a seam), mesh->vertex_on, and mesh->vertices: `nodes` with every boundary node
/// moved onto its CAD vertex, edge or face (interior nodes dim 3 in their tet's solid). Needs
/// mesh->tets and tet_region. Throws Error(volume, input) where the boundary does not fit the
/// CAD's edges and vertices, or when the moved nodes invert a tet.
void classify_curves_and_nodes(const CadModel& cad, const Points& nodes, const Boundary& b,
                               const std::vector<double>& h, int threads, TetMesh* mesh, InputMeshReport* report);

/// Throws Error(volume, input) when the mesh's bounding box is not the CAD's (another unit).
void check_units(const CadModel& cad, const Points& nodes);

/// "(x, y, z)" of a point, for messages.
std::string point_text(const Eigen::Vector3d& p);

/// Node v of `nodes` as a column vector.
inline Eigen::Vector3d node(const Points& nodes, int v) { return nodes.row(v).transpose(); }

/// Throws the classification's error: the mesh does not fit the CAD (exit 3).
[[noreturn]] inline void reject(const std::string& message) { throw Error(Stage::volume, ExitCode::input, message); }

}  // namespace curvemesh::pipeline_detail
