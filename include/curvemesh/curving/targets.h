// curving/targets: where the boundary mid-nodes of a linear tet mesh must go, from the CAD.
// This is the only part of the curving module that queries the CAD (through cad.h).
#pragma once

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/log.h"
#include "curvemesh/core/mesh.h"
#include "curvemesh/curving/curving.h"

namespace curvemesh {

struct TargetOptions {
  /// A target farther than jump_factor * (edge length) from the straight midpoint is a jump
  /// (wrong sheet, wrong side of a seam or closed curve) and triggers the fallbacks below.
  double jump_factor = 1.0;
  int threads = 0;  // 0 = hardware concurrency; results do not depend on it
};

/// Counts of the fallbacks used (for the log and tests).
struct TargetStats {
  int curve_edges = 0;          // targets on CAD edges
  int face_edges = 0;           // targets inside CAD faces
  int curve_projected = 0;      // parametric midpoint jumped: straight midpoint projected on the curve
  int face_parametric = 0;      // projection jumped: face point at the (unwrapped) uv midpoint
  int straight = 0;             // every candidate jumped: the edge is left straight
};

/// Targets for every edge of mesh.boundary_triangles (one row per unique edge, pairs sorted as
/// in mesh_edges):
///  - an edge listed in mesh.curve_segments: the point of CAD edge segment_curve at the parametric
///    midpoint of its endpoints' curve parameters (vertex_on.param when the vertex is on that
///    edge, else the projection of the vertex). On a closed curve the shorter arc is taken. If that
///    point jumps, the straight midpoint is projected onto the curve instead. dim = 1.
///  - any other boundary edge: the orthogonal projection of the straight midpoint onto the CAD face
///    of a triangle using it, seeded with the midpoint of the endpoints' uv (vertex params, pcurves
///    of CAD edges, or projections; seam / pole aware). If it jumps: other seeds, then the face
///    point at the uv midpoint, else straight. dim = 2.
/// `mesh.vertex_on` must classify the boundary vertices (dim 0..2). Throws Error(Stage::curving)
/// on inconsistent input (a CAD id out of range).
BoundaryTargets compute_boundary_targets(const TetMesh& mesh, const CadModel& model, const TargetOptions& options,
                                         const Log& log, TargetStats* stats = nullptr);
BoundaryTargets compute_boundary_targets(const TetMesh& mesh, const CadModel& model, const Log& log);

}  // namespace curvemesh
