// Control net: edge numbering, Lagrange <-> Bézier conversion, sub-tet and sub-triangle splits.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <random>

#include "curvemesh/curving/control_net.h"
#include "curving_test_meshes.h"

namespace curvemesh {
namespace {

TEST(CurvingControlNet, EdgesAreUniqueSortedAndSatisfyEuler) {
  const TetMesh mesh = test::cube_mesh(3);
  const MeshEdges e = mesh_edges(mesh.tets, mesh.boundary_triangles);
  for (Eigen::Index i = 0; i < e.edges.rows(); ++i) {
    EXPECT_LT(e.edges(i, 0), e.edges(i, 1));
    if (i > 0) {
      EXPECT_TRUE(e.edges(i - 1, 0) < e.edges(i, 0) ||
                  (e.edges(i - 1, 0) == e.edges(i, 0) && e.edges(i - 1, 1) < e.edges(i, 1)));
    }
  }
  for (Eigen::Index t = 0; t < mesh.tets.rows(); ++t)
    for (int k = 0; k < 6; ++k) {
      const int id = e.tet_edges(t, k);
      const int a = mesh.tets(t, kTetEdge[k][0]), b = mesh.tets(t, kTetEdge[k][1]);
      EXPECT_EQ(e.edges(id, 0), std::min(a, b));
      EXPECT_EQ(e.edges(id, 1), std::max(a, b));
    }
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(e.tri_edges(f, k), find_edge(e.edges, mesh.boundary_triangles(f, kTriEdge[k][1]),
                                             mesh.boundary_triangles(f, kTriEdge[k][0])));
  // Euler characteristic of a ball: V - E + F - T = 1, with F = (4T + Fb) / 2.
  const long long V = mesh.vertices.rows(), T = mesh.tets.rows(), Fb = mesh.boundary_triangles.rows();
  const long long F = (4 * T + Fb) / 2;
  EXPECT_EQ(V - e.edges.rows() + F - T, 1);
  EXPECT_EQ(find_edge(e.edges, 0, static_cast<int>(V) - 1), -1);
}

TEST(CurvingControlNet, LagrangeBezierRoundTrip) {
  const TetMesh mesh = test::cube_mesh(2);
  const MeshEdges e = mesh_edges(mesh.tets, mesh.boundary_triangles);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-0.2, 0.2);
  Points lagrange = straight_control_points(mesh.vertices, e.edges);
  for (Eigen::Index i = mesh.vertices.rows(); i < lagrange.rows(); ++i)
    for (int c = 0; c < 3; ++c) lagrange(i, c) += d(rng);
  const Points bezier = bezier_from_lagrange(lagrange, e.edges);
  const Points back = lagrange_from_bezier(bezier, e.edges);
  EXPECT_LT((back - lagrange).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_EQ((bezier.topRows(mesh.vertices.rows()) - mesh.vertices).cwiseAbs().maxCoeff(), 0.0);
  // The quadratic Bézier edge x(s) = (1-s)^2 xi + 2 s (1-s) P + s^2 xj passes through m at s = 1/2.
  for (Eigen::Index k = 0; k < e.edges.rows(); ++k) {
    const Eigen::RowVector3d xi = bezier.row(e.edges(k, 0)), xj = bezier.row(e.edges(k, 1));
    const Eigen::RowVector3d mid = 0.25 * xi + 0.5 * bezier.row(mesh.vertices.rows() + k) + 0.25 * xj;
    EXPECT_LT((mid - lagrange.row(mesh.vertices.rows() + k)).norm(), 1e-14);
  }
  // A straight edge's control point is its midpoint.
  const Points straight = straight_control_points(mesh.vertices, e.edges);
  EXPECT_LT((bezier_from_lagrange(straight, e.edges) - straight).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(CurvingControlNet, SubTetsOfAStraightTetArePositiveAndTileIt) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-1, 1);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix<double, 10, 3> x;
    for (int i = 0; i < 4; ++i)
      for (int c = 0; c < 3; ++c) x(i, c) = d(rng);
    if (tet_volume(x.row(0), x.row(1), x.row(2), x.row(3)) < 0) x.row(2).swap(x.row(3));
    const double vol = tet_volume(x.row(0), x.row(1), x.row(2), x.row(3));
    if (vol < 1e-3) continue;
    for (int k = 0; k < 6; ++k) x.row(4 + k) = 0.5 * (x.row(kTetEdge[k][0]) + x.row(kTetEdge[k][1]));
    for (int diag = 0; diag < 3; ++diag) {
      const auto s = local_sub_tets(diag);
      double sum = 0;
      for (int r = 0; r < 8; ++r) {
        const double v = tet_volume(x.row(s(r, 0)), x.row(s(r, 1)), x.row(s(r, 2)), x.row(s(r, 3)));
        EXPECT_GT(v, 0);
        if (r < 4) {
          EXPECT_NEAR(v, vol / 8, 1e-12);
        }
        sum += v;
      }
      EXPECT_NEAR(sum, vol, 1e-12 * vol);
    }
  }
}

TEST(CurvingControlNet, MeshControlNetIsConformingAndUsesShortestDiagonal) {
  // A sheared cube so that the three octahedron diagonals have different lengths.
  TetMesh mesh = test::structured_mesh(
      3, [](int, int, int) { return true; },
      [](const Eigen::RowVector3d& p) { return Eigen::RowVector3d(p.x() + 0.4 * p.y(), p.y() + 0.2 * p.z(), p.z()); },
      [](const Eigen::RowVector3d&) { return 1; });
  const ControlNet net = build_control_net(mesh);
  const Points ctrl = straight_control_points(mesh.vertices, net.edges.edges);
  ASSERT_EQ(net.sub_tets.rows(), 8 * mesh.tets.rows());
  ASSERT_EQ(net.sub_tris.rows(), 4 * mesh.boundary_triangles.rows());
  const Eigen::VectorXd sub = tet_volumes(ctrl, net.sub_tets);
  const Eigen::VectorXd lin = tet_volumes(mesh.vertices, mesh.tets);
  EXPECT_GT(sub.minCoeff(), 0);
  EXPECT_NEAR(sub.sum(), lin.sum(), 1e-12);
  for (Eigen::Index t = 0; t < mesh.tets.rows(); ++t) {
    EXPECT_NEAR(sub.segment<8>(8 * t).sum(), lin(t), 1e-14);
    // The octahedron sub-tets (rows 4..7) share the chosen diagonal: their first two nodes.
    const int a = net.sub_tets(8 * t + 4, 0), b = net.sub_tets(8 * t + 4, 1);
    const double chosen = (ctrl.row(a) - ctrl.row(b)).norm();
    const int pairs[3][2] = {{4, 8}, {5, 7}, {6, 9}};
    for (const auto& p : pairs)
      EXPECT_LE(chosen, (ctrl.row(net.tet_nodes(t, p[0])) - ctrl.row(net.tet_nodes(t, p[1]))).norm() + 1e-15);
  }
  // Conformity: every sub-tet face is shared by two sub-tets, except the boundary sub-triangles.
  std::map<std::array<int, 3>, int> count;
  const int opp[4][3] = {{1, 3, 2}, {0, 2, 3}, {0, 3, 1}, {0, 1, 2}};
  for (Eigen::Index t = 0; t < net.sub_tets.rows(); ++t)
    for (const auto& o : opp) {
      std::array<int, 3> k = {net.sub_tets(t, o[0]), net.sub_tets(t, o[1]), net.sub_tets(t, o[2])};
      std::sort(k.begin(), k.end());
      ++count[k];
    }
  std::map<std::array<int, 3>, int> boundary;
  for (Eigen::Index f = 0; f < net.sub_tris.rows(); ++f) {
    std::array<int, 3> k = {net.sub_tris(f, 0), net.sub_tris(f, 1), net.sub_tris(f, 2)};
    std::sort(k.begin(), k.end());
    ++boundary[k];
  }
  int once = 0;
  for (const auto& [k, c] : count) {
    EXPECT_TRUE(c == 1 || c == 2);
    if (c == 1) {
      ++once;
      EXPECT_EQ(boundary.count(k), 1u);
    }
  }
  EXPECT_EQ(once, static_cast<int>(net.sub_tris.rows()));
  // Sub-triangles keep the orientation of their triangle and tile it.
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f) {
    auto area = [&](const Points& p, int a, int b, int c) {
      return Eigen::RowVector3d((p.row(b) - p.row(a)).cross(p.row(c) - p.row(a)) / 2);
    };
    const Eigen::RowVector3d whole = area(mesh.vertices, mesh.boundary_triangles(f, 0), mesh.boundary_triangles(f, 1),
                                          mesh.boundary_triangles(f, 2));
    Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
    for (int r = 0; r < 4; ++r) {
      const Eigen::RowVector3d a = area(ctrl, net.sub_tris(4 * f + r, 0), net.sub_tris(4 * f + r, 1),
                                        net.sub_tris(4 * f + r, 2));
      EXPECT_GT(a.dot(whole), 0);
      sum += a;
    }
    EXPECT_LT((sum - whole).norm(), 1e-14);
  }
}

}  // namespace
}  // namespace curvemesh
