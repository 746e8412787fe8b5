// Private to optimize: Gauss-Seidel sweeps of the node-by-node max-min ascent over a set of nodes,
// shared by the quality optimisation and the boundary repair.
#pragma once

#include <optional>
#include <vector>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/deadline.h"
#include "curvemesh/core/mesh.h"
#include "curvemesh/curving/local_step.h"
#include "optimize/element_order.h"
#include "optimize/face_guard.h"
#include "optimize/node_motion.h"

namespace curvemesh {
namespace detail {

/// A boundary node counts as on the CAD within this share of the model's diagonal (the regression
/// checks 1e-9); a node farther away (held back by curving) gets no motion and does not move.
inline constexpr double kOnCadTolerance = 1e-9;

/// What the sweeps read: the model, the mesh's topology, and the sweep parameters.
struct SweepSettings {
  int sweeps = 4;        // Gauss-Seidel sweeps at most (stops early when the worst q stops growing)
  int node_steps = 6;    // ascent steps per node visit
  double goal = 1;       // a node is not visited, and its ascent stops, once its worst q reaches it
  int threads = 0;
  Deadline deadline;
  Stage stage = Stage::optimize;  // named when the deadline passes
};

/// The stretch floor of an element without a target (stretch_quality is never below 0).
inline constexpr double kNoStretchFloor = -1;

/// What the sweeps change besides the node positions, kept across calls.
struct SweepState {
  ElementOrder order;                              // the mesh's element algebra
  std::vector<double> quality;                     // #T, q of each element (kept up to date)
  /// #T, W^-1 of each element's reference straight element, and the floor its stretch_quality
  /// keeps through every move (< 0: none, the element has no target); empty: no element has one.
  std::vector<Eigen::Matrix3d> reference;
  std::vector<double> stretch_floor;
  std::vector<std::optional<NodeMotion>> motion;   // #N, where each node may go (empty: it stays)
  std::vector<char> motion_known;                  // #N, motion computed
  std::vector<char> moved;                         // #N, moved by any sweep so far
  FaceGuard faces;  // the curved boundary triangles' bounds (empty: unguarded, as in the repair)
};

/// The state of `mesh` before any sweep: the quality of every element, no motions known. The
/// elements with keep_shape[t] (#T, or empty: none) get their straight tet in `mesh` now as
/// reference, and a stretch floor: stretch_band for an element within the band now (it stays in
/// it), its stretch_quality now less 1 - stretch_band for one outside (it gets at most that much
/// farther from its straight tet than the curving left it).
/// Shape targets are for order 2 only (keep_shape is refused at order p).
/// `Mesh`: QuadraticTetMesh or HighOrderTetMesh (every template below is instantiated for both).
template <typename Mesh>
SweepState initial_sweep_state(const Mesh& mesh, int threads, const std::vector<char>& keep_shape = {},
                               double stretch_band = 0);

/// The element order of a mesh.
inline int mesh_order(const QuadraticTetMesh&) { return 2; }
inline int mesh_order(const HighOrderTetMesh& mesh) { return mesh.order; }

/// q of element t of `mesh` (coefficient_quality of its det J coefficients).
template <typename Mesh>
double element_quality(const ElementOrder& order, const Mesh& mesh, int t);

/// The row of `node` in element t, -1 if it has none.
template <typename Elements>
int local_row(const Elements& tets, int t, int node) {
  for (Eigen::Index k = 0; k < tets.cols(); ++k)
    if (tets(t, k) == node) return static_cast<int>(k);
  return -1;
}

/// Greedy colouring of `nodes` in their order: two nodes sharing an element get different colours.
template <typename Elements>
std::vector<std::vector<int>> colour_nodes(const std::vector<int>& nodes, const Elements& tets,
                                           const NodeElements& around, int num_nodes);

/// Sweeps the ascent over `nodes` (increasing; each must have every element around it certified):
/// computes their motions on first use (a boundary node off its CAD entity by more than
/// `on_cad_tolerance` gets none and stays), colours them (no two of a colour share an element), and
/// moves the nodes of each colour in parallel. The result does not depend on `threads`.
struct SweepStats {
  int nodes = 0;    // candidates that can move (have a motion)
  int colours = 0;
  int visits = 0;   // node visits that moved a node, summed over sweeps
};
template <typename Mesh>
SweepStats sweep_nodes(const CadModel& model, const NodeElements& around, const std::vector<int>& nodes,
                const SweepSettings& settings, double on_cad_tolerance, Mesh* mesh, SweepState* state);

}  // namespace detail
}  // namespace curvemesh
