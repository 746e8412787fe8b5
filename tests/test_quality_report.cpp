// Histogram bins, report aggregation and the summary line.
#include <gtest/gtest.h>

#include "curvemesh/quality/report.h"
#include "quality_test_util.h"

using namespace curvemesh;

TEST(QualityReport, HistogramBinsAreHalfOpenOnTheLeft) {
  Eigen::VectorXd v(9);
  v << -0.5, 0.0, 1e-9, 0.1, 0.10000001, 0.3, 0.7, 1.0, 1.0 + 1e-15;
  const Histogram h = scaled_jacobian_histogram(v);
  ASSERT_EQ(h.size(), 11u);
  EXPECT_EQ(h[0].first, "<=0");
  EXPECT_EQ(h[1].first, "(0,0.1]");
  EXPECT_EQ(h[10].first, "(0.9,1]");
  EXPECT_EQ(h[0].second, 2);   // -0.5, 0
  EXPECT_EQ(h[1].second, 2);   // 1e-9, 0.1
  EXPECT_EQ(h[2].second, 1);   // 0.10000001
  EXPECT_EQ(h[3].second, 1);   // 0.3 is in (0.2,0.3]
  EXPECT_EQ(h[4].second, 0);
  EXPECT_EQ(h[7].second, 1);   // 0.7 in (0.6,0.7]
  EXPECT_EQ(h[10].second, 2);  // 1 and rounding above 1
  long total = 0;
  for (const auto& bin : h) total += bin.second;
  EXPECT_EQ(total, 9);
}

TEST(QualityReport, AggregatesCertification) {
  std::mt19937 rng(1);
  const int count = 300;
  Points nodes(10 * count, 3);
  Tets10 tets(count, 10);
  for (int e = 0; e < count; ++e) {
    const Tet10Nodes x = qtest::random_curved_tet(rng, e < 100 ? 0.0 : 0.4);
    for (int i = 0; i < 10; ++i) nodes.row(10 * e + i) = x.row(i), tets(e, i) = 10 * e + i;
  }
  const CertificationResult c = certify(nodes, tets);
  const QualityReport r = quality_report(c);
  EXPECT_EQ(r.certified_valid + r.certified_invalid + r.undecided, count);
  EXPECT_EQ(r.certified_valid, c.valid);
  EXPECT_GE(r.certified_valid, 100);  // the straight ones at least
  EXPECT_GT(r.certified_invalid, 0);
  long total = 0, nonpositive = r.histogram[0].second;
  for (const auto& bin : r.histogram) total += bin.second;
  EXPECT_EQ(total, count);
  EXPECT_EQ(nonpositive, r.certified_invalid + r.undecided);  // valid elements have S_J > 0
  EXPECT_GE(r.histogram[10].second, 100);                     // straight: S_J = 1
  EXPECT_LT(r.min_scaled_jacobian, 0);
  EXPECT_LE(r.min_scaled_jacobian, r.mean_scaled_jacobian);
  EXPECT_LE(r.mean_scaled_jacobian, 1.0);
  EXPECT_LT(r.min_det_ratio, 0);
  const std::string line = summary_line(r);
  EXPECT_NE(line.find("300 tets"), std::string::npos) << line;
  EXPECT_NE(line.find(std::to_string(r.certified_invalid) + " invalid"), std::string::npos) << line;
}

TEST(QualityReport, EmptyMesh) {
  const QualityReport r = quality_report(certify(Points(0, 3), Tets10(0, 10)));
  EXPECT_EQ(r.certified_valid, 0);
  EXPECT_EQ(r.min_scaled_jacobian, 1);
  EXPECT_EQ(r.histogram.size(), 11u);
}

// An element whose straight corner tet is flat (curving moves interior vertices, so this happens
// to valid curved elements too) is counted apart, and the det ratio min is over the others.
TEST(QualityReport, FlatStraightCornerTetsAreLeftOutOfTheDetRatio) {
  std::mt19937 rng(3);
  Tet10Nodes straight = qtest::random_curved_tet(rng, 0.0), flat = straight;
  for (int i = 0; i < 10; ++i) flat(i, 2) = 0;  // every node in the plane z = 0
  Points nodes(20, 3);
  Tets10 tets(2, 10);
  for (int i = 0; i < 10; ++i) {
    nodes.row(i) = straight.row(i), tets(0, i) = i;
    nodes.row(10 + i) = flat.row(i), tets(1, i) = 10 + i;
  }
  const QualityReport r = quality_report(certify(nodes, tets));
  EXPECT_EQ(r.straight_nonpositive, 1);
  EXPECT_NEAR(r.min_det_ratio, 1.0, 1e-12);
  EXPECT_NE(summary_line(r).find("1 with a non-positive straight corner tet"), std::string::npos) << summary_line(r);
}
