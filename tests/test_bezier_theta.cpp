// certified_theta: coefficient cubics against recomputation, the floor holds at the returned θ and
// is violated just beyond it, per-element scale invariance, thread independence.
#include <gtest/gtest.h>

#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/bezier/bezier.h"
#include "curvemesh/bezier/certified_theta.h"
#include "quality_test_util.h"

using namespace curvemesh;

namespace {

double min_coefficient(const Tet10Nodes& control) {
  const TetJacobianCoefficients n = tet_jacobian_bezier(control);
  return *std::min_element(n.begin(), n.end());
}

// Random valid elements (all coefficients > 0) as Bézier control points, plus random displacements.
void random_problem(std::mt19937& rng, int count, double move, Points& p0, Points& u, Tets10& tets) {
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  std::vector<Tet10Nodes> els;
  while (static_cast<int>(els.size()) < count) {
    const Tet10Nodes p = tet_lagrange_to_bezier(qtest::random_curved_tet(rng, 0.15));
    if (min_coefficient(p) > 0) els.push_back(p);
  }
  p0.resize(10 * count, 3);
  u.resize(10 * count, 3);
  tets.resize(count, 10);
  for (int e = 0; e < count; ++e)
    for (int i = 0; i < 10; ++i) {
      p0.row(10 * e + i) = els[e].row(i);
      for (int k = 0; k < 3; ++k) u(10 * e + i, k) = move * d(rng);
      tets(e, i) = 10 * e + i;
    }
}

// The documented floor of one element: alpha * min(min N(0), min N(1)) if min N(1) > 0, else
// alpha * min N(0).
double element_floor(const Tet10Nodes& a, const Tet10Nodes& b, double alpha) {
  const double m0 = min_coefficient(a), m1 = min_coefficient(a + b);
  return alpha * (m1 > 0 ? std::min(m0, m1) : m0);
}

// Straight tet (Bézier control points = Lagrange points of a linear map) and the displacement that
// scales its z coordinates by `zscale` (all 20 coefficients scale by zscale at θ = 1).
void straight_squash(double zscale, Points& p0, Points& u, Tets10& tets) {
  Eigen::Matrix<double, 4, 3> corners;
  corners << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0.2, 0.3, 1;
  p0.resize(10, 3);
  p0.topRows(4) = corners;
  for (int k = 0; k < 6; ++k) p0.row(4 + k) = 0.5 * (corners.row(kTetEdge[k][0]) + corners.row(kTetEdge[k][1]));
  u = Points::Zero(10, 3);
  u.col(2) = (zscale - 1) * p0.col(2);
  tets.resize(1, 10);
  for (int i = 0; i < 10; ++i) tets(0, i) = i;
}

}  // namespace

TEST(QualityTheta, ValidThinTargetIsReachedInOneStep) {
  Points p0, u;
  Tets10 tets;
  // Squashed to 10% of its height: N(θ) = N(0) (1 - 0.9 θ), min N(1) = 0.1 min N(0) > 0.
  straight_squash(0.1, p0, u, tets);
  const double m0 = min_coefficient(gather_tet(p0, tets, 0));
  ASSERT_GT(m0, 0);
  EXPECT_NEAR(min_coefficient(gather_tet(p0 + u, tets, 0)), 0.1 * m0, 1e-12 * m0);
  // With alpha = 0.5 the old rule (floor 0.5 N(0)) would stop at θ = 0.5 / 0.9; the floor is now
  // 0.5 * 0.1 N(0), never reached on [0, 1].
  EXPECT_EQ(certified_theta(p0, u, tets, 0.5), 1.0);
  // An inverted target (z scaled by -0.5: min N(1) < 0) keeps the floor alpha * min N(0):
  // N(θ) = N(0) (1 - 1.5 θ) = 0.5 N(0) at θ = 1/3.
  straight_squash(-0.5, p0, u, tets);
  const double theta = certified_theta(p0, u, tets, 0.5);
  EXPECT_LE(theta, 1.0 / 3);
  EXPECT_NEAR(theta, 1.0 / 3, 1e-9);
  // Same squash, but only down to 60%: min N(1) = 0.6 N(0) > alpha N(0) = 0.5 N(0), θ = 1 anyway.
  straight_squash(0.6, p0, u, tets);
  EXPECT_EQ(certified_theta(p0, u, tets, 0.5), 1.0);
  // Squash to 10% with t_max > 1: the floor 0.05 N(0) is crossed at θ = 0.95 / 0.9.
  straight_squash(0.1, p0, u, tets);
  const double beyond = certified_theta(p0, u, tets, 0.5, 2.0);
  EXPECT_NEAR(beyond, 0.95 / 0.9, 1e-9);
  EXPECT_LE(beyond, 0.95 / 0.9);
}

