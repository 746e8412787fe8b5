// The curving loop on analytic targets (no CAD): θ iterations, validity of the result, boundary-only
// baseline that inverts elements, failure reporting.
#include <gtest/gtest.h>

#include <cmath>

#include "curvemesh/core/error.h"
#include "curvemesh/curving/control_net.h"
#include "curvemesh/curving/curving.h"
#include "curvemesh/quality/certify.h"
#include "curving_test_meshes.h"

namespace curvemesh {
namespace {

// Mid-node targets of the face-2 edges: the straight midpoint projected radially onto the sphere.
BoundaryTargets sphere_targets(const TetMesh& mesh, double radius) {
  return test::boundary_edge_targets(
      mesh, 2, [&](Eigen::Index f, int, int) { return mesh.boundary_face(f) == 2; },
      [&](const Eigen::RowVector3d& m) -> Eigen::RowVector3d { return radius * m.normalized(); });
}

double mid_node_error(const CurvingResult& r, const TetMesh& mesh, const BoundaryTargets& t) {
  const MeshEdges e = mesh_edges(mesh.tets, mesh.boundary_triangles);
  double err = 0;
  for (Eigen::Index b = 0; b < t.edges.rows(); ++b) {
    const int id = find_edge(e.edges, t.edges(b, 0), t.edges(b, 1));
    err = std::max(err, (r.mesh.nodes.row(mesh.vertices.rows() + id) - t.midpoints.row(b)).norm());
  }
  return err;
}

int inverted_by_certify(const QuadraticTetMesh& m) {
  const CertificationResult c = certify(m.nodes, m.tets);
  return c.invalid + c.undecided;
}

TEST(CurvingLoop, SphereInBoxElasticIsValidWhereBoundaryOnlyInverts) {
  const double radius = 0.5;
  const TetMesh mesh = test::sphere_in_box(6, radius, 3.0);  // thin first layer around the void
  const BoundaryTargets targets = sphere_targets(mesh, radius);
  ASSERT_GT(targets.edges.rows(), 0);
  CurvingOptions options;
  options.mode = CurveMode::boundary_only;
  const CurvingResult naive = curve_mesh(mesh, targets, options, silent_log());
  EXPECT_EQ(naive.report.iterations, 0);
  EXPECT_LT(mid_node_error(naive, mesh, targets), 1e-12);
  const int naive_inverted = test::count_inverted_by_sampling(naive.mesh);
  EXPECT_GT(naive_inverted, 0);
  EXPECT_EQ(inverted_by_certify(naive.mesh), naive_inverted);

  for (ThetaCriterion criterion : {ThetaCriterion::paper, ThetaCriterion::certified}) {
    options.mode = CurveMode::elastic;
    options.criterion = criterion;
    const CurvingResult r = curve_mesh(mesh, targets, options, silent_log());
    EXPECT_TRUE(r.report.converged);
    EXPECT_EQ(r.report.stop_reason, StopReason::converged);
    EXPECT_EQ(r.report.boundary_gap_max, 0.0);
    // The paper's criterion keeps the control net untangled and needs partial steps; the certified
    // one only keeps the curved elements valid and may take the full step at once.
    if (criterion == ThetaCriterion::paper) {
      EXPECT_GE(r.report.iterations, 2);
      EXPECT_LT(r.report.theta.front(), 1.0);
    }
    ASSERT_EQ(static_cast<int>(r.report.theta.size()), r.report.iterations);
    EXPECT_EQ(r.report.theta.back(), 1.0);
    EXPECT_LT(mid_node_error(r, mesh, targets), 1e-12);
    EXPECT_EQ(test::count_inverted_by_sampling(r.mesh), 0);
    const CertificationResult c = certify(r.mesh.nodes, r.mesh.tets);
    EXPECT_EQ(c.valid, static_cast<int>(r.mesh.tets.rows()));
    if (criterion == ThetaCriterion::paper) EXPECT_GT(r.report.min_sub_volume_final, 0);
    // Boundary vertices never move (interior ones do); curved boundary nodes classified on face 2.
    double boundary_vertex_motion = 0, interior_vertex_motion = 0;
    for (Eigen::Index v = 0; v < mesh.vertices.rows(); ++v) {
      const double d = (r.mesh.nodes.row(v) - mesh.vertices.row(v)).norm();
      (mesh.vertex_on.dim(v) == 3 ? interior_vertex_motion : boundary_vertex_motion) =
          std::max(d, mesh.vertex_on.dim(v) == 3 ? interior_vertex_motion : boundary_vertex_motion);
    }
    EXPECT_EQ(boundary_vertex_motion, 0.0);
    EXPECT_GT(interior_vertex_motion, 0.0);
    const MeshEdges e = mesh_edges(mesh.tets, mesh.boundary_triangles);
    for (Eigen::Index b = 0; b < targets.edges.rows(); ++b) {
      const int node = static_cast<int>(mesh.vertices.rows()) + find_edge(e.edges, targets.edges(b, 0), targets.edges(b, 1));
      EXPECT_EQ(r.mesh.node_dim(node), 2);
      EXPECT_EQ(r.mesh.node_entity(node), 2);
    }
  }
}

TEST(CurvingLoop, LargeBulgeNeedsSeveralIterationsAndIsValid) {
  const TetMesh mesh = test::cube_mesh(4);
  const BoundaryTargets targets = test::top_face_bulge_targets(mesh, 0.2);  // 0.8 h deep at the face centre
  CurvingOptions options;
  options.mode = CurveMode::boundary_only;
  EXPECT_GT(test::count_inverted_by_sampling(curve_mesh(mesh, targets, options, silent_log()).mesh), 0);
  options.mode = CurveMode::elastic;
  options.local_step_sweeps = 0;  // the paper's loop: plain elasticity steps
  options.stiffen_factor = 1;
  options.threads = 2;
  const CurvingResult r = curve_mesh(mesh, targets, options, silent_log());
  EXPECT_TRUE(r.report.converged);
  EXPECT_GE(r.report.iterations, 3);
  for (size_t k = 0; k < r.report.theta.size(); ++k) {
    EXPECT_GT(r.report.theta[k], 0.0);
    EXPECT_LE(r.report.theta[k], 1.0);
    if (k + 1 < r.report.theta.size()) EXPECT_LT(r.report.theta[k], 1.0);
  }
  EXPECT_LT(mid_node_error(r, mesh, targets), 1e-12);
  EXPECT_EQ(test::count_inverted_by_sampling(r.mesh), 0);
  EXPECT_EQ(inverted_by_certify(r.mesh), 0);
  // The control net itself may tangle (a sub-tet of this result is inverted): validity is that of
  // the curved elements, certified above.
  // Same result with one thread.
  options.threads = 1;
  const CurvingResult one = curve_mesh(mesh, targets, options, silent_log());
  EXPECT_EQ(one.report.theta, r.report.theta);
  EXPECT_EQ((one.mesh.nodes - r.mesh.nodes).cwiseAbs().maxCoeff(), 0.0);
}

// The default loop improves the step at the limiting elements' free nodes and stiffens them: it
// reaches the same targets in fewer iterations, just as valid, independently of the thread count.
TEST(CurvingLoop, ImprovedStepsNeedFewerIterations) {
  const TetMesh mesh = test::cube_mesh(4);
  const BoundaryTargets targets = test::top_face_bulge_targets(mesh, 0.2);
  CurvingOptions paper;
  paper.local_step_sweeps = 0;
  paper.stiffen_factor = 1;
  const CurvingResult plain = curve_mesh(mesh, targets, paper, silent_log());
  CurvingOptions options;
  options.threads = 2;
  const CurvingResult r = curve_mesh(mesh, targets, options, silent_log());
  ASSERT_TRUE(plain.report.converged);
  ASSERT_TRUE(r.report.converged);
  EXPECT_LT(r.report.iterations, plain.report.iterations);
  EXPECT_GT(r.report.locally_improved_nodes, 0);
  EXPECT_GT(r.report.stiffened_elements, 0);
  EXPECT_LT(mid_node_error(r, mesh, targets), 1e-12);
  EXPECT_EQ(inverted_by_certify(r.mesh), 0);
  EXPECT_EQ(test::count_inverted_by_sampling(r.mesh), 0);
  options.threads = 1;
  const CurvingResult one = curve_mesh(mesh, targets, options, silent_log());
  EXPECT_EQ(one.report.theta, r.report.theta);
  EXPECT_EQ((one.mesh.nodes - r.mesh.nodes).cwiseAbs().maxCoeff(), 0.0);
}

// A mesh large enough for several chunks in every loop (theta and min volume: 4096 sub-tets each;
// CG products: 512 columns): 1, 2 and 3 threads give the same bits.
TEST(CurvingLoop, SameResultForOneTwoAndThreeThreads) {
  const TetMesh mesh = test::cube_mesh(8);
  const BoundaryTargets targets = test::top_face_bulge_targets(mesh, 0.1);
  CurvingOptions options;
  options.elasticity.solver = LinearSolver::conjugate_gradient;  // the threaded block-Jacobi CG
  options.threads = 1;
  const CurvingResult one = curve_mesh(mesh, targets, options, silent_log());
  ASSERT_TRUE(one.report.converged);
  ASSERT_GT(one.report.sub_tets, 3 * 4096);
  ASSERT_GT(one.report.free_dofs, 3 * 512);
  for (int threads : {2, 3}) {
    options.threads = threads;
    const CurvingResult other = curve_mesh(mesh, targets, options, silent_log());
    EXPECT_EQ(other.report.theta, one.report.theta) << threads << " threads";
    EXPECT_EQ((other.mesh.nodes - one.mesh.nodes).cwiseAbs().maxCoeff(), 0.0) << threads << " threads";
  }
}

TEST(CurvingLoop, NotConvergedThrowsOrReturnsPartial) {
  const TetMesh mesh = test::cube_mesh(4);
  const BoundaryTargets targets = test::top_face_bulge_targets(mesh, 0.2);
  CurvingOptions options;
  options.max_iterations = 2;
  options.local_step_sweeps = 0;  // the paper's loop needs more than 2 iterations here
  options.stiffen_factor = 1;
  try {
    curve_mesh(mesh, targets, options, silent_log());
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.stage(), Stage::curving);
    EXPECT_EQ(e.code(), ExitCode::curving);
    EXPECT_NE(std::string(e.what()).find("remaining boundary gap"), std::string::npos);
  }
  options.allow_partial = true;
  const CurvingResult r = curve_mesh(mesh, targets, options, silent_log());
  EXPECT_FALSE(r.report.converged);
  EXPECT_EQ(r.report.iterations, 2);
  EXPECT_GT(r.report.boundary_gap_max, 0);
  EXPECT_NEAR(r.report.boundary_gap_rel, r.report.boundary_gap_max / std::sqrt(3.0), 1e-15);
  EXPECT_EQ(test::count_inverted_by_sampling(r.mesh), 0);  // partial meshes are valid too
  // The strict reading (ω_min of the initial net for every iteration) stalls on this case.
  options.criterion = ThetaCriterion::paper;  // ω_min only exists for that criterion
  options.omega_reference = OmegaReference::initial;
  options.max_iterations = 50;
  const CurvingResult strict = curve_mesh(mesh, targets, options, silent_log());
  EXPECT_FALSE(strict.report.converged);
  EXPECT_EQ(strict.report.stop_reason, StopReason::stalled);
}

TEST(CurvingLoop, NoTargetsGivesTheStraightMesh) {
  const TetMesh mesh = test::cube_mesh(2);
  const CurvingResult r = curve_mesh(mesh, BoundaryTargets{}, CurvingOptions{}, silent_log());
  EXPECT_TRUE(r.report.converged);
  EXPECT_EQ(r.report.iterations, 0);
  const MeshEdges e = mesh_edges(mesh.tets, mesh.boundary_triangles);
  EXPECT_LT((r.mesh.nodes - straight_control_points(mesh.vertices, e.edges)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(r.mesh.tets.rows(), mesh.tets.rows());
  EXPECT_EQ(r.mesh.boundary_triangles.rows(), mesh.boundary_triangles.rows());
  for (Eigen::Index f = 0; f < r.mesh.boundary_triangles.rows(); ++f)
    for (int k = 3; k < 6; ++k) EXPECT_EQ(r.mesh.node_dim(r.mesh.boundary_triangles(f, k)), 2);
}

}  // namespace
}  // namespace curvemesh
