// optimize: a hand-made barely valid element (P2, P3) improves and stays certified; fixed nodes stay.
#include <gtest/gtest.h>

#include <cmath>

#include "curvemesh/bezier/bezier.h"
#include "curvemesh/bezier/order_p.h"
#include "curvemesh/optimize/optimize.h"
#include "optimize/node_ascent.h"
#include "curvemesh/quality/certify.h"
#include "curvemesh/quality/report.h"

namespace cm = curvemesh;

namespace {

// One P2 tet (regular corners) whose mid-node on edge (0, 1) is pushed towards the opposite edge
// until the element is barely valid. Every node is free (dim 3) except that mid-node.
cm::QuadraticTetMesh nearly_folded_tet(double push) {
  cm::QuadraticTetMesh m;
  m.nodes.resize(10, 3);
  m.nodes.row(0) << 0, 0, 0;
  m.nodes.row(1) << 1, 0, 0;
  m.nodes.row(2) << 0.5, std::sqrt(3.0) / 2, 0;
  m.nodes.row(3) << 0.5, std::sqrt(3.0) / 6, std::sqrt(2.0 / 3.0);
  for (int k = 0; k < 6; ++k)
    m.nodes.row(4 + k) = 0.5 * (m.nodes.row(cm::kTetEdge[k][0]) + m.nodes.row(cm::kTetEdge[k][1]));
  const Eigen::RowVector3d towards = 0.5 * (m.nodes.row(2) + m.nodes.row(3)) - m.nodes.row(4);
  m.nodes.row(4) += push * towards;
  m.tets.resize(1, 10);
  for (int k = 0; k < 10; ++k) m.tets(0, k) = k;
  m.tet_region = cm::Tags::Ones(1);
  m.node_dim = cm::Tags::Constant(10, 3);
  m.node_entity = cm::Tags::Ones(10);
  return m;
}

double certified_min_scaled_jacobian(const cm::HighOrderTetMesh& m, long* invalid);  // below

double certified_min_scaled_jacobian(const cm::QuadraticTetMesh& m, long* invalid) {
  const cm::CertificationResult c = cm::certify(m.nodes, m.tets);
  *invalid = c.invalid + c.undecided;
  return cm::quality_report(c).min_scaled_jacobian;
}

// The push at which the element's det J coefficients stop being all positive (bisection), times
// `share`: the optimiser starts from elements certified by their coefficients.
double barely_valid_push(double share) {
  double lo = 0, hi = 1;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (cm::element_coefficient_quality(nearly_folded_tet(mid))[0] > 0 ? lo : hi) = mid;
  }
  return share * lo;
}

}  // namespace

// Optimises `m` (node 4 fixed): it stays certified, its certified min S_J grows more than `gain`
// times from `before`, and the fixed node stays. Returns the report.
template <typename Mesh>
cm::OptimizeReport expect_improves_and_stays_certified(Mesh m, double before, double gain) {
  const Mesh start = m;
  const cm::CadModel no_cad;
  const cm::OptimizeReport r = cm::optimize_quality(no_cad, {4}, cm::OptimizeOptions{}, &m, cm::silent_log());
  long invalid = 0;
  const double after = certified_min_scaled_jacobian(m, &invalid);
  EXPECT_EQ(invalid, 0);
  EXPECT_GT(r.moved_nodes, 0);
  EXPECT_GT(after, gain * before) << "before " << before;
  EXPECT_GE(after, r.min_quality_after - 1e-12);  // the certified S_J is at least the coefficient bound
  EXPECT_EQ(m.nodes.row(4), start.nodes.row(4)) << "a fixed node moved";
  return r;
}

TEST(OptimizeQuality, NearlyFoldedElementImprovesAndStaysCertified) {
  const cm::QuadraticTetMesh m = nearly_folded_tet(barely_valid_push(0.98));
  long invalid = 0;
  const double before = certified_min_scaled_jacobian(m, &invalid);
  ASSERT_EQ(invalid, 0);
  ASSERT_GT(before, 0);
  ASSERT_LT(before, 0.05);
  expect_improves_and_stays_certified(m, before, 5);
}

TEST(OptimizeQuality, BoundaryCornersAndFixedNodesDoNotMove) {
  cm::QuadraticTetMesh m = nearly_folded_tet(barely_valid_push(0.98));
  m.node_dim.head(4).setZero();  // the corners on CAD vertices
  const cm::QuadraticTetMesh start = m;
  const cm::CadModel no_cad;
  cm::optimize_quality(no_cad, {4}, cm::OptimizeOptions{}, &m, cm::silent_log());
  EXPECT_EQ(m.nodes.topRows(5), start.nodes.topRows(5));
}

