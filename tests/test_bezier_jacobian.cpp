// Bézier coefficients of det J for P2 tets and triangles against finite differences and the
// directly evaluated Lagrange map.
#include <gtest/gtest.h>

#include "curvemesh/bezier/bezier.h"
#include "quality_test_util.h"

using namespace curvemesh;

TEST(QualityBezier, JacobianFieldMatchesFiniteDifferences) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 200; ++trial) {
    const Tet10Nodes x = qtest::random_curved_tet(rng, 0.3);
    const TetJacobianField g = tet_jacobian_field(tet_lagrange_to_bezier(x));
    const Eigen::Vector4d l = qtest::random_lambda(rng);
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector4d dl = Eigen::Vector4d::Zero();
      dl(k + 1) = h, dl(0) = -h;  // step in ξ_k
      const Eigen::Vector3d fd = (qtest::p2_map(x, l + dl) - qtest::p2_map(x, l - dl)) / (2 * h);
      ASSERT_LT((fd - tet_jacobian_at(g, l).col(k)).norm(), 1e-8) << trial;
    }
  }
}

TEST(QualityBezier, CoefficientsReproduceDetJ) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 300; ++trial) {
    const Tet10Nodes x = qtest::random_curved_tet(rng, 0.6);
    const TetJacobianCoefficients n = tet_jacobian_bezier(tet_lagrange_to_bezier(x));
    for (int i = 0; i < 4; ++i)  // corner coefficients are the corner values
      ASSERT_NEAR(n[i], qtest::p2_jacobian(x, Eigen::Vector4d::Unit(i)).determinant(), 1e-12);
    for (int s = 0; s < 10; ++s) {
      const Eigen::Vector4d l = qtest::random_lambda(rng);
      ASSERT_NEAR(eval_tet_bezier(n, l), qtest::p2_jacobian(x, l).determinant(), 1e-12) << trial;
    }
  }
}

TEST(QualityBezier, StraightTetHasConstantCoefficients) {
  std::mt19937 rng(3);
  const Tet10Nodes x = qtest::random_curved_tet(rng, 0.0);
  const Eigen::Vector3d e1 = (x.row(1) - x.row(0)).transpose(), e2 = (x.row(2) - x.row(0)).transpose(),
                        e3 = (x.row(3) - x.row(0)).transpose();
  const double six_volume = e1.dot(e2.cross(e3));
  ASSERT_GT(six_volume, 0);
  for (double v : tet_jacobian_bezier(tet_lagrange_to_bezier(x))) EXPECT_NEAR(v, six_volume, 1e-14);
  // Round trip Lagrange <-> Bézier.
  const Tet10Nodes y = qtest::random_curved_tet(rng, 0.5);
  EXPECT_LT((tet_bezier_to_lagrange(tet_lagrange_to_bezier(y)) - y).norm(), 1e-15);
}

TEST(QualityBezier, SubdivisionIsExact) {
  std::mt19937 rng(4);
  const Tet10Nodes x = qtest::random_curved_tet(rng, 0.5);
  const TetJacobianField g = tet_jacobian_field(tet_lagrange_to_bezier(x));
  const TetJacobianCoefficients parent = tet_jacobian_bezier_on(g, SubTet::Identity());
  double child_volume = 0;
  for (const SubTet& c : subdivide(SubTet::Identity())) {
    const TetJacobianCoefficients n = tet_jacobian_bezier_on(g, c);
    for (int s = 0; s < 20; ++s) {
      const Eigen::Vector4d mu = qtest::random_lambda(rng);
      const Eigen::Vector4d l = c.transpose() * mu;  // child barycentric -> reference barycentric
      ASSERT_NEAR(eval_tet_bezier(n, mu), eval_tet_bezier(parent, l), 1e-12);
    }
    // Children tile the parent: volumes in ξ sum to 1/6.
    Eigen::Matrix3d e;
    for (int k = 0; k < 3; ++k) e.col(k) = (c.row(k + 1) - c.row(0)).tail<3>().transpose();
    child_volume += std::abs(e.determinant()) / 6;
  }
  EXPECT_NEAR(child_volume, 1.0 / 6, 1e-15);
}

namespace {
Eigen::Vector3d tri_map(const Tri6Nodes& x, const Eigen::Vector3d& l) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) p += l(i) * (2 * l(i) - 1) * x.row(i).transpose();
  for (int k = 0; k < 3; ++k) p += 4 * l(kTriEdge[k][0]) * l(kTriEdge[k][1]) * x.row(3 + k).transpose();
  return p;
}
Tri6Nodes random_curved_tri(std::mt19937& rng, double amplitude, bool planar) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Tri6Nodes x;
  x.row(0) << 0, 0, 0;
  x.row(1) << 1, 0.1, planar ? 0 : 0.2;
  x.row(2) << 0.2, 0.9, planar ? 0 : 0.3;
  for (int k = 0; k < 3; ++k) {
    x.row(3 + k) = 0.5 * (x.row(kTriEdge[k][0]) + x.row(kTriEdge[k][1]));
    for (int d = 0; d < (planar ? 2 : 3); ++d) x(3 + k, d) += amplitude * u(rng);
  }
  return x;
}
}  // namespace

TEST(QualityBezier, TriangleJacobians) {
  std::mt19937 rng(5);
  for (bool planar : {true, false}) {
    for (int trial = 0; trial < 100; ++trial) {
      const Tri6Nodes x = random_curved_tri(rng, 0.2, planar);
      const Eigen::Vector3d n = planar ? Eigen::Vector3d(0, 0, 1) : tri_straight_normal(x);
      const TriJacobianCoefficients c = tri_jacobian_bezier(x, n);
      for (int s = 0; s < 10; ++s) {
        std::exponential_distribution<double> e(1.0);
        Eigen::Vector3d l(e(rng), e(rng), e(rng));
        l /= l.sum();
        const double h = 1e-6;
        const Eigen::Vector3d d1 = (tri_map(x, l + Eigen::Vector3d(-h, h, 0)) - tri_map(x, l - Eigen::Vector3d(-h, h, 0))) / (2 * h);
        const Eigen::Vector3d d2 = (tri_map(x, l + Eigen::Vector3d(-h, 0, h)) - tri_map(x, l - Eigen::Vector3d(-h, 0, h))) / (2 * h);
        ASSERT_NEAR(eval_tri_bezier(c, l), d1.cross(d2).dot(n), 1e-8);
      }
    }
  }
  // Straight triangle: all coefficients = 2 · area.
  Tri6Nodes x = random_curved_tri(rng, 0.0, false);
  const double two_area = (x.row(1) - x.row(0)).cross(x.row(2) - x.row(0)).norm();
  for (double v : tri_jacobian_bezier(x, tri_straight_normal(x))) EXPECT_NEAR(v, two_area, 1e-14);
}
