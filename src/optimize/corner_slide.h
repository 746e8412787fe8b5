// Private to optimize: a boundary corner (a surface-mesh vertex on a CAD face or edge) sliding along
// its CAD entity, and the guard every corner move keeps on its straight tets.
//
// An interior corner carries the nodes of its elements so that one control point moves, and the
// det J coefficients stay affine in its step (node_ascent.h). A boundary corner cannot do that: the
// boundary nodes it carries must stay on the CAD. So each carried boundary node moves by the
// corner's lattice weight at it (P2: a mid-node of a boundary edge by half the corner's step) and
// then onto its own CAD entity (first-order parameter change, exact CAD point), and the interior
// ones by order.carry, as for an interior corner. The coefficients are then not affine in the step:
// the ascent direction comes from central differences of that move, and every trial step is
// measured exactly (the coefficients of every element around the corner recomputed), so an
// accepted step is as certain as any other move.
#pragma once

#include <array>
#include <vector>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/mesh.h"
#include "optimize/node_sweeps.h"

namespace curvemesh {
namespace detail {

/// A corner's move changes the straight tets of its elements, which q does not see: each keeps at
/// least half of its volume at the start of the visit (no sliver, no inverted straight tet). Half
/// of the volume when the optimiser starts, as the floor of every visit, was measured with two
/// schedules only (from interior corners, from every node): nist_ftc07 0.36 -> 0.50, hammer 0.42 ->
/// 0.45, as1 0.30 either way (its 0.36 comes from the schedule starting at mid-nodes). Not
/// measured with the three schedules, so not kept.
struct CornerVolumeFloor {
  std::vector<std::array<Eigen::Vector3d, 3>> opposite;  // per element: its other three corners
  std::vector<int> corner;                                // ... and the node's corner in it
  std::vector<double> min_volume;
  /// Whether every straight tet keeps its floor with the corner at p.
  bool keeps(const Eigen::Vector3d& p) const;
};
/// The floor of the elements [first, last) around corner `node` at its current position.
template <typename Elements>
CornerVolumeFloor corner_volume_floor(const Elements& tets, const Points& nodes, const int* first, const int* last,
                                      int node);

/// The nodes that corner `node` carries in its elements [first, last) and that are on the boundary
/// (node_dim < 3), increasing: a slide needs their motions.
template <typename Elements>
std::vector<int> carried_boundary_nodes(const ElementOrder& order, const Elements& tets, const Tags& node_dim,
                                        const int* first, const int* last, int node);

/// Runs the ascent of boundary corner `node` (its motion and those of carried_boundary_nodes in
/// state->motion; false, nothing moved, when one of those is missing: a node held off the CAD).
/// Moves the corner and the nodes it carries in `nodes`, updates the motions and sets (*moved)[n]
/// of the corner and the boundary nodes it carried; returns whether it moved. Every step keeps the
/// boundary triangles through the corner within state->faces (`guard`: the mesh as it is).
template <typename Elements>
bool slide_boundary_corner(const CadModel& model, const Elements& tets, const Tags& node_dim, const int* first,
                           const int* last, int node, const SweepSettings& settings, const GuardView& guard,
                           SweepState* state, Points* nodes, std::vector<char>* moved);

}  // namespace detail
}  // namespace curvemesh