TEST(OptimizeQuality, ACornerMoveKeepsItsEdgesControlPointsAndIsExactlyAffine) {
  const cm::QuadraticTetMesh m = nearly_folded_tet(0.3);
  const Eigen::RowVector3d step(0.07, -0.05, 0.11);
  const cm::detail::ElementOrder order = cm::detail::make_element_order(2);
  for (int corner = 0; corner < 4; ++corner) {
    cm::ElementPoints lagrange = cm::detail::gather_rows(m.nodes, m.tets, 0);
    const cm::Tet10Nodes control_before = cm::tet_lagrange_to_bezier(lagrange);
    const cm::detail::AffineCoefficients form = cm::detail::affine_coefficients(order, lagrange, corner);
    cm::detail::move_node(order, corner, step, &lagrange);
    const cm::Tet10Nodes control_after = cm::tet_lagrange_to_bezier(lagrange);
    for (int k = 0; k < 10; ++k)
      if (k != corner) EXPECT_LT((control_after.row(k) - control_before.row(k)).norm(), 1e-15) << corner << " " << k;
    const cm::TetJacobianCoefficients exact = cm::tet_jacobian_bezier(control_after);
    const Eigen::VectorXd predicted = form.base + form.slope * step.transpose();
    ASSERT_EQ(predicted.size(), 20);
    for (int k = 0; k < 20; ++k) EXPECT_NEAR(predicted(k), exact[k], 1e-12) << "corner " << corner << " coefficient " << k;
  }
}

TEST(OptimizeQuality, InteriorCornersMoveAndKeepHalfTheirStraightVolume) {
  // Every node inside the volume except the pushed mid-node: the corners may move too.
  cm::QuadraticTetMesh m = nearly_folded_tet(barely_valid_push(0.98));
  const cm::QuadraticTetMesh start = m;
  auto straight_volume = [](const cm::Points& x) {
    return (x.row(1) - x.row(0)).dot((x.row(2) - x.row(0)).cross(x.row(3) - x.row(0)));
  };
  const cm::CadModel no_cad;
  const cm::OptimizeReport r = cm::optimize_quality(no_cad, {4}, cm::OptimizeOptions{}, &m, cm::silent_log());
  long invalid = 0;
  EXPECT_GT(certified_min_scaled_jacobian(m, &invalid), 0.3);
  EXPECT_EQ(invalid, 0);
  EXPECT_GE(r.min_quality_after, 0.3);
  EXPECT_GE(straight_volume(m.nodes), 0.5 * straight_volume(start.nodes));
  EXPECT_EQ(m.nodes.row(4), start.nodes.row(4));
}


namespace {

// The straight tet, and a repair target for its mid-node 4 at `push` (see nearly_folded_tet).
cm::RepairTarget mid_node_target(double push) {
  cm::RepairTarget t;
  t.node = 4;
  t.position = nearly_folded_tet(push).nodes.row(4).transpose();
  return t;
}

}  // namespace

TEST(RepairBoundary, ReachableTargetIsReachedExactlyAndTheElementStaysCertified) {
  const double limit = barely_valid_push(1.0);
  cm::QuadraticTetMesh m = nearly_folded_tet(0);
  const double push = 0.995 * limit;
  const cm::RepairTarget target = mid_node_target(push);
  const cm::CadModel no_cad;
  cm::RepairOptions options;
  options.slide_targets = false;
  // At the target with the other nodes straight the element is below the floor: they must make room.
  ASSERT_LT(cm::element_coefficient_quality(nearly_folded_tet(push))[0], options.floor);
  const cm::RepairReport r = cm::repair_boundary(no_cad, {target}, options, &m, cm::silent_log());
  EXPECT_EQ(r.targets, 1);
  EXPECT_EQ(r.reached, 1);
  EXPECT_EQ(Eigen::Vector3d(m.nodes.row(4).transpose()), target.position);
  EXPECT_EQ(r.gap_after, 0);
  long invalid = 0;
  EXPECT_GT(certified_min_scaled_jacobian(m, &invalid), 0);
  EXPECT_EQ(invalid, 0);
  EXPECT_GT(r.moved_nodes, 0) << "the other mid-nodes should have made room";
}

TEST(RepairBoundary, TargetBeyondTheFoldIsApproachedButNeverInvalidates) {
  const double limit = barely_valid_push(1.0);
  cm::QuadraticTetMesh m = nearly_folded_tet(0);
  // Past the fold with the other nodes straight; the other mid-nodes cannot unfold it all.
  const cm::RepairTarget target = mid_node_target(3 * limit);
  const cm::CadModel no_cad;
  cm::RepairOptions options;
  options.slide_targets = false;
  const double start_gap = (m.nodes.row(4).transpose() - target.position).norm();
  const cm::RepairReport r = cm::repair_boundary(no_cad, {target}, options, &m, cm::silent_log());
  long invalid = 0;
  EXPECT_GT(certified_min_scaled_jacobian(m, &invalid), 0);
  EXPECT_EQ(invalid, 0);
  EXPECT_LT(r.gap_after, start_gap);
  EXPECT_GE(r.min_quality_after, options.floor * (1 - 1e-6));  // the floor holds (the straight tet has q = 1)
}

