// optimize: raises the worst curved elements of a certified P2 (or order-p, see "Order p" below)
// mesh, keeping it certified and its boundary on the CAD. Runs after curving, before the final
// certification.
//
// Quality. Per element, q = min_k N_k / max_k N_k over the 20 Bézier coefficients N_k of det J
// (bezier/bezier.h). It is the certified lower bound of the scaled Jacobian S_J = min det J / max
// det J that the quality stage reports (that one tightens both bounds by subdivision, so S_J >= q),
// it is 1 for a straight element, and q > 0 proves the element valid.
//
// Method: node-by-node max-min (Gauss-Seidel, as in Freitag & Ollivier-Gooch's optimisation-based
// smoothing). With the other nodes fixed, every N_k of every element around a Lagrange node is an
// affine function of that node's position (a triple product loses every term with the node in two
// columns), so q_e of each element around it is a ratio of affine functions, computed exactly. The
// node moves along the steepest ascent direction of the smallest q around it (the min-norm point of
// the convex hull of the active gradients), with a step that is accepted only if the smallest q
// grows: every element stays certified valid by construction, no element around the node falls
// below the new minimum. Mid-nodes inside the volume move in 3D, mid-nodes on a CAD face slide in
// its (u, v), mid-nodes on a CAD edge along t; their position is always the exact CAD point.
// Corners inside the volume move too, carrying the mid-nodes of their edges by a quarter of their
// step: that keeps those edges' Bézier control points in place, so the move changes one control
// point and the coefficients stay affine in it (exact, as for a mid-node). Corners on the boundary
// (surface-mesh vertices on a CAD face or edge) slide on it, carrying the boundary nodes of their
// elements back onto the CAD; those moves are measured exactly, not affinely (optimize/corner_slide.h).
// CAD vertices stay.
//
// Shape targets: q is blind to an element's straight shape and size (it is 1 for every straight
// tet), so it moves the nodes of a thin element anywhere that does not lower the worst q: a
// boundary layer's columns tilt and thicken (wing: layer 1 thicker by 91% median). The elements
// whose straight shape is intended (`keep_shape`: a boundary layer's tets) are measured against
// their reference, the straight tet of their corners when the optimiser starts, with MFEM TMOP's
// target matrix: F = J W^-1 (W that tet's Jacobian, J the curved one's at the four corners, where J
// is linear in the control points, so affine in a moved node); the stretch
// s = min over the corners of min(σ_min(F), 1 / σ_max(F)) is 1 for the reference itself and 0.9
// for an element 10% thicker or thinner, or sheared by about 0.2. Every accepted step keeps each
// such element's s >= `stretch_band`, or, when it starts below (the curving bent it), at most
// 1 - stretch_band below where it starts (measured on the cylinder's layer: no slack there froze
// the worst element, min S_J 0.043; this slack, 0.129 with the same layer columns). q stays
// the objective; the band is a constraint, whose terms near their floor join the ascent's hull so
// that the direction leads along it. Which elements have a target is an input, as TMOP's targets
// are: a layer tet and a sliver have the same straight shape (two long directions and a short
// one), and the sliver's is not intended. Banding every element of aspect κ within 1 - 10 / κ
// (so that isotropic ones are free) was measured: the layers kept, but impeller's min S_J fell
// from 0.535 to 0.102, nist_ftc07's 0.360 to 0.120, block_533f's 0.487 to 0.270.
//
// Order p (HighOrderTetMesh, p >= 3): the same algorithm on the (p+1)(p+2)(p+3)/6 Lagrange nodes and
// the 3(p-1)-degree coefficients (84 at P3). Moving one Lagrange node alone is a rank-one update of
// J, so the coefficients stay affine in it at any order; an interior corner carries the nodes of
// its elements by (α_corner / p)^p, which moves its control point alone (P2's 1/4). A boundary
// node keeps within ±0.4 / p of its lattice point on its straight edge or face (P2's middle 40%).
//
// Fidelity: sliding a node along the CAD keeps it on the CAD, not the curved face between the nodes.
// Each boundary move is accepted only if every boundary triangle through a moved node keeps its
// curved deviation (sampled as the quality stage samples it) within face_deviation_growth times the
// largest deviation of the boundary triangles before the optimiser (optimize/face_guard.h): the
// mesh's largest deviation, and so the order's h^(p+1) rate, is kept.
//
// Cost: only the nodes of elements below `target` and of the elements sharing a node with them are
// visited. They are coloured (no two nodes of a colour share an element), so the nodes of one
// colour move independently, in parallel, and the result does not depend on the thread count.
#pragma once

#include <vector>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/deadline.h"
#include "curvemesh/core/log.h"
#include "curvemesh/core/mesh.h"

