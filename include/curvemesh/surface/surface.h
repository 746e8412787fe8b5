// surface: one conforming, closed, watertight triangulation of all faces of a CadModel.
//
// Method: every CAD edge is discretised once (shared by its faces, so the faces conform by
// construction); every face is triangulated in its (u,v) domain (CGAL constrained Delaunay with
// the edge polylines as constraints), then remeshed isotropically in 3D while every vertex stays
// on the surface through its (u,v) (split / collapse / flip / tangential relaxation; the
// parametric triangulation is kept valid, so the face stays embedded). Faces are glued by CAD
// ids into a SurfaceMesh (core/mesh.h) whose vertices are exactly on their CAD entity.
#pragma once

#include <vector>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/deadline.h"
#include "curvemesh/core/log.h"
#include "curvemesh/core/mesh.h"

namespace curvemesh {

/// A local size bound: near `x` the mesh size is at most h + gradation * |point - x|.
struct SizePoint {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  double h = 0;
};

/// Sizing of the surface mesh. Lengths are in model units.
struct SurfaceOptions {
  /// Target edge length (required > 0).
  double size = 0;
  /// Lower bound of the curvature refinement; 0 means size / 20.
  /// CAD edges shorter than this are still meshed with one segment of their own length.
  double min_size = 0;
  /// Curvature refinement: a circle of radius r gets at least this many segments, i.e. the local
  /// size is <= 2*pi*r/N, with r = 1 / (max principal curvature) of faces and of edge curves.
  /// 0 disables curvature refinement.
  int segments_per_circle = 8;
  /// Growth of the size away from small features: h(x) <= h(y) + gradation * |x - y|.
  double gradation = 0.35;
  /// Local refinement (h > 0 each; min_size does not apply to them). The pipeline adds one where
  /// the curving had to hold a boundary edge back (a folded face corner).
  std::vector<SizePoint> size_points;
  /// Isotropic remeshing of every face after the parametric start triangulation.
  bool remesh = true;
  /// Iterations of split / collapse / flip / relax.
  int remesh_iterations = 5;
  /// Checked per face refinement round and remeshing iteration: Error(surface, meshing) once passed.
  Deadline deadline;
  /// Faces are meshed in parallel on this many threads (0: all cores); the mesh does not depend on it.
  int threads = 0;
};

/// Meshes every face of `model`. Output contract (see core/mesh.h): closed, conforming; vertex_on
/// gives dim 0 (CAD vertex), dim 1 (CAD edge, param(0) = curve parameter) or dim 2 (face,
/// param = (u,v)); triangles are tagged with their CAD face id and oriented along
/// face_normal() (out of face_solids(face)[0]); curve_segments lists every mesh edge on a CAD
/// edge. Deterministic. Throws Error(Stage::surface, ExitCode::usage) for size <= 0 and
/// Error(Stage::surface, ExitCode::meshing) when a face cannot be meshed (message names it).
SurfaceMesh mesh_surface(const CadModel& model, const SurfaceOptions& options, const Log& log);

/// Shape and distance measures of a surface mesh.
struct SurfaceQuality {
  int triangles = 0;
  double min_angle_deg = 0;        // smallest triangle angle
  double pct_below_20deg = 0;      // % of triangles whose smallest angle is < 20 degrees
  double pct_below_10deg = 0;      // % of triangles whose smallest angle is < 10 degrees
  double max_angle_deg = 0;        // largest triangle angle
  double min_edge = 0, max_edge = 0;
  /// Largest distance of a vertex to its CAD entity (model units); -1 when no model was given.
  double max_vertex_distance = -1;
  int worst_triangle = -1;         // index of the triangle with the smallest angle
  int farthest_vertex = -1;        // index of the vertex farthest from its CAD entity
};

/// Measures `mesh`; when `model` is given, projects every vertex on its CAD entity
/// (vertex_on) to compute max_vertex_distance.
SurfaceQuality surface_quality(const SurfaceMesh& mesh, const CadModel* model);

/// Triangles of `mesh` that intersect another triangle of the same solid's boundary (other than
/// at their shared vertices and edges; CGAL's self_intersections on each solid's closed shell),
/// increasing. TetGen cannot mesh such a surface (seen: periodic_bspline.step at >= 0.08 x its
/// diagonal).
std::vector<int> self_intersecting_triangles(const SurfaceMesh& mesh, const CadModel& model);

}  // namespace curvemesh
