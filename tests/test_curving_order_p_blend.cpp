// edge_blend (curving/order_p_nodes.h), the face-node placement of order-p boundary triangles from
// their curved edges: it reproduces quadratic triangles, and on a sphere the face nodes projected
// from it keep the order's convergence rate and a well-spread curved triangle.
#include <gtest/gtest.h>

#include <cmath>

#include "curvemesh/bezier/order_p.h"
#include "curvemesh/curving/order_p_nodes.h"

namespace curvemesh {
namespace {

using Eigen::RowVector3d;

bool inner(const MultiIndex& a) { return a[0] > 0 && a[1] > 0 && a[2] > 0; }

TEST(OrderPEdgeBlend, ReproducesQuadraticTriangles) {
  const RowVector3d x[3] = {{0, 0, 0}, {1, 0.2, 0}, {0.1, 1, 0.3}};
  const RowVector3d c[3] = {{0.3, -0.2, 0.5}, {-0.4, 0.1, 0.2}, {0.2, 0.6, -0.3}};  // bubbles 01 12 02
  auto f = [&](const MultiIndex& a, int p) {
    const double l0 = double(a[0]) / p, l1 = double(a[1]) / p, l2 = double(a[2]) / p;
    return RowVector3d(l0 * x[0] + l1 * x[1] + l2 * x[2] + l0 * l1 * c[0] + l1 * l2 * c[1] + l0 * l2 * c[2]);
  };
  for (int p : {2, 3, 4, 5, 6}) {
    const std::vector<MultiIndex> lattice = tri_lattice(p);
    ElementPoints nodes(lattice.size(), 3);
    for (size_t k = 0; k < lattice.size(); ++k) nodes.row(k) = inner(lattice[k]) ? RowVector3d(9, 9, 9) : f(lattice[k], p);
    const ElementPoints b = edge_blend(lattice, p, nodes);
    for (size_t k = 0; k < lattice.size(); ++k) {
      const RowVector3d expected = inner(lattice[k]) ? f(lattice[k], p) : RowVector3d(nodes.row(k));
      EXPECT_LT((b.row(k) - expected).norm(), 1e-13) << "p=" << p << " node " << k;
    }
  }
}

// A spherical triangle of size h on the unit sphere: edge nodes at equal angles on the great
// circles, face nodes the projections (radial) of edge_blend. Max | |x(λ)| - 1 | of its order-p
// interpolant over a fine lattice, and its spread (curved_triangle_spread).
struct SphereTriangle {
  double deviation = 0, spread = 0;
};

RowVector3d slerp(const RowVector3d& a, const RowVector3d& b, double t) {
  const double w = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
  return (std::sin((1 - t) * w) * a + std::sin(t * w) * b) / std::sin(w);
}

SphereTriangle sphere_triangle(int p, double h) {
  // A scalene triangle near (0.3, 0.5, 0.81) (no symmetry to hide an error).
  const RowVector3d centre = RowVector3d(0.3, 0.5, 0.81).normalized();
  const RowVector3d u = centre.cross(RowVector3d(0, 0, 1)).normalized(), v = centre.cross(u);
  const RowVector3d corner[3] = {(centre + h * (-0.5 * u - 0.3 * v)).normalized(),
                                 (centre + h * (0.6 * u - 0.4 * v)).normalized(),
                                 (centre + h * (0.1 * u + 0.7 * v)).normalized()};
  const std::vector<MultiIndex> lattice = tri_lattice(p);
  ElementPoints nodes(lattice.size(), 3);
  for (size_t k = 0; k < lattice.size(); ++k) {
    const MultiIndex& a = lattice[k];
    int i = -1, j = -1;
    for (int c = 0; c < 3; ++c)
      if (a[c] > 0) (i < 0 ? i : j) = c;
    if (inner(a)) nodes.row(k) = RowVector3d::Zero();
    else if (j < 0) nodes.row(k) = corner[i];
    else nodes.row(k) = slerp(corner[i], corner[j], double(a[j]) / p);
  }
  ElementPoints b = edge_blend(lattice, p, nodes);
  for (size_t k = 0; k < lattice.size(); ++k)
    if (inner(lattice[k])) b.row(k).normalize();
  const SimplexConversion conversion = make_tri_conversion(p);
  const ElementPoints control = conversion.to_bezier * b;
  SphereTriangle r;
  const int fine = 6 * p;
  for (const MultiIndex& s : tri_lattice(fine)) {
    const Eigen::Vector4d lambda(double(s[0]) / fine, double(s[1]) / fine, double(s[2]) / fine, 0);
    RowVector3d q = RowVector3d::Zero();
    for (size_t k = 0; k < lattice.size(); ++k) q += bernstein(lattice[k], lambda) * control.row(k);
    r.deviation = std::max(r.deviation, std::abs(q.norm() - 1));
  }
  r.spread = curved_triangle_spread(make_tri_basis(p), b);
  return r;
}

TEST(OrderPEdgeBlend, SphereFaceNodesKeepTheOrderRateAndSpreadWell) {
  // Expected: h^(p+1), or better (the even orders gain one on a sphere); a face node off the
  // edges' map by O(h^3) (P4's earlier quadratic through the middle edge nodes) caps it at h^4.
  for (int p : {2, 3, 4}) {
    const SphereTriangle coarse = sphere_triangle(p, 0.2), fine = sphere_triangle(p, 0.1);
    const double rate = std::log2(coarse.deviation / fine.deviation);
    EXPECT_GT(rate, p + 0.8) << "p=" << p << " deviation " << coarse.deviation << " -> " << fine.deviation;
    EXPECT_GT(coarse.spread, 0.9) << "p=" << p;
    EXPECT_GT(fine.spread, 0.9) << "p=" << p;
  }
}

}  // namespace
}  // namespace curvemesh
