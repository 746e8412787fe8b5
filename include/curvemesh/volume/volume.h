// Volume stage: a linear tetrahedral mesh inside a closed surface mesh (TetGen 1.5, library mode),
// plus small pure helpers on tet meshes (signed volumes, boundary extraction).
//
// The boundary is preserved exactly (TetGen -Y): the output's boundary triangles are the input
// triangles, with the same vertex indices and orientation. This module does not depend on OCCT.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "curvemesh/core/deadline.h"
#include "curvemesh/core/log.h"
#include "curvemesh/core/geometry.h"  // tet_volume, tet_volumes
#include "curvemesh/core/mesh.h"

namespace curvemesh {

/// TetGen controls. Defaults give a quality-bounded Delaunay mesh with no size bound.
struct VolumeOptions {
  /// Upper bound on tet volume (TetGen -a), model units^3; 0 = none. With -Y TetGen enforces it
  /// away from the boundary only: tets touching the surface can stay larger.
  /// The pipeline passes size^3 / (6 sqrt 2), the volume of a regular tet of edge `size`.
  double max_volume = 0;
  /// Radius-edge ratio bound (TetGen -q first value); <= 0 disables it. TetGen's own -q default is
  /// 2.0; 1.414 (sqrt 2) gives better-shaped tets, which helps curving, and still terminates.
  double radius_edge_ratio = 1.414;
  /// Minimum dihedral angle bound in degrees (TetGen -q second value); TetGen's default 0 = none.
  /// TetGen 1.5 may not terminate for values above ~18. Like the ratio bound, it is only enforced
  /// where refinement does not need boundary Steiner points (-Y).
  double min_dihedral_deg = 0;
  /// Mesh optimisation level (TetGen -O), 0..10; TetGen's default 2.
  int optimisation_level = 2;
  /// No Steiner points on the boundary (TetGen -Y). Must stay true for the curving stage, which
  /// relies on the boundary triangles being exactly the surface triangles; false is rejected.
  bool keep_surface = true;
  /// After TetGen, first split_ridge_edges (when split_min_boundary_faces <= 2), then split every
  /// tet still having >= split_min_boundary_faces faces on the boundary (or all 6 edges on boundary
  /// triangles) at its centroid (split_tets_with_boundary_faces). Such a tet, typically at a CAD
  /// ridge or corner, has all (or all but one) of its 10 P2 nodes prescribed by the boundary, so
  /// the curving elasticity cannot help it and it limits θ. The splits leave the boundary and the
  /// surface vertices unchanged.
  bool split_boundary_tets = true;
  int split_min_boundary_faces = 2;  // 1..5 (5: only the all-edges rule)
  /// TetGen's process is killed at this deadline (Error(volume, meshing) naming the time limit).
  Deadline deadline;
  /// The curvemesh-tetgen executable; empty = the first found of: next to the running program, in
  /// libexec/curvemesh/ beside its bin/ (installed apps), the install prefix configured at build
  /// time, this build tree's. A program linking a relocated install sets it from the CMake target
  /// curvemesh::tetgen (examples/).
  std::string tetgen_helper;
};

/// The TetGen switch string used for `options` (for logs; numeric values are set exactly
/// through tetgenbehavior, the string only shows them with %g precision).
std::string tetgen_switches(const VolumeOptions& options);

/// Tetrahedralise the solids bounded by `surface`.
///
/// Inputs:
///  - surface: closed, conforming triangulation of all CAD faces; triangle_face(k) is the 1-based
///    CAD face of triangle k; every vertex must belong to at least one triangle.
///  - face_solids: one entry per CAD face (face f at index f-1): {s} for a face bounding solid s,
///    {s0, s1} for an interface face between solids s0 != s1. Solids are 1-based. Triangles of face
///    f are oriented with their normal pointing out of face_solids[f-1][0] (into s1, if any).
///  Cavities (a shell bounding solid s from the outside, e.g. a spherical void) are left empty.
///
/// Output TetMesh:
///  - vertices: the #Vs surface vertices first, in the input order and bit-identical, then the
///    interior Steiner points in TetGen's order, then (options.split_boundary_tets, the default)
///    the centroids of split_tets_with_boundary_faces;
///  - tets: positively oriented (signed volume > 0 checked for every tet); tet_region = solid id;
///  - boundary_triangles / boundary_face: surface.triangles / triangle_face, unchanged;
///  - curve_segments / segment_curve: copied; vertex_on: surface classification for the first
///    #Vs vertices, then dim 3 with entity = solid id (param 0) for interior vertices.
///
/// Throws Error(Stage::volume, ExitCode::meshing, ...) on invalid input (indices, an open or
/// inconsistently oriented solid boundary, degenerate or duplicate triangles), on TetGen failure
/// (self-intersecting surface, PLC error, ...) and on any inconsistency of TetGen's output (a
/// region-boundary face that is not an input triangle, a TetGen region seen as two different
/// solids, a tet with non-positive volume, input points moved or renumbered).
/// Deterministic: the same input gives bit-identical output.
/// TetGen runs in a child process, the helper executable curvemesh-tetgen started with
/// posix_spawn (TetGen 1.5.0 crashes with SIGSEGV on its own error path, e.g. for
/// self-intersecting input; the crash is contained and reported as an Error). The child's
/// stdout/stderr go to a temp file, forwarded to `log` at verbose level: nothing reaches the
/// process's stdout. POSIX only; safe to call from a multi-threaded process (no fork()).
TetMesh mesh_volume(const SurfaceMesh& surface, const std::vector<std::vector<int>>& face_solids,
                    const VolumeOptions& options, const Log& log);

/// How many tets have 0..4 faces among mesh.boundary_triangles, and how many have all 6 edges on
/// boundary triangles (all 10 P2 nodes prescribed by the boundary: "fully prescribed").
struct BoundaryTetCounts {
  long long by_faces[5] = {0, 0, 0, 0, 0};
  long long all_edges_on_boundary = 0;
};
BoundaryTetCounts count_boundary_tets(const TetMesh& mesh);

/// Centroid split of boundary tets. Every tet with at least `min_boundary_faces` (1..5) faces among
/// mesh.boundary_triangles, or, if `split_all_edges_on_boundary`, with all 6 edges on boundary
/// triangles, is replaced by the 4 tets joining its faces to a new vertex at its centroid (child j
/// = the parent with corner j replaced by the centroid: positively oriented, a quarter of the
/// parent's volume, keeps the parent's face j; child 0 keeps the parent's row, children 1..3 are
/// appended after the last input tet, in parent order). New vertices are appended in parent order,
/// classified dim 3 / entity = the parent's region (1 if no regions), param 0. Everything else
/// (surface vertices, boundary triangles, curve segments) is unchanged, so the boundary and the
/// conformity of the mesh are kept. The children have interior edges, so none of them is fully
/// prescribed. Deterministic. `split_count` (optional) receives the number of split tets.
/// Throws Error(Stage::volume) on bad indices or a child of non-positive volume (degenerate
/// parent); Error(Stage::volume, ExitCode::usage) if min_boundary_faces is out of range.
TetMesh split_tets_with_boundary_faces(const TetMesh& mesh, int min_boundary_faces = 2,
                                       bool split_all_edges_on_boundary = true, int* split_count = nullptr);

/// Midpoint split of ridge edges. For every tet with exactly 2 faces among mesh.boundary_triangles
/// (a tet at a CAD ridge: its only edge off those faces is the one joining the two corners that
/// are not on the shared edge), if that edge is not on a boundary triangle, a vertex is inserted
/// at its midpoint and every tet around the edge is cut in two. Each half of a ridge tet keeps one
/// boundary face and has 4 free P2 nodes, and its height over that face is half the parent's (a
/// centroid split gives a quarter, plus a child whose two boundary edges bulge into it).
/// Edges are processed in sorted (min, max) vertex order; new vertices are appended in that order
/// (dim 3, entity = region of a tet around the edge, param 0); a cut tet keeps its row for the
/// half with the smaller edge vertex, the other half is appended. Boundary, surface vertices and
/// curve segments unchanged. Deterministic. `split_count` (optional): number of split edges.
TetMesh split_ridge_edges(const TetMesh& mesh, int* split_count = nullptr);

/// The tets of a prism (3; v: triangle 0 1 2, then 3 4 5 with node i + 3 joined to node i) and of a
/// pyramid (2; quadrilateral 0 1 2 3, apex 4), cut conformingly: every quadrilateral face is cut by
/// the diagonal through its vertex of smallest index, from both elements that share it (Dompierre et
/// al. 1999). A prism whose corners 0 1 2 3 form a positive tet gives positive tets when it is
/// valid; other orientations are fixed by the caller.
Tets split_prism(const int* v);
Tets split_pyramid(const int* v);
/// The quadrilateral v[0..3] (in turning order) as two triangles, cut by the diagonal through its
/// smallest index (the rule split_prism applies to its quadrilaterals), in the same turning order.
Tris split_quad(const int* v);

/// Sum of the signed tet volumes (the enclosed volume for a positively oriented mesh).
double mesh_volume_sum(const Points& vertices, const Tets& tets);

/// Faces of a tet mesh that bound it: faces with exactly one adjacent tet and, if `tet_region` is
/// non-empty (#T), faces between two tets of different regions.
/// Each face is oriented out of its adjacent tet (for an interface: out of the tet whose region id
/// is smaller), rotated so that its smallest vertex index comes first, and the rows are sorted
/// lexicographically (deterministic, comparable with canonical_triangles()).
/// Optional outputs (#F): region_inside = region of the tet the face points out of (0 if no
/// regions given), region_outside = region on the other side (0 = none).
/// Throws Error(Stage::volume, ExitCode::meshing) if a face is shared by more than two tets.
Tris boundary_faces(const Tets& tets, const Tags& tet_region = Tags(), Tags* region_inside = nullptr,
                    Tags* region_outside = nullptr);

/// `triangles` with each row rotated so that its smallest index comes first (orientation kept)
/// and the rows sorted lexicographically; compares oriented triangle sets.
Tris canonical_triangles(const Tris& triangles);

}  // namespace curvemesh
