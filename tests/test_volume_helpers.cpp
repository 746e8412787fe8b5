// Pure helpers: signed tet volumes and boundary-face extraction on tiny hand-made meshes.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "curvemesh/core/error.h"
#include "curvemesh/volume/volume.h"

namespace curvemesh {
namespace {

Points two_tet_points() {
  Points p(5, 3);
  p << 0, 0, 0,  //
      1, 0, 0,   //
      0, 1, 0,   //
      0, 0, 1,   //
      1, 1, 1;
  return p;
}

TEST(VolumeHelpers, SignedVolumes) {
  const Points p = two_tet_points();
  Tets t(2, 4);
  t << 0, 1, 2, 3,  //
      0, 2, 1, 3;   // same tet, reversed
  const Eigen::VectorXd v = tet_volumes(p, t);
  EXPECT_DOUBLE_EQ(v(0), 1.0 / 6);
  EXPECT_DOUBLE_EQ(v(1), -1.0 / 6);
  EXPECT_DOUBLE_EQ(mesh_volume_sum(p, t), 0.0);
}

TEST(VolumeHelpers, BoundaryOfOneTetPointsOutward) {
  const Points p = two_tet_points();
  Tets t(1, 4);
  t << 0, 1, 2, 3;
  const Tris f = boundary_faces(t);
  ASSERT_EQ(f.rows(), 4);
  const Eigen::RowVector3d centroid = 0.25 * (p.row(0) + p.row(1) + p.row(2) + p.row(3));
  for (int i = 0; i < 4; ++i) {
    const Eigen::RowVector3d a = p.row(f(i, 0)), b = p.row(f(i, 1)), c = p.row(f(i, 2));
    const Eigen::RowVector3d n = (b - a).cross(c - a);
    EXPECT_GT(n.dot(a - centroid), 0) << "face " << i;
    EXPECT_LT(f(i, 0), f(i, 1));  // smallest vertex first
    EXPECT_LT(f(i, 0), f(i, 2));
  }
  EXPECT_EQ(f, canonical_triangles(f));  // already sorted
}

TEST(VolumeHelpers, SharedFaceAndRegions) {
  Tets t(2, 4);
  t << 0, 1, 2, 3,  //
      1, 2, 3, 4;   // shares face {1,2,3}
  EXPECT_EQ(boundary_faces(t).rows(), 6);
  Tags region(2);
  region << 2, 1;
  Tags in, out;
  const Tris f = boundary_faces(t, region, &in, &out);
  ASSERT_EQ(f.rows(), 7);
  int interfaces = 0;
  for (int i = 0; i < f.rows(); ++i) {
    if (out(i) == 0) continue;
    ++interfaces;
    EXPECT_EQ(in(i), 1);  // oriented out of the smaller region: out of tet 1, i.e. towards vertex 0
    EXPECT_EQ(out(i), 2);
    const Points p = two_tet_points();
    const Eigen::RowVector3d a = p.row(f(i, 0)), b = p.row(f(i, 1)), c = p.row(f(i, 2));
    EXPECT_GT((b - a).cross(c - a).dot(p.row(0) - a), 0);
  }
  EXPECT_EQ(interfaces, 1);
}

TEST(VolumeHelpers, NonManifoldFaceThrows) {
  Tets t(3, 4);
  t << 0, 1, 2, 3,  //
      1, 2, 3, 4,   //
      1, 2, 3, 5;
  EXPECT_THROW(boundary_faces(t), Error);
}

TEST(VolumeHelpers, CanonicalTrianglesKeepsOrientation) {
  Tris a(2, 3), b(2, 3);
  a << 5, 3, 4,  //
      2, 9, 1;
  b << 1, 2, 9,  //
      3, 4, 5;
  EXPECT_EQ(canonical_triangles(a), b);
  Tris flipped(1, 3);
  flipped << 3, 5, 4;
  Tris expect(1, 3);
  expect << 3, 5, 4;
  EXPECT_EQ(canonical_triangles(flipped), expect);
}

}  // namespace
}  // namespace curvemesh
