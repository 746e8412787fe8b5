// The order-p node layout and curving loop on analytic targets (no CAD): shared nodes agree
// between elements, and on a sphere-in-box whose thin layer boundary-only P3/P4 curving inverts,
// the loop gives a certified mesh with every boundary node on the sphere.
#include <gtest/gtest.h>

#include <set>

#include "curvemesh/bezier/order_p.h"
#include "curvemesh/curving/curving_order_p.h"
#include "curvemesh/curving/order_p_nodes.h"
#include "curvemesh/quality/certify.h"
#include "curving_test_meshes.h"

namespace curvemesh {
namespace {

Eigen::RowVector3d lattice_point(const Points& corners, const int* ids, int n, const MultiIndex& a, int p) {
  Eigen::RowVector3d q = Eigen::RowVector3d::Zero();
  for (int i = 0; i < n; ++i) q += a[i] * corners.row(ids[i]);
  return q / p;
}

TEST(CurvingOrderP, LayoutNamesEachNodeOnceAndSharedNodesAgree) {
  const TetMesh mesh = test::cube_mesh(2);
  for (int p : {2, 3, 4}) {
    const OrderPLayout l = order_p_layout(mesh, p);
    const Points x = straight_nodes(mesh, l);
    ASSERT_EQ(l.tet_nodes.cols(), tet_node_count(p));
    ASSERT_EQ(l.tri_nodes.cols(), tri_node_count(p));
    std::vector<char> used(l.num_nodes, 0);
    const std::vector<MultiIndex> tet = tet_lattice(p), tri = tri_lattice(p);
    for (Eigen::Index t = 0; t < mesh.tets.rows(); ++t) {
      std::set<int> distinct;
      for (size_t k = 0; k < tet.size(); ++k) {
        const int node = l.tet_nodes(t, k);
        ASSERT_GE(node, 0);
        ASSERT_LT(node, l.num_nodes);
        used[node] = 1;
        distinct.insert(node);
        // Every element sees the node where its own lattice puts it: the name is consistent.
        EXPECT_LT((x.row(node) - lattice_point(mesh.vertices, mesh.tets.row(t).data(), 4, tet[k], p)).norm(), 1e-14)
            << "p=" << p << " tet " << t << " node " << k;
      }
      EXPECT_EQ(distinct.size(), tet.size());
    }
    for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f)
      for (size_t k = 0; k < tri.size(); ++k)
        EXPECT_LT((x.row(l.tri_nodes(f, k)) -
                   lattice_point(mesh.vertices, mesh.boundary_triangles.row(f).data(), 3, tri[k], p)).norm(), 1e-14);
    EXPECT_EQ(std::count(used.begin(), used.end(), 1), l.num_nodes) << "p=" << p;
    // Euler: nodes = V + (p-1) E + (p-1)(p-2)/2 F + (p-1)(p-2)(p-3)/6 T.
    EXPECT_EQ(l.num_nodes, mesh.vertices.rows() + (p - 1) * l.edges.edges.rows() +
                               (p >= 3 ? (p - 1) * (p - 2) / 2 * l.faces.rows() : 0) +
                               (p - 1) * (p - 2) * (p - 3) / 6 * mesh.tets.rows());
  }
}

// Boundary nodes of the inner faces (tag 2) projected radially onto the sphere.
OrderPTargets sphere_targets(const TetMesh& mesh, const OrderPLayout& l, double radius) {
  OrderPTargets t;
  t.position = straight_nodes(mesh, l);
  t.param = Params::Zero(l.num_nodes, 2);
  t.boundary.assign(l.num_nodes, 0);
  t.unplaced.assign(l.num_nodes, 0);
  for (Eigen::Index f = 0; f < l.tri_nodes.rows(); ++f)
    for (Eigen::Index k = 0; k < l.tri_nodes.cols(); ++k) {
      const int node = l.tri_nodes(f, k);
      t.boundary[node] = 1;
      if (mesh.boundary_face(f) == 2) t.position.row(node) = radius * t.position.row(node).normalized();
    }
  return t;
}

int not_certified(const HighOrderTetMesh& m) {
  const CertificationResult c = certify(m.nodes, m.tets, make_tet_basis(m.order));
  return c.invalid + c.undecided;
}

TEST(CurvingOrderP, SphereInBoxLoopIsCertifiedWhereBoundaryOnlyInverts) {
  const double radius = 0.5;
  const TetMesh mesh = test::sphere_in_box(6, radius, 3.0);  // thin first layer around the void
  for (int p : {3, 4}) {
    const OrderPLayout l = order_p_layout(mesh, p);
    const OrderPTargets targets = sphere_targets(mesh, l, radius);
    CurvingOptions options;
    options.mode = CurveMode::boundary_only;
    const HighOrderCurvingResult naive = curve_mesh_order_p(mesh, l, targets, options, silent_log());
    EXPECT_GT(not_certified(naive.mesh), 0) << "p=" << p;
    options.mode = CurveMode::elastic;
    options.threads = 2;
    const HighOrderCurvingResult r = curve_mesh_order_p(mesh, l, targets, options, silent_log());
    EXPECT_TRUE(r.report.converged) << "p=" << p;
    EXPECT_EQ(not_certified(r.mesh), 0) << "p=" << p;
    EXPECT_EQ(r.mesh.order, p);
    double off = 0, interior_motion = 0;
    for (int i = 0; i < l.num_nodes; ++i) {
      if (targets.boundary[i]) off = std::max(off, (r.mesh.nodes.row(i) - targets.position.row(i)).norm());
      else interior_motion = std::max(interior_motion, (r.mesh.nodes.row(i) - targets.position.row(i)).norm());
    }
    EXPECT_EQ(off, 0.0);
    EXPECT_GT(interior_motion, 0.0);  // the loop moved the interior, boundary-only could not
    // Deterministic for any thread count.
    options.threads = 1;
    EXPECT_EQ(curve_mesh_order_p(mesh, l, targets, options, silent_log()).mesh.nodes, r.mesh.nodes);
  }
}

}  // namespace
}  // namespace curvemesh
