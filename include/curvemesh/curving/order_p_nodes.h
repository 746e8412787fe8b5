// curving/order_p_nodes: the node numbering of an order-p tet mesh built on a linear one, and
// where its boundary nodes go on the CAD.
//
// Numbering (HighOrderTetMesh, core/mesh.h): the #V mesh vertices, then p-1 nodes per mesh edge
// (edge e of mesh_edges, (a < b): node k = 1..p-1 at (1 - k/p) a + (k/p) b), then the
// (p-1)(p-2)/2 interior nodes of each mesh face (faces: sorted vertex triples a < b < c,
// increasing; a node at (α_a, α_b, α_c) / p, ranked by (α_b, α_c)), then the (p-1)(p-2)(p-3)/6
// interior nodes of each tet. A node is named by the global vertices carrying its multi-index
// (order_p.h), so the elements sharing an edge or face share its nodes whatever their corner order.
#pragma once

#include <vector>

#include "curvemesh/bezier/order_p.h"
#include "curvemesh/cad/cad.h"
#include "curvemesh/core/log.h"
#include "curvemesh/core/mesh.h"
#include "curvemesh/curving/control_net.h"
#include "curvemesh/curving/targets.h"

namespace curvemesh {

struct OrderPLayout {
  int order = 0;
  int num_vertices = 0;
  MeshEdges edges;        // mesh_edges(mesh.tets, mesh.boundary_triangles)
  Tris faces;             // unique tet faces, sorted triples, increasing (p >= 3 only; else empty)
  NodeIndices tet_nodes;  // #T by (p+1)(p+2)(p+3)/6, tet_lattice(p) order
  NodeIndices tri_nodes;  // #F by (p+1)(p+2)/2 (mesh.boundary_triangles), tri_lattice(p) order
  int edge_base = 0, face_base = 0, interior_base = 0, num_nodes = 0;
};

/// The layout of `mesh` at order p (2 <= p <= kMaxOrder, else Error(curving, usage)). Throws
/// Error(curving, meshing) when a boundary triangle is not a face of a tet.
OrderPLayout order_p_layout(const TetMesh& mesh, int order);

/// The nodes at their straight positions (#N by 3): on a straight element they are also its
/// Bézier control points.
Points straight_nodes(const TetMesh& mesh, const OrderPLayout& layout);

/// node_dim / node_entity as curve_mesh gives them at P2: vertices from mesh.vertex_on, nodes of
/// curve segments' edges dim 1, other nodes of boundary triangles dim 2 (the triangle's face),
/// others dim 3 (the region of the first tet using them).
void classify_order_p_nodes(const TetMesh& mesh, const OrderPLayout& layout, Tags* dim, Tags* entity);

/// Smallest Bézier coefficient of an order-p triangle's Jacobian against the unit normal of its
/// straight triangle (its corners), over the straight value: 1 for a flat triangle with straight
/// nodes; <= 0 where the curved triangle may fold. `lagrange`: its nodes in tri_lattice order.
double curved_triangle_spread(const TriBasis& basis, const Eigen::Matrix<double, Eigen::Dynamic, 3>& lagrange);

/// The nodes of an order-p triangle (tri_lattice order, p >= 2) as its corners and curved edges
/// give them, "warp and blend": B(λ) = Σ_i λ_i X_i + Σ_{i<j} λ_i λ_j q_ij((1 + λ_j - λ_i) / 2),
/// q_ij the degree p-2 polynomial through the displacements of edge ij's nodes from its chord
/// divided by t(1 - t). B has degree p, is the curved edge on each edge (the edge and corner rows
/// come back unchanged) and reproduces quadratic triangles. Face nodes projected from B onto a
/// surface are samples of one smooth map with the edge nodes: their interpolant keeps order p's
/// rate, where face nodes inconsistent with the edge nodes by O(h^3) cap it at h^4 (P4 did that).
ElementPoints edge_blend(const std::vector<MultiIndex>& lattice, int p, const ElementPoints& nodes);

/// Where the boundary nodes go.
struct OrderPTargets {
  Points position;         // #N by 3: boundary nodes on the CAD, the others straight
  Params param;            // #N by 2: t or (u, v) of the boundary nodes (vertices: vertex_on.param)
  std::vector<char> boundary;  // #N: nodes of boundary triangles
  std::vector<char> unplaced;  // #N: boundary nodes left straight (no candidate on the CAD): off it
};

struct OrderPTargetStats {
  int curve_nodes = 0, face_edge_nodes = 0, face_nodes = 0;
  int curve_arc_length = 0;     // CAD-edge segments whose parameter steps were uneven: arc-length steps
  int curve_projected = 0;      // curve node that jumped: its straight position projected instead
  int face_edge_parametric = 0; // face edge nodes not at arc-length steps (a projection rejected): (u, v) steps
  int face_projected = 0;       // triangles whose face nodes are projections (P3: all but fallbacks)
  int straight = 0;             // nodes left straight (every candidate jumped)
  int folded_triangles = 0;     // curved boundary triangles with a Jacobian coefficient <= 0 at the targets
};

/// Places the boundary nodes of `layout` on the CAD:
///  - on a CAD edge: equal steps of the curve parameter between the segment's ends (P2's parametric
///    midpoint, exact arc-length steps on lines and circles); where the chords of those steps
///    differ by more than 2x (a non-uniform B-spline parametrisation), equal arc-length steps.
///  - other boundary edges: equal arc-length steps along the projection of the straight edge onto
///    the face (a polyline of 4 projected points per step), else (a sample's projection rejected)
///    the projection of each node's straight position, else equal (u, v) steps.
///  - face interior nodes: the projection of the point the curved edges give them (edge_blend; at
///    P3 the centroid of the quadratic through the corners and the 6 edge nodes). If a projection is
///    rejected, or the curved triangle's Jacobian (order-p Bézier coefficients against the
///    straight normal) drops below half the straight value and they spread better, the face points
///    at the (u, v) interpolated linearly from the corners.
/// Why arc-length steps and not P2's projection of the straight position: on a circle the
/// projections of the chord's third points are not at equal angles, and the P3 arc through them
/// deviates 2.4x more than P2's (at any h: both ~h^4), against 4x less through equal angles.
/// Equal (u, v) steps are equal angles on a torus but bend sideways near a sphere's poles
/// (measured on sphere_revolved: 15x P2's deviation there).
/// Every candidate farther than options.jump_factor x the edge (triangle: its longest edge) from
/// the straight position is rejected (wrong sheet or seam side); a node with no candidate stays
/// straight.
OrderPTargets place_order_p_nodes(const TetMesh& mesh, const OrderPLayout& layout, const CadModel& model,
                                  const TargetOptions& options, const Log& log, OrderPTargetStats* stats = nullptr);

/// slide_folding_targets (targets.h) at order p: where the targets fold a curved boundary
/// triangle (curved_triangle_spread <= options.below), its edge and face nodes slide along their
/// CAD entity, one at a time, to the point maximising the worst spread of their triangles up to
/// options.goal. The search region and steps are P2's scaled by 2/p (the node spacing): an edge
/// node within 0.5/p of the span around its first position on a curve, 0.4/p x 0.6/p of the edge
/// (a face node: of its triangle's longest edge) on a face. Triangles that still fold get their
/// first targets back. Unplaced nodes (no target) stay. Slid nodes get their new t or (u, v) in
/// targets->param and are listed in `slid_nodes` (increasing) when given.
SlideStats slide_folding_order_p_targets(const TetMesh& mesh, const OrderPLayout& layout, const CadModel& model,
                                         const SlideOptions& options, OrderPTargets* targets,
                                         std::vector<int>* slid_nodes = nullptr);

}  // namespace curvemesh
