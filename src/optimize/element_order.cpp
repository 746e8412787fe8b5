#include "optimize/element_order.h"

#include <Eigen/Dense>

#include "curvemesh/bezier/bezier.h"
#include "curvemesh/core/mesh.h"

namespace curvemesh {
namespace detail {
namespace {

// A boundary node's span: ±0.4 / p around its lattice point (P2: a mid-node within [0.3, 0.7] of
// its chord, the middle 40%).
constexpr double kSpanWidth = 0.4;

}  // namespace

ElementOrder make_element_order(int order) {
  ElementOrder o;
  o.order = order;
  o.lattice = tet_lattice(order);
  o.nodes = static_cast<int>(o.lattice.size());
  for (const MultiIndex& a : o.lattice) {
    std::array<double, 4> w{0, 0, 0, 0};
    for (int c = 0; c < 4; ++c) {
      if (a[c] == 0 || a[c] == order) continue;  // not carried, or the corner itself
      double share = 1;
      for (int i = 0; i < order; ++i) share *= static_cast<double>(a[c]) / order;
      w[c] = share;
    }
    o.carry.push_back(w);
  }
  if (order >= 3) o.basis = std::make_shared<const TetBasis>(make_tet_basis(order));
  return o;
}

Eigen::VectorXd element_coefficients(const ElementOrder& order, const ElementPoints& lagrange) {
  if (order.order >= 3) return tet_jacobian_coefficients(*order.basis, to_bezier(order.basis->conversion, lagrange));
  const Tet10Nodes nodes = lagrange;
  const TetJacobianCoefficients n = tet_jacobian_bezier(tet_lagrange_to_bezier(nodes));
  return Eigen::Map<const Eigen::VectorXd>(n.data(), static_cast<Eigen::Index>(n.size()));
}

NodeSpan node_span(const ElementOrder& order, const ElementPoints& lagrange, int local) {
  NodeSpan span;
  const MultiIndex& a = order.lattice[static_cast<std::size_t>(local)];
  std::vector<int> support;
  for (int c = 0; c < 4; ++c)
    if (a[c] > 0) support.push_back(c);
  if (support.size() == 2)  // an edge node: its corners in kTetEdge order
    for (const auto& e : kTetEdge)
      if ((e[0] == support[0] && e[1] == support[1]) || (e[0] == support[1] && e[1] == support[0]))
        support = {e[0], e[1]};
  if (support.size() != 2 && support.size() != 3) return span;
  span.corners = static_cast<int>(support.size());
  for (int i = 0; i < span.corners; ++i) {
    span.x[i] = lagrange.row(support[i]).transpose();
    span.centre[i] = static_cast<double>(a[support[i]]) / order.order;
  }
  span.half_width = kSpanWidth / order.order;
  return span;
}

bool within_span(const NodeSpan& span, const Eigen::Vector3d& p) {
  if (span.corners == 2) {
    const Eigen::Vector3d chord = span.x[1] - span.x[0];
    const double along = (p - span.x[0]).dot(chord) / chord.squaredNorm();
    return !(along < span.centre[1] - span.half_width || along > span.centre[1] + span.half_width);
  }
  if (span.corners != 3) return true;
  Eigen::Matrix<double, 3, 2> e;
  e << span.x[1] - span.x[0], span.x[2] - span.x[0];
  const Eigen::Vector2d st = (e.transpose() * e).ldlt().solve(e.transpose() * (p - span.x[0]));
  const double weight[3] = {1 - st(0) - st(1), st(0), st(1)};
  for (int i = 0; i < 3; ++i)
    if (!(std::abs(weight[i] - span.centre[i]) <= span.half_width)) return false;
  return true;
}

}  // namespace detail
}  // namespace curvemesh
