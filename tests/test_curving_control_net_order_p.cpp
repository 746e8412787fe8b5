// The order-p control net's sub-simplices (bezier/order_p.h): p³ sub-tets tiling the net (their
// signed volumes sum to the volume the net's boundary sub-triangles enclose, for any control
// points), each 1/p³ of a straight tet, and for p = 2 the P2 control net's own sub-tets.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <random>
#include <set>

#include "curvemesh/bezier/order_p.h"
#include "curvemesh/curving/control_net.h"

using namespace curvemesh;

namespace {

double volume(const ElementPoints& x, int a, int b, int c, int d) {
  const Eigen::Vector3d u = (x.row(b) - x.row(a)).transpose(), v = (x.row(c) - x.row(a)).transpose(),
                        w = (x.row(d) - x.row(a)).transpose();
  return u.dot(v.cross(w)) / 6;
}

ElementPoints straight_lattice(const Eigen::Matrix<double, 4, 3>& corner, int p) {
  const std::vector<MultiIndex> lattice = tet_lattice(p);
  ElementPoints x(static_cast<Eigen::Index>(lattice.size()), 3);
  for (std::size_t k = 0; k < lattice.size(); ++k) {
    x.row(static_cast<Eigen::Index>(k)).setZero();
    for (int i = 0; i < 4; ++i) x.row(static_cast<Eigen::Index>(k)) += lattice[k][i] * corner.row(i) / p;
  }
  return x;
}

// Volume enclosed by the control net's boundary: the order-p sub-triangles of the 4 faces,
// oriented outwards (divergence theorem: Σ a · (b × c) / 6).
double boundary_volume(const ElementPoints& x, int p) {
  static constexpr int kFace[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};  // outward
  const std::vector<MultiIndex> tet = tet_lattice(p), tri = tri_lattice(p);
  const ElementIndices sub = tri_sub_tris(p);
  double v = 0;
  for (const auto& f : kFace) {
    std::vector<int> node(tri.size());  // triangle node k -> tet node
    for (std::size_t k = 0; k < tri.size(); ++k) {
      MultiIndex a{0, 0, 0, 0};
      for (int j = 0; j < 3; ++j) a[f[j]] = tri[k][j];
      node[k] = static_cast<int>(std::find(tet.begin(), tet.end(), a) - tet.begin());
    }
    for (Eigen::Index s = 0; s < sub.rows(); ++s) {
      const Eigen::Vector3d a = x.row(node[sub(s, 0)]).transpose(), b = x.row(node[sub(s, 1)]).transpose(),
                            c = x.row(node[sub(s, 2)]).transpose();
      v += a.dot(b.cross(c)) / 6;
    }
  }
  return v;
}

std::set<std::vector<int>> as_sets(const Eigen::Ref<const ElementIndices>& rows) {
  std::set<std::vector<int>> out;
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    std::vector<int> v(rows.row(r).data(), rows.row(r).data() + rows.cols());
    std::sort(v.begin(), v.end());
    out.insert(v);
  }
  return out;
}

}  // namespace

TEST(CurvingControlNetOrderP, SubTetsOfAStraightTetAreEqualAndPositive) {
  Eigen::Matrix<double, 4, 3> corner;
  corner << 0, 0, 0, 1, 0.1, 0, 0.3, 0.9, 0.1, 0.2, 0.3, 0.8;
  const ElementPoints x1 = straight_lattice(corner, 1);
  const double whole = volume(x1, 0, 1, 2, 3);
  ASSERT_GT(whole, 0);
  for (int p = 1; p <= 5; ++p)
    for (int diagonal = 0; diagonal < 3; ++diagonal) {
      const ElementIndices sub = tet_sub_tets(p, diagonal);
      ASSERT_EQ(sub.rows(), p * p * p);
      EXPECT_EQ(static_cast<long>(as_sets(sub).size()), p * p * p) << "a sub-tet twice";
      const ElementPoints x = straight_lattice(corner, p);
      std::set<int> used(sub.data(), sub.data() + sub.size());
      EXPECT_EQ(static_cast<int>(used.size()), tet_node_count(p));
      for (Eigen::Index s = 0; s < sub.rows(); ++s)
        ASSERT_NEAR(volume(x, sub(s, 0), sub(s, 1), sub(s, 2), sub(s, 3)), whole / (p * p * p), 1e-14)
            << p << " " << diagonal << " " << s;
      EXPECT_EQ(tri_sub_tris(p).rows(), p * p);
    }
}

TEST(CurvingControlNetOrderP, SubTetVolumesSumToTheNetsBoundaryVolume) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  Eigen::Matrix<double, 4, 3> corner;
  corner << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  for (int p = 1; p <= 5; ++p)
    for (int diagonal = 0; diagonal < 3; ++diagonal)
      for (int trial = 0; trial < 5; ++trial) {
        ElementPoints x = straight_lattice(corner, p);
        for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] += u(rng);  // curved, all nodes moved
        const ElementIndices sub = tet_sub_tets(p, diagonal);
        double sum = 0;
        for (Eigen::Index s = 0; s < sub.rows(); ++s) sum += volume(x, sub(s, 0), sub(s, 1), sub(s, 2), sub(s, 3));
        EXPECT_NEAR(sum, boundary_volume(x, p), 1e-13) << p << " " << diagonal;
      }
}

TEST(CurvingControlNetOrderP, P2IsTheP2ControlNet) {
  for (int diagonal = 0; diagonal < 3; ++diagonal) {
    const Eigen::Matrix<int, 8, 4, Eigen::RowMajor> p2 = local_sub_tets(diagonal);
    EXPECT_EQ(as_sets(tet_sub_tets(2, diagonal)), as_sets(ElementIndices(p2))) << diagonal;
  }
  const Eigen::Matrix<int, 4, 3, Eigen::RowMajor> tris = local_sub_tris();
  EXPECT_EQ(as_sets(tri_sub_tris(2)), as_sets(ElementIndices(tris)));
}