namespace {

// One P3 tet (regular corners, straight nodes) whose first node on edge (0, 1) is pushed towards
// the opposite edge by `push`; every node inside the volume (dim 3).
cm::HighOrderTetMesh nearly_folded_p3_tet(double push) {
  const cm::QuadraticTetMesh corners = nearly_folded_tet(0);
  const std::vector<cm::MultiIndex> lattice = cm::tet_lattice(3);
  cm::HighOrderTetMesh m;
  m.order = 3;
  m.nodes.resize(static_cast<Eigen::Index>(lattice.size()), 3);
  for (size_t k = 0; k < lattice.size(); ++k) {
    Eigen::RowVector3d x = Eigen::RowVector3d::Zero();
    for (int c = 0; c < 4; ++c) x += lattice[k][c] / 3.0 * corners.nodes.row(c);
    m.nodes.row(static_cast<Eigen::Index>(k)) = x;
  }
  const Eigen::RowVector3d towards = 0.5 * (m.nodes.row(2) + m.nodes.row(3)) - m.nodes.row(4);
  m.nodes.row(4) += push * towards;
  m.tets.resize(1, static_cast<Eigen::Index>(lattice.size()));
  for (Eigen::Index k = 0; k < m.tets.cols(); ++k) m.tets(0, k) = static_cast<int>(k);
  m.tet_region = cm::Tags::Ones(1);
  m.node_dim = cm::Tags::Constant(m.tets.cols(), 3);
  m.node_entity = cm::Tags::Ones(m.tets.cols());
  return m;
}

double certified_min_scaled_jacobian(const cm::HighOrderTetMesh& m, long* invalid) {
  const cm::CertificationResult c = cm::certify(m.nodes, m.tets, cm::make_tet_basis(3));
  *invalid = c.invalid + c.undecided;
  return cm::quality_report(c).min_scaled_jacobian;
}

}  // namespace

// Order 3: a corner's move with what it carries ((α_c / 3)^3 of its step) changes its control
// point alone, and the 84 coefficients are exactly affine in it; so is a lone edge node's move.
TEST(OptimizeQualityOrderP, P3MovesChangeOneControlPointOrAreRankOneAndExactlyAffine) {
  const cm::HighOrderTetMesh m = nearly_folded_p3_tet(0.3);
  const cm::detail::ElementOrder order = cm::detail::make_element_order(3);
  const cm::TetBasis& basis = *order.basis;
  const Eigen::RowVector3d step(0.07, -0.05, 0.11);
  for (int local : {0, 1, 2, 3, 4, 9, 16}) {
    cm::ElementPoints lagrange = cm::detail::gather_rows(m.nodes, m.tets, 0);
    const cm::ElementPoints control_before = cm::to_bezier(basis.conversion, lagrange);
    const cm::detail::AffineCoefficients form = cm::detail::affine_coefficients(order, lagrange, local);
    cm::detail::move_node(order, local, step, &lagrange);
    const cm::ElementPoints control_after = cm::to_bezier(basis.conversion, lagrange);
    if (local < 4)
      for (Eigen::Index k = 0; k < control_after.rows(); ++k)
        if (k != local) EXPECT_LT((control_after.row(k) - control_before.row(k)).norm(), 1e-13) << local << " " << k;
    const Eigen::VectorXd exact = cm::tet_jacobian_coefficients(basis, control_after);
    const Eigen::VectorXd predicted = form.base + form.slope * step.transpose();
    ASSERT_EQ(predicted.size(), 84);
    EXPECT_LT((predicted - exact).cwiseAbs().maxCoeff(), 1e-12 * exact.cwiseAbs().maxCoeff()) << "node " << local;
  }
}

TEST(OptimizeQualityOrderP, NearlyFoldedP3ElementImprovesAndStaysCertified) {
  double lo = 0, hi = 2;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (cm::element_coefficient_quality(nearly_folded_p3_tet(mid))[0] > 0 ? lo : hi) = mid;
  }
  const double push = 0.999 * lo;
  const cm::HighOrderTetMesh m = nearly_folded_p3_tet(push);
  long invalid = 0;
  const double before = certified_min_scaled_jacobian(m, &invalid);
  ASSERT_EQ(invalid, 0);
  ASSERT_GT(before, 0);
  // At P3 the certified S_J of this element stays near 0.07 as its coefficients reach 0 (the
  // coefficient bound is loose there): the start is barely valid by the coefficients.
  ASSERT_LT(before, 0.1);
  ASSERT_LT(cm::element_coefficient_quality(m)[0], 0.01);
  const cm::OptimizeReport r = expect_improves_and_stays_certified(m, before, 3);
  EXPECT_GT(r.min_quality_after, 0.3) << "from " << r.min_quality_before;
}
