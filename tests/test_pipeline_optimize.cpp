// optimize in the pipeline's chain (surface, volume, curving): boundary nodes slide on cylinders,
// spheres and B-spline faces and stay on the CAD; the result does not depend on the thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "cad_test_shapes.h"
#include "curvemesh/curving/targets.h"
#include "curvemesh/optimize/optimize.h"
#include "curvemesh/quality/certify.h"
#include "curvemesh/surface/surface.h"
#include "curvemesh/volume/volume.h"

namespace cm = curvemesh;

namespace {

// The curved P2 mesh of an in-memory shape at edge length `size` (surface, volume, curving).
cm::QuadraticTetMesh curved_mesh_of(const cm::CadModel& model, double size, std::vector<int>* held_back) {
  cm::SurfaceOptions so;
  so.size = size;
  const cm::SurfaceMesh surface = cm::mesh_surface(model, so, cm::silent_log());
  std::vector<std::vector<int>> solids(model.info.faces);
  for (int f = 1; f <= model.info.faces; ++f) solids[f - 1] = cm::face_solids(model, f);
  cm::VolumeOptions vo;
  vo.max_volume = std::pow(size, 3) / (6 * std::sqrt(2.0));
  const cm::TetMesh volume = cm::mesh_volume(surface, solids, vo, cm::silent_log());
  const cm::BoundaryTargets targets = cm::compute_boundary_targets(volume, model, cm::silent_log());
  cm::CurvingResult curved = cm::curve_mesh(volume, targets, cm::CurvingOptions{}, cm::silent_log());
  *held_back = curved.report.relaxed_nodes;
  return curved.mesh;
}

double distance_to_entity(const cm::CadModel& model, const cm::QuadraticTetMesh& m, int node) {
  const Eigen::Vector3d p = m.nodes.row(node).transpose();
  switch (m.node_dim(node)) {
    case 0: return (cm::vertex_point(model, m.node_entity(node)) - p).norm();
    case 1: return cm::project_to_edge(model, m.node_entity(node), p).distance;
    case 2: return cm::project_to_face(model, m.node_entity(node), p).distance;
    default: return 0;
  }
}

// Optimises the curved mesh of `shape` with a high target (so that boundary nodes slide), and
// checks: boundary mid-nodes and vertices moved, every boundary node still on its CAD entity at the
// parameters the mesh carries for it, every element certified, and the worst element no worse.
void expect_sliding_stays_on_cad(const TopoDS_Shape& shape, double size) {
  const cm::CadModel model = cadtest::model_of(shape);
  std::vector<int> held_back;
  const cm::QuadraticTetMesh curved = curved_mesh_of(model, size, &held_back);
  cm::QuadraticTetMesh optimised = curved;
  cm::OptimizeOptions options;
  options.target = 0.95;
  const cm::OptimizeReport r = cm::optimize_quality(model, held_back, options, &optimised, cm::silent_log());
  std::vector<char> vertex(curved.nodes.rows(), 0);
  for (Eigen::Index t = 0; t < curved.tets.rows(); ++t)
    for (int k = 0; k < 4; ++k) vertex[curved.tets(t, k)] = 1;
  const double tolerance = 1e-9 * model.info.bbox_diagonal;
  int slid = 0, slid_vertices = 0;
  double farthest = 0, param_gap = 0;
  ASSERT_EQ(optimised.node_param.rows(), optimised.nodes.rows());
  for (Eigen::Index i = 0; i < curved.nodes.rows(); ++i) {
    if (curved.node_dim(i) > 2) continue;
    if ((curved.nodes.row(i) - optimised.nodes.row(i)).norm() > tolerance) {
      ++slid;
      slid_vertices += vertex[i];
    }
    farthest = std::max(farthest, distance_to_entity(model, optimised, static_cast<int>(i)));
    // The parameters the mesh carries are the node's own (later stages start from them).
    const Eigen::Vector3d p = optimised.nodes.row(i).transpose();
    if (optimised.node_dim(i) == 1)
      param_gap = std::max(param_gap, (cm::edge_point(model, optimised.node_entity(i), optimised.node_param(i, 0)) - p).norm());
    if (optimised.node_dim(i) == 2)
      param_gap = std::max(param_gap, (cm::face_point(model, optimised.node_entity(i),
                                                      Eigen::Vector2d(optimised.node_param.row(i).transpose())) - p).norm());
  }
  EXPECT_GT(slid, 0) << "no boundary node moved: the test does not exercise sliding";
  EXPECT_GT(slid_vertices, 0) << "no boundary vertex (surface-mesh vertex) slid";
  EXPECT_LE(farthest, tolerance);
  EXPECT_LE(param_gap, tolerance);
  const cm::CertificationResult c = cm::certify(optimised.nodes, optimised.tets);
  EXPECT_EQ(c.invalid + c.undecided, 0);
  EXPECT_GE(r.min_quality_after, r.min_quality_before);
}

}  // namespace

TEST(OptimizeQuality, SlidingNodesStayOnACylinder) { expect_sliding_stays_on_cad(cadtest::cylinder(1.0, 2.0), 0.6); }

TEST(OptimizeQuality, SlidingNodesStayOnASphere) { expect_sliding_stays_on_cad(cadtest::sphere(1.0), 0.6); }

TEST(OptimizeQuality, SlidingNodesStayOnBSplineFaces) {
  BRepBuilderAPI_NurbsConvert nurbs(cadtest::cylinder(1.0, 1.5), Standard_True);
  expect_sliding_stays_on_cad(nurbs.Shape(), 0.5);
}

TEST(OptimizeQuality, SameMeshForOneAndTwoThreads) {
  const cm::CadModel model = cadtest::model_of(cadtest::sphere(1.0));
  std::vector<int> held_back;
  const cm::QuadraticTetMesh curved = curved_mesh_of(model, 0.5, &held_back);
  cm::OptimizeOptions options;
  options.target = 0.95;
  cm::QuadraticTetMesh one = curved, two = curved;
  options.threads = 1;
  const cm::OptimizeReport r1 = cm::optimize_quality(model, held_back, options, &one, cm::silent_log());
  options.threads = 2;
  cm::optimize_quality(model, held_back, options, &two, cm::silent_log());
  EXPECT_GT(r1.moved_nodes, 0);
  EXPECT_EQ(one.nodes, two.nodes);
}
