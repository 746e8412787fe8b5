// The local improvement of the step direction at the limiting elements' free nodes.
#include <gtest/gtest.h>

#include <algorithm>

#include "curvemesh/curving/local_step.h"
#include "curvemesh/bezier/bezier.h"
#include "curvemesh/bezier/certified_theta.h"

namespace curvemesh {
namespace {

// One straight P2 tet: control points of the unit corner tet, nodes in the element's order.
Points unit_tet_control() {
  Points x(10, 3);
  x << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1,  // corners
      0.5, 0, 0, 0.5, 0.5, 0, 0, 0.5, 0,    // edges (0,1) (1,2) (2,0)
      0, 0, 0.5, 0, 0.5, 0.5, 0.5, 0, 0.5;  // edges (3,0) (3,2) (3,1)
  return x;
}

Tets10 one_element() {
  Tets10 t(1, 10);
  for (int k = 0; k < 10; ++k) t(0, k) = k;
  return t;
}

double min_coefficient(const Points& control) {
  const TetJacobianCoefficients n = tet_jacobian_bezier(gather_tet(control, one_element(), 0));
  return *std::min_element(n.begin(), n.end());
}

TEST(CurvingLocalStep, NodeElementsListsEveryElementOfEveryNode) {
  Tets10 tets(2, 10);
  tets.row(0) << 0, 1, 2, 3, 4, 5, 6, 7, 8, 9;
  tets.row(1) << 1, 2, 3, 10, 5, 11, 12, 13, 14, 15;
  const NodeElements around = node_elements(tets, 16);
  ASSERT_EQ(around.start.size(), 17u);
  auto of = [&](int node) {
    return std::vector<int>(around.elements.begin() + around.start[node], around.elements.begin() + around.start[node + 1]);
  };
  EXPECT_EQ(of(0), std::vector<int>({0}));
  EXPECT_EQ(of(1), std::vector<int>({0, 1}));
  EXPECT_EQ(of(5), std::vector<int>({0, 1}));
  EXPECT_EQ(of(15), std::vector<int>({1}));
}

// A free edge control point whose step would fold the element at a corner (its control point
// crosses the opposite face of corner 0): the search shortens that node's step until the full
// step is certified valid, and leaves the prescribed nodes alone.
TEST(CurvingLocalStep, FoldingStepOfAFreeNodeIsMadeValid) {
  const Points x = unit_tet_control();
  const Tets10 tets = one_element();
  std::vector<char> fixed(10, 1);
  fixed[4] = 0;  // control point of edge (0,1)
  Points u = Points::Zero(10, 3);
  u(4, 0) = -0.6;                   // P_01 to x = -0.1: det J < 0 at corner 0
  u.row(9) << 0.05, 0.0, 0.05;      // a prescribed node's own step
  const Points prescribed_before = u;
  const CertifiedTheta before = certified_theta_detail(x, u, tets, 0.9);
  ASSERT_LT(before.theta, 1.0);
  ASSERT_LT(min_coefficient(x + u), 0.0);
  const LocalStepStats stats = improve_step_locally(tets, node_elements(tets, 10), fixed, x, {0}, LocalStepOptions{}, &u);
  EXPECT_EQ(stats.nodes, 1);
  EXPECT_EQ(stats.changed, 1);
  EXPECT_DOUBLE_EQ(stats.theta_before, before.theta);
  EXPECT_EQ(stats.theta_after, 1.0);
  EXPECT_EQ(certified_theta_detail(x, u, tets, 0.9).theta, 1.0);
  EXPECT_GT(min_coefficient(x + u), 0.0);
  // It keeps at least half of the element's validity margin (kKeptShare).
  EXPECT_GE(min_coefficient(x + u), 0.5 * min_coefficient(x) - 1e-12);
  for (int k = 0; k < 10; ++k)
    if (fixed[k]) EXPECT_EQ(u.row(k), prescribed_before.row(k)) << "node " << k;
}

// A step that keeps the element well valid is not touched.
TEST(CurvingLocalStep, GoodStepIsLeftAlone) {
  const Points x = unit_tet_control();
  const Tets10 tets = one_element();
  std::vector<char> fixed(10, 1);
  fixed[4] = 0;
  Points u = Points::Zero(10, 3);
  u(4, 1) = 0.02;
  const Points start = u;
  const LocalStepStats stats = improve_step_locally(tets, node_elements(tets, 10), fixed, x, {0}, LocalStepOptions{}, &u);
  EXPECT_EQ(stats.changed, 0);
  EXPECT_EQ(stats.theta_after, 1.0);
  EXPECT_EQ(u, start);
}

}  // namespace
}  // namespace curvemesh
