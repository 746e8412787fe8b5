// curving: turn a linear tet mesh into a valid P2 mesh whose boundary edge nodes reach given
// targets, by the linear elasticity analogy on the control net (Abgrall, Dobrzynski, Froehly,
// RR-8061, section 3).
//
// Algorithm (mode = elastic):
//   x = straight control net (vertices + edge midpoints), split into 8 sub-tets per tet;
//   ω_min = smallest sub-tet volume of this initial net;
//   repeat: g = target - x on the boundary control points (0 on the other boundary nodes);
//           u = elasticity(x, g) (stiffness assembled on the current x);
//           θ0 = largest θ in (0,1] keeping every sub-tet volume > α ω_min (criterion paper) or
//                every Bézier det J coefficient of every element > α · (that element's minimum
//                coefficient on the current net) (certified, bezier's certified_theta);
//           x += θ0 u;
//   until every gap is below gap_tolerance_rel · diag, θ0 < min_theta (stall) or max_iterations.
// The targets only come from the CAD (curving/targets.h); everything here is pure mesh math.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "curvemesh/core/deadline.h"
#include "curvemesh/core/log.h"
#include "curvemesh/core/mesh.h"
#include "curvemesh/curving/elasticity.h"

namespace curvemesh {

/// Target positions of the Lagrange mid-nodes of boundary edges.
/// Edges of boundary triangles without a target stay straight (their node is prescribed anyway).
struct BoundaryTargets {
  Segments edges;    // #B by 2, mesh vertex pairs (any order); each must be an edge of the mesh
  Points midpoints;  // #B by 3, target Lagrange mid-node (on the CAD)
  Tags dim;          // #B, 1: on CAD edge `entity`, 2: inside CAD face `entity`
  Tags entity;       // #B, 1-based CAD id
  Params params;     // #B by 2, or empty: t (dim 1) or (u, v) (dim 2) of each midpoint on its entity
};

/// Interior edges whose Bézier control point follows a boundary edge's (a boundary layer's edges:
/// the wall's curving carried up its columns). Each edge's control point is prescribed at its
/// straight position plus weight x the displacement its leader's gets (after folded corners are
/// pulled back): it moves with the boundary, by the same step, its corners stay where they are,
/// and the elasticity solves only the rest. A leader that is no mesh edge, or weight 0, keeps the edge straight.
struct CarriedEdges {
  Segments edges;           // #C by 2, mesh vertex pairs, edges of the mesh that carry no target
  Segments leaders;         // #C by 2, the boundary edge each follows, or (-1, -1)
  Eigen::VectorXd weights;  // #C
};

enum class ThetaCriterion { paper, certified };
/// Which mesh ω_min (criterion paper only) is measured on.
/// initial: the straight control net, once (the volumes may never drop below α ω_min0; strict, it
///   stalls as soon as the smallest sub-tet must shrink by more than 1 - α).
/// per_iteration: the current reference net of each iteration (the paper renames the moved mesh
///   T^0 and restarts, so ω_min follows it; the smallest volume may shrink by 1 - α per iteration).
enum class OmegaReference { initial, per_iteration };
enum class CurveMode { elastic, boundary_only };

struct CurvingOptions {
  double alpha = 0.9;        // margin of the θ criterion (paper: 0.9)
  int max_iterations = 50;   // elasticity solves at most
  double min_theta = 1e-6;   // θ0 below this: stalled
  /// Converged when every boundary control point is within gap_tolerance_rel · (bbox diagonal of the
  /// mesh vertices) of its target. Once θ0 = 1 the points are set exactly onto their targets, so
  /// this only matters when θ0 < 1 forever.
  double gap_tolerance_rel = 1e-12;
  ThetaCriterion criterion = ThetaCriterion::certified;  // measured no worse than paper (see README)
  OmegaReference omega_reference = OmegaReference::per_iteration;
  CurveMode mode = CurveMode::elastic;
  bool allow_partial = false;  // if not converged: return the partial mesh instead of throwing
  Deadline deadline;           // checked before each iteration: Error(curving, curving) once passed
  /// Elasticity: E, ν (default 1, 0.3), stiffness (inverse_volume: far fewer iterations than
  /// uniform on graded meshes), solver (automatic). Its `threads` field is
  /// overridden by `threads` below.
  ElasticityOptions elasticity;
  int threads = 0;  // 0 = hardware concurrency; results do not depend on it
  /// The elasticity is solved on the elements within band_layers element layers of the boundary
  /// nodes that move (curving/band.h); the other nodes keep a zero displacement. 0 = whole mesh.
  /// The band is widened (doubled) when its edge limits θ0 or θ0 stops growing.
  int band_layers = 2;
  /// Each iteration first solves the elasticity to this relative CG residual; only if that θ0 < 1
  /// the CG continues to elasticity.cg_tolerance (from where it stopped) and θ0 is recomputed: a
  /// step that reaches the targets is certified valid whatever the residual, a partial step needs
  /// the smooth (converged) displacement. <= elasticity.cg_tolerance: always solve to it.
  double trial_cg_tolerance = 1e-3;
  /// Face corners of curved boundary triangles (the corner Jacobian (P_ab - a) x (P_ac - a) . n0,
  /// against the straight one). Where the full targets fold a corner (value <= 0: two CAD curves
  /// tangent at a CAD vertex; no interior motion can make the element there valid), its two edge
  /// targets are pulled back toward the straight midpoints until the corner keeps
  /// face_corner_floor of the straight value, before the loop (report.relaxed_edges). Corners that
  /// only get thin (0 < value < floor) stay exact: the pipeline's repair (optimize.h) takes what the
  /// loop cannot reach. (They were pulled back too when the loop slowed down, until the repair made
  /// that redundant.) 0 disables.
  double face_corner_floor = 0.1;
  /// After a partial step (θ0 < 1), the elements whose own largest θ is within stiffen_window
  /// times θ0 (the limiting one and those about to limit) get their Young modulus multiplied by
  /// stiffen_factor (cumulative, at most 1e6): the next solve moves them more rigidly
  /// and the other elements absorb more of the deformation. 1 disables (the paper).
  double stiffen_factor = 4.0;
  double stiffen_window = 2.0;
  /// After a partial step (criterion certified), the step direction is improved at the free nodes
  /// of the elements within stiffen_window θ0 (curving/local_step.h), with this many sweeps; 0
  /// disables (the plain elasticity step of the paper).
  int local_step_sweeps = 2;
  /// > 0: stop early (StopReason::slow) when the boundary gap did not halve over the last
  /// slow_window iterations. The pipeline uses it when it can still retry on a finer surface.
  int slow_window = 0;
};

/// Why the curving loop stopped.
enum class StopReason {
  none,            // not run
  converged,       // every boundary control point on its target
  stalled,         // θ0 < min_theta
  slow,            // the gap did not halve over slow_window iterations
  max_iterations,  // the iteration budget ran out
  boundary_only,   // the naive baseline (no loop)
};
const char* stop_reason_name(StopReason reason);

struct CurvingReport {
  int iterations = 0;             // elasticity solves done
  std::vector<double> theta;      // θ0 of each iteration
  bool converged = false;
  double boundary_gap_max = 0;    // max |target - control point| over boundary control points
  double boundary_gap_rel = 0;    // the same divided by the bbox diagonal
  double diagonal = 0;            // bbox diagonal of the mesh vertices
  ThetaCriterion criterion = ThetaCriterion::certified;
  OmegaReference omega_reference = OmegaReference::per_iteration;
  CurveMode mode = CurveMode::elastic;
  StopReason stop_reason = StopReason::none;
  double min_sub_volume_initial = 0;  // ω_min
  double min_sub_volume_final = 0;    // smallest sub-tet volume of the final control net
  int limiting_element = -1;         // tet that limited θ0 in the last iteration (-1: none)
  int free_dofs = 0;
  int sub_tets = 0;
  int relaxed_edges = 0;          // boundary targets pulled back (see face_corner_floor); after the pipeline's repair: nodes left off the CAD
  int stiffened_elements = 0;     // elements stiffened at least once (see stiffen_factor)
  int locally_improved_nodes = 0; // free nodes whose step the local pass changed (summed over iterations)
  std::vector<int> relaxed_nodes; // their output nodes (#V + edge), increasing
  std::vector<int> relaxed_corner_vertices;  // face corners (mesh vertices) they were pulled back at, increasing
  /// Of those, the ones on a CAD vertex (mesh.vertex_on dim 0): (CAD vertex, CAD face of the
  /// folded triangle), sorted.
  std::vector<std::pair<int, int>> relaxed_cad_corners;
  /// Targets of the repair slid along the CAD first where they fold their boundary triangle
  /// (curving/targets.h's slide_folding_targets; set by the pipeline, 0 here).
  int slid_targets = 0;
  /// After the loop, the boundary nodes it left short of their targets or held back, given to the
  /// optimiser's repair (optimize.h's repair_boundary; set by the pipeline, 0 here), and how many
  /// of them it brought onto the CAD. When all, converged is set and nothing is held back.
  int repair_targets = 0;
  int repaired_nodes = 0;
  double repair_seconds = 0;
  int band_elements = 0;          // elements in the elasticity band (all when band_layers = 0)
  /// Elements whose 10 control points are all prescribed (every edge on a boundary triangle): the
  /// elasticity cannot move them (volume/volume.h's split_tets_with_boundary_faces removes them).
  int fully_prescribed_elements = 0;
  double seconds = 0;             // total wall time
  double solve_seconds = 0;       // assembly + factorisation + solves
  double theta_seconds = 0;       // θ searches
};

struct CurvingResult {
  QuadraticTetMesh mesh;  // Lagrange nodes: #V corners (the linear vertices), then one per edge
  Points control_points;  // #V+#E by 3, the final Bézier control net (same node numbering)
  std::vector<int> target_nodes;  // #B, the output node of each row of the targets
  CurvingReport report;
};

/// Curves `mesh` so that the boundary mid-nodes reach `targets`.
/// Output node numbering: node i < #V is vertex i; node #V + e is the mid-node of edge e of
/// mesh_edges(mesh.tets, mesh.boundary_triangles). node_dim/node_entity: vertices from
/// mesh.vertex_on (dim 3, region of a tet when absent), edge nodes on a curve segment dim 1, other
/// boundary-triangle edges dim 2 (face of a triangle using it), interior edges dim 3 (region).
/// Throws Error(Stage::curving, ExitCode::curving) when the loop does not converge (message gives
/// the remaining gap) unless options.allow_partial; then report.converged = false.
/// `carried` (optional): interior edges that follow boundary ones (see CarriedEdges).
CurvingResult curve_mesh(const TetMesh& mesh, const BoundaryTargets& targets, const CurvingOptions& options,
                         const Log& log, const CarriedEdges* carried = nullptr);

/// The distinct mesh vertices of `corners` ((mesh vertex, row of mesh.boundary_triangles) pairs),
/// increasing, and the (CAD vertex, CAD face) pairs of those on a CAD vertex (mesh.vertex_on dim 0),
/// sorted: CurvingReport's relaxed_corner_vertices and relaxed_cad_corners.
void summarize_face_corners(const TetMesh& mesh, const std::vector<std::pair<int, int>>& corners,
                            std::vector<int>* vertices, std::vector<std::pair<int, int>>* at_cad);

const char* theta_criterion_name(ThetaCriterion criterion);
const char* curve_mode_name(CurveMode mode);

}  // namespace curvemesh
