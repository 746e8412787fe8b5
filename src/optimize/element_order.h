// Private to optimize: what the node-by-node optimiser needs of one element order (2, or p >= 3
// with bezier/order_p.h), so that one code moves the nodes of P2 and order-p meshes alike.
//
// Exactness at any order. J = Σ_k P_k ∇B_k^T. A move in which the element's Lagrange nodes move by
// scalar multiples of one vector d (one Lagrange node alone, or a corner with the nodes it carries)
// moves every control point by a multiple of d, so J changes by d g^T with g = Σ_k c_k ∇B_k: a
// rank-one update, and det(J + d g^T) = det J + g^T adj(J) d is affine in d at every point. So every
// Bézier coefficient of det J (a linear functional of it) is affine in d, at any order.
// A corner carries the nodes of its elements by B_corner(node) = (α_corner / p)^p (P2: its edges'
// mid-nodes by 1/4): that is the move of the corner's control point alone, the others stay.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "curvemesh/bezier/order_p.h"

namespace curvemesh {
namespace detail {

struct ElementOrder {
  int order = 2;
  int nodes = 10;                             // per element
  std::vector<MultiIndex> lattice;            // tet_lattice(order): the internal node order
  std::vector<std::array<double, 4>> carry;   // carry[k][c]: share of corner c's step node k takes
  std::shared_ptr<const TetBasis> basis;      // order >= 3; order 2 uses bezier.h's closed forms
};

/// The element algebra of `order` (2..kMaxOrder).
ElementOrder make_element_order(int order);

/// The Bézier coefficients of det J of one element from its Lagrange nodes (order 2: bezier.h's
/// tet_jacobian_bezier, 20 of them; order p: tet_jacobian_coefficients, corners first).
Eigen::VectorXd element_coefficients(const ElementOrder& order, const ElementPoints& lagrange);

/// The straight edge or face a boundary Lagrange node keeps to the middle of: the barycentric
/// coordinates of its projection there stay within `half_width` of its lattice point's. Sliding
/// farther bends the curved face away from the CAD between the nodes for little quality.
struct NodeSpan {
  int corners = 0;                             // 2 (edge node), 3 (face node); 0: a corner, no span
  std::array<Eigen::Vector3d, 3> x;            // the corners, the edge's in kTetEdge order
  std::array<double, 3> centre{0, 0, 0};       // their lattice weights α / p
  double half_width = 0;
};
/// The span of Lagrange node `local` of an element with nodes `lagrange`.
NodeSpan node_span(const ElementOrder& order, const ElementPoints& lagrange, int local);
/// Whether p projects within the span (always for corners = 0).
bool within_span(const NodeSpan& span, const Eigen::Vector3d& p);

/// One element's rows of `nodes`.
template <typename Elements>
ElementPoints gather_rows(const Points& nodes, const Elements& elements, Eigen::Index t) {
  ElementPoints x(elements.cols(), 3);
  for (Eigen::Index k = 0; k < elements.cols(); ++k) x.row(k) = nodes.row(elements(t, k));
  return x;
}

}  // namespace detail
}  // namespace curvemesh