namespace curvemesh {

struct OptimizeOptions {
  /// Elements with q below this are improved (with the elements sharing a node with them), and
  /// always those within 10% of the worst one (up to q = 0.95).
  double target = 0.5;
  int passes = 6;        // passes: find the elements below target, colour their nodes, sweep
  int sweeps = 4;        // Gauss-Seidel sweeps per pass
  int node_steps = 6;    // ascent steps per node visit
  /// #T or empty: the elements that keep their straight shape (see above), e.g. a boundary layer's.
  std::vector<char> keep_shape;
  double stretch_band = 0.9;  // their stretch floor: a layer keeps its thickness within about 10%
  /// A boundary move keeps every curved boundary triangle through a moved node within this many
  /// times the largest deviation from the CAD of any boundary triangle before the optimiser
  /// (or 1e-9 x diagonal); <= 0: unguarded (see "Fidelity" above).
  double face_deviation_growth = 1;
  int threads = 0;       // 0 = hardware concurrency; the result does not depend on it
  Deadline deadline;     // checked before every sweep (--time-limit)
};

struct OptimizeReport {
  double threshold = 0;  // elements below it were improved: max(target, 1.1 x the worst q, capped at 0.95)
  int patches = 0;       // connected groups of elements below the threshold (first pass)
  int bad_elements = 0;  // elements below target before
  int bad_after = 0;     // ... after
  int moved_nodes = 0;   // nodes whose position changed
  int passes = 0;        // passes done
  int iterations = 0;    // node visits that moved a node, summed over sweeps
  double min_quality_before = 0;  // min q over the mesh (coefficient bound of S_J)
  double min_quality_after = 0;
  double seconds = 0;
};

/// Optimises `mesh` in place (its Lagrange nodes; topology and classification unchanged).
/// Boundary nodes are moved only on their CAD entity (mesh->node_dim / node_entity); nodes listed
/// in `fixed_nodes` (e.g. edge nodes curving held back off the CAD) and corner nodes do not move.
/// Every element must be certified valid by its coefficients (q > 0) on entry, or it is left alone:
/// its nodes do not move.
OptimizeReport optimize_quality(const CadModel& model, const std::vector<int>& fixed_nodes,
                                const OptimizeOptions& options, QuadraticTetMesh* mesh, const Log& log);
/// The same at order p >= 3 (see "Order p" above; no shape targets: keep_shape must be empty).
OptimizeReport optimize_quality(const CadModel& model, const std::vector<int>& fixed_nodes,
                                const OptimizeOptions& options, HighOrderTetMesh* mesh, const Log& log);

/// q of every element (#T): min / max of its det J Bézier coefficients (20 at P2, 84 at P3, 220
/// at P4); <= 0 if not certified by them.
std::vector<double> element_coefficient_quality(const QuadraticTetMesh& mesh, int threads = 0);
std::vector<double> element_coefficient_quality(const HighOrderTetMesh& mesh, int threads = 0);

}  // namespace curvemesh

namespace curvemesh {

/// A boundary Lagrange node that curving left short of its CAD target, and that target.
struct RepairTarget {
  int node = -1;                                    // node of the mesh
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // on its CAD entity (mesh node_dim / node_entity)
  Eigen::Vector2d param = Eigen::Vector2d::Zero();     // its CAD parameters there (t first, or (u, v))
};

struct RepairOptions {
  /// A node's move toward its target may lower the q of its elements down to this (or to their
  /// current smallest q when lower), never below: every state stays certified. (Measured: 0.05
  /// put block_533f on the CAD at once but left its worst element at S_J 0.095 after optimisation;
  /// 0.2 leaves one node there to a refined second attempt, 0.335. Lowering the floor to 0.05 for
  /// the nodes 0.2 cannot bring did not bring that one either.)
  double floor = 0.2;
  int rounds = 30;       // pull rounds at most (each: pull every node, then make room around those left)
  int sweeps = 2;        // Gauss-Seidel sweeps of the room-making ascent per round
  int node_steps = 4;
  /// A target out of reach slides along the node's CAD entity (within the middle 40% of its
  /// edge's chord, inside the trimmed face) to where the node gets farther.
  bool slide_targets = true;
  int threads = 0;       // 0 = hardware concurrency; the result does not depend on it
  Deadline deadline;     // checked every round (--time-limit)
};

struct RepairReport {
  int targets = 0;        // nodes to bring onto the CAD
  int reached = 0;        // ... that reached their target (they are on the CAD, exactly)
  int rounds = 0;
  int moved_nodes = 0;    // other nodes moved to make room
  double gap_before = 0;  // largest distance of a target node to its target
  double gap_after = 0;   // ... of an unreached node to its (slid) target
  double min_quality_after = 0;  // smallest q over the mesh after
  std::vector<int> unreached;    // the target nodes left off their targets, in the targets' order
  double seconds = 0;
};

/// Brings the `targets`' nodes onto their CAD targets, keeping the mesh certified: each round pulls
/// every node straight toward its target as far as its elements keep q >= floor (q is affine-ratio
/// in the node, so the largest such step is exact), sets it exactly on the target when it gets
/// there, and lets the nodes around those left (interior corners and mid-nodes in 3D, boundary
/// mid-nodes sliding on the CAD) ascend in q to make room. Stops when every node is on its target or
/// a round brings no node there and closes less than 5% of the distance left. Every element must be certified on entry.
/// On return the reached nodes have their target's position and parameters (mesh->node_param).
RepairReport repair_boundary(const CadModel& model, std::vector<RepairTarget> targets, const RepairOptions& options,
                             QuadraticTetMesh* mesh, const Log& log);
/// The same at order p >= 3: the targets are Lagrange nodes of edges and faces (corners are
/// surface-mesh vertices, on the CAD already).
RepairReport repair_boundary(const CadModel& model, std::vector<RepairTarget> targets, const RepairOptions& options,
                             HighOrderTetMesh* mesh, const Log& log);

}  // namespace curvemesh
