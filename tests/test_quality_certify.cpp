// Certification of P2 tets: straight, inverted, hidden inversions between nodes, elements that need
// subdivision to be proven valid, bounds against dense sampling, thread independence.
#include <gtest/gtest.h>

#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/quality/certify.h"
#include "quality_test_util.h"

using namespace curvemesh;

namespace {

void pack(const std::vector<Tet10Nodes>& elements, Points& nodes, Tets10& tets) {
  nodes.resize(10 * elements.size(), 3);
  tets.resize(elements.size(), 10);
  for (size_t e = 0; e < elements.size(); ++e)
    for (int i = 0; i < 10; ++i) {
      nodes.row(10 * e + i) = elements[e].row(i);
      tets(e, i) = static_cast<int>(10 * e + i);
    }
}

bool positive_at_nodes(const Tet10Nodes& x) {
  for (int a = 0; a <= 2; ++a)
    for (int b = 0; a + b <= 2; ++b)
      for (int c = 0; a + b + c <= 2; ++c)
        if (qtest::p2_jacobian(x, Eigen::Vector4d(a, b, c, 2 - a - b - c) / 2).determinant() <= 0) return false;
  return true;
}

}  // namespace

TEST(QualityCertify, StraightTetIsValidWithScaledJacobianOne) {
  std::mt19937 rng(1);
  std::vector<Tet10Nodes> els;
  for (int i = 0; i < 20; ++i) els.push_back(qtest::random_curved_tet(rng, 0.0));
  Points nodes;
  Tets10 tets;
  pack(els, nodes, tets);
  const CertificationResult r = certify(nodes, tets);
  EXPECT_EQ(r.valid, 20);
  EXPECT_EQ(r.subdivisions, 0);
  for (int t = 0; t < 20; ++t) {
    EXPECT_NEAR(scaled_jacobian(r, t), 1.0, 1e-12);
    EXPECT_NEAR(det_ratio(r, t), 1.0, 1e-12);
  }
}

TEST(QualityCertify, MidNodePushedAcrossIsInvalid) {
  std::mt19937 rng(2);
  Tet10Nodes x = qtest::random_curved_tet(rng, 0.0);
  // Move the (0,1) mid-node through the element, past the opposite edge (2,3).
  const Eigen::RowVector3d m23 = 0.5 * (x.row(2) + x.row(3));
  x.row(4) = x.row(4) + 1.5 * (m23 - x.row(4));
  std::mt19937 srng(3);
  ASSERT_LE(qtest::sampled_det_range(x, srng, 5000).first, 0);  // really inverted somewhere
  Points nodes;
  Tets10 tets;
  pack({x}, nodes, tets);
  const CertificationResult r = certify(nodes, tets);
  EXPECT_EQ(r.invalid, 1);
  EXPECT_EQ(r.status[0], ElementStatus::invalid);
  EXPECT_LE(r.min_upper(0), 0);
  EXPECT_LT(scaled_jacobian(r, 0), 0);
}

TEST(QualityCertify, AgreesWithDenseSamplingOnRandomElements) {
  std::mt19937 rng(4), srng(5);
  int hidden = 0, needed_subdivision = 0, valid = 0, invalid = 0;
  for (double amplitude : {0.3, 0.5}) {
    for (int trial = 0; trial < 600; ++trial) {
      const Tet10Nodes x = qtest::random_curved_tet(rng, amplitude);
      const auto [lo, hi] = qtest::sampled_det_range(x, srng, 1500);
      const Tet10Nodes p = tet_lagrange_to_bezier(x);
      const JacobianBounds b = tet_jacobian_bounds(p);
      ASSERT_NE(b.status, ElementStatus::undecided) << trial;
      // Bounds enclose every sampled value; converged to the tolerance.
      ASSERT_LE(b.min_lower, lo + 1e-12);
      ASSERT_GE(b.max_upper, hi - 1e-12);
      ASSERT_LE(b.min_lower, b.min_upper);
      const double scale = std::max(std::abs(b.min_upper), std::abs(b.max_lower));
      ASSERT_LE(b.min_upper - b.min_lower, 1e-3 * scale + 1e-15);
      ASSERT_LE(b.max_upper - b.max_lower, 1e-3 * scale + 1e-15);
      if (lo <= 0) {
        ASSERT_EQ(b.status, ElementStatus::invalid) << trial;
      }
      if (b.status == ElementStatus::valid) {
        ASSERT_GT(lo, 0);
        ++valid;
        const TetJacobianCoefficients n = tet_jacobian_bezier(p);
        if (*std::min_element(n.begin(), n.end()) <= 0) {
          ++needed_subdivision;  // not provable from the first coefficients alone
          ASSERT_GT(b.subdivisions, 0);
        }
      } else {
        ++invalid;
      }
      // Hidden inversion: positive at all 10 nodes, yet det J <= 0 in between.
      if (positive_at_nodes(x) && lo <= 0) {
        ++hidden;
        ASSERT_EQ(b.status, ElementStatus::invalid);
      }
    }
  }
  EXPECT_GE(hidden, 3);
  EXPECT_GE(needed_subdivision, 3);
  EXPECT_GE(valid, 50);
  EXPECT_GE(invalid, 50);
}