TEST(QualityTheta, CubicsMatchRecomputedCoefficients) {
  std::mt19937 rng(1);
  Points p0, u;
  Tets10 tets;
  random_problem(rng, 50, 0.3, p0, u, tets);
  std::uniform_real_distribution<double> th(-1.0, 2.0);
  for (int e = 0; e < 50; ++e) {
    const Tet10Nodes a = gather_tet(p0, tets, e), b = gather_tet(u, tets, e);
    const auto cubics = tet_coefficient_cubics(a, b);
    for (int s = 0; s < 5; ++s) {
      const double theta = th(rng);
      const TetJacobianCoefficients n = tet_jacobian_bezier(a + theta * b);
      for (int k = 0; k < 20; ++k) ASSERT_NEAR(eval_cubic(cubics[k], theta), n[k], 1e-12);
    }
  }
}

TEST(QualityTheta, FloorHoldsAtThetaAndBreaksJustBeyond) {
  std::mt19937 rng(2);
  int limited = 0;
  for (int trial = 0; trial < 40; ++trial) {
    Points p0, u;
    Tets10 tets;
    random_problem(rng, 30, 0.2 + 0.02 * trial, p0, u, tets);
    const double alpha = 0.2;
    const CertifiedTheta r = certified_theta_detail(p0, u, tets, alpha, 1.0);
    ASSERT_EQ(r.skipped, 0);
    ASSERT_GE(r.theta, 0);
    ASSERT_LE(r.theta, 1);
    for (int e = 0; e < 30; ++e) {
      const Tet10Nodes a = gather_tet(p0, tets, e), b = gather_tet(u, tets, e);
      const double floor = element_floor(a, b, alpha);
      ASSERT_GT(floor, 0);
      ASSERT_GE(min_coefficient(a + r.theta * b), floor * (1 - 1e-12)) << trial << " " << e;
    }
    if (r.theta < 1) {
      ++limited;
      ASSERT_GE(r.limiting_element, 0);
      const Tet10Nodes a = gather_tet(p0, tets, r.limiting_element), b = gather_tet(u, tets, r.limiting_element);
      const double beyond = r.theta + 1e-8;
      ASSERT_LT(min_coefficient(a + beyond * b), element_floor(a, b, alpha)) << trial;
    } else {
      ASSERT_EQ(r.limiting_element, -1);
    }
    ASSERT_EQ(certified_theta(p0, u, tets, alpha), r.theta);
  }
  EXPECT_GT(limited, 20);  // the test exercises the crossing, not just t_max
}

TEST(QualityTheta, TMaxAndZeroDisplacement) {
  std::mt19937 rng(3);
  Points p0, u;
  Tets10 tets;
  random_problem(rng, 10, 0.0, p0, u, tets);
  EXPECT_EQ(certified_theta(p0, u, tets, 0.5, 0.75), 0.75);
  // Tiny moves never reach the floor before t_max.
  random_problem(rng, 10, 1e-6, p0, u, tets);
  EXPECT_EQ(certified_theta(p0, u, tets, 0.5, 1.0), 1.0);
  EXPECT_THROW(certified_theta(p0, u, tets, 1.0), Error);
  EXPECT_THROW(certified_theta(p0, u, tets, 0.5, 0.0), Error);
}

TEST(QualityTheta, PerElementFloorIsScaleInvariant) {
  std::mt19937 rng(4);
  Points p0, u;
  Tets10 tets;
  random_problem(rng, 1, 0.5, p0, u, tets);
  const double theta = certified_theta(p0, u, tets, 0.3);
  ASSERT_LT(theta, 1.0);
  // Same element scaled by 1000 next to the original: each keeps its own floor, so θ is unchanged.
  Points p2(20, 3), u2(20, 3);
  p2 << p0, 1000.0 * p0;
  u2 << u, 1000.0 * u;
  Tets10 t2(2, 10);
  t2 << tets, tets.array() + 10;
  EXPECT_NEAR(certified_theta(p2, u2, t2, 0.3), theta, 1e-12);
  EXPECT_NEAR(certified_theta(1000.0 * p0, 1000.0 * u, tets, 0.3), theta, 1e-12);
}

TEST(QualityTheta, SkipsUncertifiedElementsAndThreadIndependence) {
  std::mt19937 rng(5);
  Points p0, u;
  Tets10 tets;
  random_problem(rng, 2000, 0.3, p0, u, tets);
  const CertifiedTheta a = certified_theta_detail(p0, u, tets, 0.1, 1.0, 1);
  const CertifiedTheta b = certified_theta_detail(p0, u, tets, 0.1, 1.0, 2);
  EXPECT_EQ(a.theta, b.theta);
  EXPECT_EQ(a.limiting_element, b.limiting_element);
  // An inverted element (corner 0 and 1 swapped) is skipped and does not limit θ.
  Tet10Nodes bad = gather_tet(p0, tets, 0);
  bad.row(0).swap(bad.row(1));
  ASSERT_LE(min_coefficient(bad), 0);
  for (int i = 0; i < 10; ++i) p0.row(tets(0, i)) = bad.row(i);
  const CertifiedTheta c = certified_theta_detail(p0, u, tets, 0.1, 1.0);
  EXPECT_EQ(c.skipped, 1);
  EXPECT_NE(c.limiting_element, 0);
}
