// Certification of order-p tets: a P2 tet written as a P3 or P4 one (its map sampled at the
// order-p lattice) gets the same verdict and overlapping det J bounds as from the P2 code.
#include <gtest/gtest.h>

#include "curvemesh/bezier/order_p.h"
#include "curvemesh/quality/certify.h"
#include "quality_test_util.h"

using namespace curvemesh;

namespace {

// The P2 tet's map at the order-p lattice points: the same element as an order-p one.
ElementPoints elevate(const Tet10Nodes& x, const TetBasis& b) {
  ElementPoints out(static_cast<Eigen::Index>(b.conversion.nodes.size()), 3);
  for (std::size_t k = 0; k < b.conversion.nodes.size(); ++k) {
    const MultiIndex& a = b.conversion.nodes[k];
    out.row(static_cast<Eigen::Index>(k)) = qtest::p2_map(x, Eigen::Vector4d(a[0], a[1], a[2], a[3]) / b.order).transpose();
  }
  return out;
}

}  // namespace

TEST(QualityCertifyOrderP, ElevatedP2TetsKeepTheirVerdictAndBounds) {
  std::mt19937 rng(21);
  for (int p = 3; p <= 4; ++p) {
    const TetBasis b = make_tet_basis(p);
    const int n = 60;
    Points nodes2(10 * n, 3), nodesp(tet_node_count(p) * n, 3);
    Tets10 tets2(n, 10);
    ElementIndices tetsp(n, tet_node_count(p));
    for (int t = 0; t < n; ++t) {
      const Tet10Nodes x = qtest::random_curved_tet(rng, 0.2 + 0.6 * t / n);
      const ElementPoints xp = elevate(x, b);
      for (int i = 0; i < 10; ++i) nodes2.row(10 * t + i) = x.row(i), tets2(t, i) = 10 * t + i;
      for (Eigen::Index i = 0; i < xp.rows(); ++i)
        nodesp.row(xp.rows() * t + i) = xp.row(i), tetsp(t, i) = static_cast<int>(xp.rows() * t + i);
    }
    const CertificationResult r2 = certify(nodes2, tets2), rp = certify(nodesp, tetsp, b);
    EXPECT_GT(r2.valid, 5);
    EXPECT_GT(r2.invalid, 5);
    EXPECT_EQ(rp.valid, r2.valid);
    EXPECT_EQ(rp.invalid, r2.invalid);
    for (int t = 0; t < n; ++t) {
      EXPECT_EQ(rp.status[t], r2.status[t]) << p << " " << t;
      const double scale = std::max(std::abs(r2.max_upper(t)), std::abs(r2.min_lower(t)));
      EXPECT_LE(rp.min_lower(t), r2.min_upper(t) + 1e-12 * scale) << p << " " << t;
      EXPECT_LE(r2.min_lower(t), rp.min_upper(t) + 1e-12 * scale) << p << " " << t;
      EXPECT_LE(rp.max_lower(t), r2.max_upper(t) + 1e-12 * scale) << p << " " << t;
      EXPECT_LE(r2.max_lower(t), rp.max_upper(t) + 1e-12 * scale) << p << " " << t;
      EXPECT_NEAR(rp.straight_det(t), r2.straight_det(t), 1e-12 * scale);
    }
  }
}

TEST(QualityCertifyOrderP, VerdictsAgreeWithDenseSamplingOfAnSEdge) {
  // A straight P3 tet whose edge (0,1) nodes are pushed sideways in opposite directions (an
  // S-shaped edge), more at each step: det J, sampled densely by finite differences of the map,
  // turns negative; a valid verdict must never meet a negative sample, a negative sample must give
  // invalid, and both verdicts must occur.
  const TetBasis b = make_tet_basis(3);
  const Eigen::Matrix<double, 4, 3> c = (Eigen::Matrix<double, 4, 3>() << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1).finished();
  const std::vector<MultiIndex> samples = tet_lattice(24);
  int valid = 0, invalid = 0;
  for (int step = 0; step <= 20; ++step) {
    ElementPoints x(20, 3);
    for (int k = 0; k < 20; ++k) {
      const MultiIndex& a = b.conversion.nodes[k];
      x.row(k) = (a[0] * c.row(0) + a[1] * c.row(1) + a[2] * c.row(2) + a[3] * c.row(3)) / 3.0;
    }
    x(4, 1) += 0.03 * step, x(5, 1) -= 0.03 * step;  // the two nodes of edge (0,1)
    const ElementPoints control = to_bezier(b.conversion, x);
    double sampled = std::numeric_limits<double>::infinity();
    for (const MultiIndex& a : samples) {
      const Eigen::Vector4d l = Eigen::Vector4d(a[0], a[1], a[2], a[3]) / 24.0;
      const double h = 1e-6;
      Eigen::Matrix3d j;
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector4d dl = Eigen::Vector4d::Zero();
        dl(k + 1) = h, dl(0) = -h;  // the map is a polynomial: fine a step outside the tet
        j.col(k) = (eval_map(b.conversion.nodes, control, l + dl) - eval_map(b.conversion.nodes, control, l - dl)) / (2 * h);
      }
      sampled = std::min(sampled, j.determinant());
    }
    const JacobianBounds jb = tet_jacobian_bounds(b, control);
    EXPECT_NE(jb.status, ElementStatus::undecided) << step;
    if (jb.status == ElementStatus::valid) {
      EXPECT_GT(sampled, 0) << step;
      ++valid;
    }
    if (sampled < 0) EXPECT_EQ(jb.status, ElementStatus::invalid) << step;
    if (jb.status == ElementStatus::invalid) ++invalid;
    EXPECT_LE(jb.min_lower, sampled + 1e-6) << step;
    EXPECT_GE(jb.min_upper, jb.min_lower);
  }
  EXPECT_GT(valid, 0);
  EXPECT_GT(invalid, 0);
}
