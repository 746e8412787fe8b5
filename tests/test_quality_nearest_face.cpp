// nearest_face_point / nearest_face_fidelity against analytic distances (box, sphere) and a
// brute-force minimum over all faces; histogram_svg's structure and escaping.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "cad_test_shapes.h"
#include "curvemesh/core/error.h"
#include "curvemesh/quality/histogram_svg.h"
#include "curvemesh/quality/nearest_face.h"

using namespace curvemesh;

namespace {

// Distance from p to the surface of the axis-aligned box [lo, hi].
double box_surface_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d out = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
  if (out.norm() > 0) return out.norm();
  return std::min((p - lo).minCoeff(), (hi - p).minCoeff());
}

TEST(NearestFace, BoxMatchesAnalyticDistanceInsideAndOutside) {
  const CadModel m = cadtest::model_of(cadtest::box(0, 0, 0, 2, 3, 4));
  const FaceBoxes boxes = face_boxes(m);
  ASSERT_EQ(boxes.lo.rows(), 6);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-2, 6);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d p(U(rng), U(rng), U(rng));
    const NearestFacePoint q = nearest_face_point(m, boxes, p);
    EXPECT_NEAR(q.distance, box_surface_distance(p, {0, 0, 0}, {2, 3, 4}), 1e-9) << p.transpose();
    EXPECT_NEAR((q.point - p).norm(), q.distance, 1e-9);
    EXPECT_GE(q.face, 1);
    EXPECT_LE(q.face, 6);
  }
}

TEST(NearestFace, PrunedSearchEqualsBruteForceOnTwoSolids) {
  // A sphere and a box apart from it: curved and planar faces, boxes that overlap in places.
  const CadModel m = cadtest::model_of(cadtest::compound(cadtest::sphere(1.5), cadtest::box(2, -1, -1, 2, 2, 2)), false);
  const FaceBoxes boxes = face_boxes(m);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-3, 5);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d p(U(rng), U(rng) * 0.6, U(rng) * 0.6);
    double brute = std::numeric_limits<double>::infinity();
    for (int f = 1; f <= m.info.faces; ++f) brute = std::min(brute, project_to_face(m, f, p).distance);
    const NearestFacePoint q = nearest_face_point(m, boxes, p, 1 + k % m.info.faces);
    EXPECT_NEAR(q.distance, brute, 1e-9 * (1 + brute)) << p.transpose();
    // The sphere part has an analytic lower bound: the result is never below the true distance.
    const double to_sphere = std::abs(p.norm() - 1.5);
    const double to_box = box_surface_distance(p, {2, -1, -1}, {4, 1, 1});
    EXPECT_NEAR(q.distance, std::min(to_sphere, to_box), 1e-7) << p.transpose();
  }
}

