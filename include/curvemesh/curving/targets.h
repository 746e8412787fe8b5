// curving/targets: where the boundary mid-nodes of a linear tet mesh must go, from the CAD.
// This is the only part of the curving module that queries the CAD (through cad.h).
#pragma once

#include <vector>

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

/// How targets of folding boundary triangles are slid along the CAD.
struct SlideOptions {
  /// Stop improving a mid-node once its triangles' ratios reach this. Measured on the corpus
  /// (boxed_sphere, t20, solid56): 0.1, 0.3 and 0.5 all end on the CAD; 0.5 in the fewest iterations.
  double goal = 0.5;
  /// Triangles whose ratio is <= below have their mid-nodes slid (0: folded ones only; the
  /// pipeline uses the curving's face_corner_floor, so thin corners improve too).
  double below = 0;
  int passes = 4;            // sweeps over the mid-nodes of triangles still at or below `below`
  double jump_factor = 1.0;  // as TargetOptions::jump_factor
  int threads = 0;
};

struct SlideStats {
  int folded_before = 0;  // curved boundary triangles whose Jacobian ratio is <= 0 at the first targets
  int thin_before = 0;    // ... in (0, below]
  int slid = 0;           // targets moved
  int folded_after = 0;   // still folded after sliding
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

/// Fills targets->params (#B by 2) for the rows `rows` (every row when empty): the curve parameter
/// or surface parameters of each midpoint on its entity, by a projection seeded at the parametric
/// midpoint of its edge (local, so cheap). compute_boundary_targets and slide_folding_targets call it.
void compute_target_parameters(const TetMesh& mesh, const CadModel& model, const std::vector<int>& rows, int threads,
                               BoundaryTargets* targets);

/// Per boundary triangle (rows of mesh.boundary_triangles): the smallest Bézier coefficient of the
/// Jacobian of the curved P2 triangle (mid-nodes from `targets`, straight where an edge has none),
/// measured against the straight triangle's unit normal, over the straight triangle's value
/// (twice its area). 1 for a flat triangle with centred mid-nodes; <= 0: the curved triangle may
/// fold (it does where a corner coefficient is < 0). +inf for a degenerate straight triangle.
std::vector<double> boundary_triangle_jacobian_ratios(const TetMesh& mesh, const BoundaryTargets& targets);

/// Where a parametric-midpoint target folds its curved boundary triangle (ratio <= 0: two CAD curves
/// meeting tangentially at a CAD vertex, a curve bulging across a thin face, ...) or makes it thin
/// (ratio <= options.below), the mid-nodes of that triangle's edges are moved along their CAD entity: along the curve (within the middle half
/// of the edge's parameter span) or over the face (up to 0.2 of the edge length along the edge and
/// 0.3 across it), each to the point that maximises the worst ratio of its triangles up to
/// options.goal, the nearest to its first target among equals. Gauss-Seidel sweeps in target-row
/// order (deterministic), at most options.passes. The targets stay exactly on the CAD. Triangles
/// that still fold get their first targets back (and so, in turn, do neighbours that then fold):
/// the curving curves those edges only partway.
SlideStats slide_folding_targets(const TetMesh& mesh, const CadModel& model, const SlideOptions& options,
                                 BoundaryTargets* targets);

}  // namespace curvemesh
