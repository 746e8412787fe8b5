// The curved volume from the Bézier coefficients of det J against exact volumes.
#include <gtest/gtest.h>

#include <cmath>

#include "curvemesh/quality/curved_volume.h"

namespace curvemesh {
namespace {

Tet10Nodes straight_tet(const Eigen::Matrix<double, 4, 3>& corners) {
  Tet10Nodes nodes;
  nodes.topRows<4>() = corners;
  for (int e = 0; e < 6; ++e)
    nodes.row(4 + e) = 0.5 * (corners.row(kTetEdge[e][0]) + corners.row(kTetEdge[e][1]));
  return nodes;
}

TEST(QualityCurvedVolume, StraightTetHasItsLinearVolume) {
  Eigen::Matrix<double, 4, 3> c;
  c << 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, 5;
  EXPECT_NEAR(tet_curved_volume(straight_tet(c)), 2.0 * 3.0 * 5.0 / 6.0, 1e-12);
}

// Moving the mid-node of edge (0,1) by d along -z bends the face z = 0 into z = -4 d λ0 λ1 (its control
// point moves by 2d), which adds ∫ 4 d λ0 λ1 dA = d · area / 3 below that face (∫ λ0 λ1 dA = area / 12).
TEST(QualityCurvedVolume, BentEdgeAddsTheBulgeVolume) {
  Eigen::Matrix<double, 4, 3> c;
  c << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  Tet10Nodes nodes = straight_tet(c);
  const double d = 0.1;
  nodes(4, 2) -= d;  // mid-node of edge (0,1) moved below the face z = 0
  // Face (0,1,3) lies in the plane y = 0 and bends within it, which adds no volume.
  EXPECT_NEAR(tet_curved_volume(nodes), 1.0 / 6.0 + d * 0.5 / 3.0, 1e-12);
}

TEST(QualityCurvedVolume, MeshVolumeSumsElements) {
  Eigen::Matrix<double, 4, 3> c;
  c << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  const Tet10Nodes one = straight_tet(c);
  Points nodes(10, 3);
  for (int i = 0; i < 10; ++i) nodes.row(i) = one.row(i);
  Tets10 tets(2, 10);
  for (int i = 0; i < 10; ++i) tets(0, i) = tets(1, i) = i;
  EXPECT_NEAR(mesh_curved_volume(nodes, tets), 2.0 / 6.0, 1e-12);
}

}  // namespace
}  // namespace curvemesh