TEST(QualityCertify, SignOnlyModeGivesTheSameStatus) {
  std::mt19937 rng(6);
  std::vector<Tet10Nodes> els;
  for (int i = 0; i < 400; ++i) els.push_back(qtest::random_curved_tet(rng, 0.4));
  Points nodes;
  Tets10 tets;
  pack(els, nodes, tets);
  CertifyOptions sign_only;
  sign_only.converge_bounds = false;
  const CertificationResult a = certify(nodes, tets), b = certify(nodes, tets, sign_only);
  EXPECT_EQ(a.status, b.status);
  EXPECT_LE(b.subdivisions, a.subdivisions);
  for (int t = 0; t < 400; ++t) {
    EXPECT_LE(b.min_lower(t), a.min_lower(t) + 1e-14);
    EXPECT_GE(b.max_upper(t), a.max_upper(t) - 1e-14);
  }
}

TEST(QualityCertify, ResultsIndependentOfThreadCount) {
  std::mt19937 rng(7);
  std::vector<Tet10Nodes> els;
  for (int i = 0; i < 3000; ++i) els.push_back(qtest::random_curved_tet(rng, 0.35));
  Points nodes;
  Tets10 tets;
  pack(els, nodes, tets);
  CertifyOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const CertificationResult a = certify(nodes, tets, one), b = certify(nodes, tets, two);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.min_lower, b.min_lower);
  EXPECT_EQ(a.max_upper, b.max_upper);
  EXPECT_EQ(a.subdivisions, b.subdivisions);
  EXPECT_EQ(a.valid + a.invalid + a.undecided, 3000);
  CertifyOptions three;
  three.threads = 3;
  const CertificationResult c = certify(nodes, tets, three);
  EXPECT_EQ(a.status, c.status);
  EXPECT_EQ(a.min_lower, c.min_lower);
  EXPECT_EQ(a.max_upper, c.max_upper);
}

TEST(QualityCertify, BudgetExhaustedIsUndecided) {
  // With no subdivision budget only the first coefficients decide: an element with positive corners
  // but some coefficient <= 0 stays undecided.
  std::mt19937 rng(8), srng(9);
  CertifyOptions none;
  none.max_subdivisions = 0;
  int undecided = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Tet10Nodes p = tet_lagrange_to_bezier(qtest::random_curved_tet(rng, 0.4));
    const TetJacobianCoefficients n = tet_jacobian_bezier(p);
    const bool corners_positive = std::min({n[0], n[1], n[2], n[3]}) > 0;
    const bool all_positive = *std::min_element(n.begin(), n.end()) > 0;
    const JacobianBounds b = tet_jacobian_bounds(p, none);
    EXPECT_EQ(b.subdivisions, 0);
    const ElementStatus expected = !corners_positive ? ElementStatus::invalid
                                   : all_positive    ? ElementStatus::valid
                                                     : ElementStatus::undecided;
    ASSERT_EQ(b.status, expected);
    undecided += b.status == ElementStatus::undecided;
  }
  EXPECT_GT(undecided, 0);
}

TEST(QualityCertify, RejectsBadIndices) {
  Points nodes = Points::Zero(10, 3);
  Tets10 tets(1, 10);
  tets << 0, 1, 2, 3, 4, 5, 6, 7, 8, 10;
  EXPECT_THROW(certify(nodes, tets), Error);
}