TEST(NearestFace, FidelityOfStraightAndCurvedTrianglesOnASphere) {
  const double r = 2;
  const CadModel m = cadtest::model_of(cadtest::sphere(r));
  // A small spherical triangle (about 17 degrees wide): corners on the sphere, mid-nodes on it
  // (curved) or at the chord midpoints (straight). Tags are absent on purpose.
  Points nodes(6, 3);
  nodes.row(0) = Eigen::RowVector3d(1, 0, 0) * r;
  nodes.row(1) = Eigen::RowVector3d(1, 0.3, 0).normalized() * r;
  nodes.row(2) = Eigen::RowVector3d(1, 0, 0.3).normalized() * r;
  const int edges[3][2] = {{0, 1}, {1, 2}, {2, 0}};
  for (int k = 0; k < 3; ++k)
    nodes.row(3 + k) = (0.5 * (nodes.row(edges[k][0]) + nodes.row(edges[k][1]))).normalized() * r;
  TriangleNodes curved(1, 6), straight(1, 3);
  curved << 0, 1, 2, 3, 4, 5;
  straight << 0, 1, 2;
  const FidelityReport c = nearest_face_fidelity(m, nodes, curved);
  const FidelityReport s = nearest_face_fidelity(m, nodes, straight);
  EXPECT_EQ(c.nodes_checked, 6);
  EXPECT_EQ(s.nodes_checked, 3);
  EXPECT_LT(c.max_node_distance, 1e-9);
  // Straight samples: distance to the sphere is r - |x| exactly.
  const auto samples = triangle_sample_points(6);
  double expected = 0;
  for (Eigen::Index i = 0; i < samples.rows(); ++i) {
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) x += samples(i, k) * nodes.row(k).transpose();
    expected = std::max(expected, r - x.norm());
  }
  EXPECT_NEAR(s.max_straight_deviation, expected, 1e-9);
  EXPECT_NEAR(s.max_curved_deviation, s.max_straight_deviation, 0);
  EXPECT_NEAR(c.max_straight_deviation, expected, 1e-9);
  EXPECT_LT(c.max_curved_deviation, 0.2 * c.max_straight_deviation);
  EXPECT_NEAR(c.max_curved_deviation_rel, c.max_curved_deviation / m.info.bbox_diagonal, 1e-15);
  // Thread count does not change anything.
  FidelityOptions one, two;
  one.threads = 1;
  two.threads = 2;
  EXPECT_EQ(nearest_face_fidelity(m, nodes, curved, one).triangle_curved_deviation,
            nearest_face_fidelity(m, nodes, curved, two).triangle_curved_deviation);
  TriangleNodes bad(1, 4);
  bad << 0, 1, 2, 3;
  EXPECT_THROW(nearest_face_fidelity(m, nodes, bad), Error);
}

TEST(HistogramSvg, BarsCountsLabelsAndEscaping) {
  const Histogram h = {{"<=0", 3}, {"(0,0.1]", 0}, {"(0.1,0.2]", 17}};
  const std::string svg = histogram_svg(h, "a <b> & \"c\"");
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("a &lt;b&gt; &amp; &quot;c&quot;"), std::string::npos);
  EXPECT_EQ(svg.find("<b>"), std::string::npos);
  EXPECT_NE(svg.find(">&lt;=0</text>"), std::string::npos);
  EXPECT_NE(svg.find(">17</text>"), std::string::npos);
  // One bar (rect with a tooltip) per bin; the tallest reaches the top tick (20 for max 17).
  std::size_t bars = 0;
  for (std::size_t at = svg.find("<rect"); at != std::string::npos; at = svg.find("<rect", at + 1))
    bars += svg.compare(svg.find('>', at) + 1, 7, "<title>") == 0;
  EXPECT_EQ(bars, h.size());
  EXPECT_NE(svg.find(">20</text>"), std::string::npos);
  EXPECT_NE(svg.find("(20 elements)"), std::string::npos);
  EXPECT_NE(histogram_svg({}, "empty").find("</svg>"), std::string::npos);
}

TEST(HistogramSvg, BeforeAndAfterBarsPerBin) {
  const Histogram after = {{"<=0", 0}, {"(0,0.1]", 2}, {"(0.1,0.2]", 30}};
  const Histogram before = {{"<=0", 0}, {"(0,0.1]", 9}, {"(0.1,0.2]", 23}};
  const std::string svg = histogram_svg(after, "t", {}, &before);
  std::size_t bars = 0;
  for (std::size_t at = svg.find("<rect"); at != std::string::npos; at = svg.find("<rect", at + 1))
    bars += svg.compare(svg.find('>', at) + 1, 7, "<title>") == 0;
  EXPECT_EQ(bars, 2 * after.size());
  EXPECT_NE(svg.find("<title>before: (0,0.1]: 9</title>"), std::string::npos);
  EXPECT_NE(svg.find("<title>(0,0.1]: 2</title>"), std::string::npos);
  EXPECT_NE(svg.find("before optimisation"), std::string::npos);
  const Histogram other_bins = {{"<=0", 1}};
  EXPECT_EQ(histogram_svg(after, "t", {}, &other_bins).find("before optimisation"), std::string::npos);
}

}  // namespace
