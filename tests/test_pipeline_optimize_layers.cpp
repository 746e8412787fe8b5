// The optimiser keeps boundary layers (issue 13, "Done when": layer thickness within 10% of the
// linear mesh's). On cad-samples/cylinder_in_box.step with 10 layers on the cylinder (first height
// 0.012, 16 segments per circle, as in test_pipeline_boundary_layer.cpp), the elastic curving's
// mesh (--optimize off) is optimised with the layer's tets as shape targets (optimize.h's
// keep_shape), certified, and each column edge's arc length compared with its length in the linear
// mesh. Without targets the optimiser changed 23 of the 221 first-layer columns by more than 10%
// (up to 8x), against 2 for the elastic curving alone (bench/RESULTS-boundary-layer.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "curvemesh/optimize/optimize.h"
#include "curvemesh/pipeline/pipeline.h"
#include "curvemesh/quality/certify.h"
#include "curvemesh/quality/report.h"

namespace curvemesh::testing {
namespace {

constexpr int kLayers = 10;

Log silent() {
  Log log;
  log.level = LogLevel::quiet;
  return log;
}

int cylinder_face(const CadModel& cad) {  // the face whose box is 10 x 10 (radius 5)
  for (int f = 1; f <= cad.info.faces; ++f) {
    const Eigen::AlignedBox3d box = face_bounding_box(cad, f);
    if (std::abs(box.sizes().x() - 10) < 1e-3 && std::abs(box.sizes().y() - 10) < 1e-3) return f;
  }
  return 0;
}

PipelineResult layered_cylinder() {
  PipelineOptions o;
  o.input = std::string(CURVEMESH_SAMPLES_DIR) + "/cylinder_in_box.step";
  const CadModel cad = load_cad(o.input, {}, silent());
  o.order = 2;
  o.threads = 2;
  o.optimize = false;
  o.surface.segments_per_circle = 16;
  o.boundary_layer_faces = std::to_string(cylinder_face(cad));
  o.boundary_layer.layers = kLayers;
  o.boundary_layer.first_height = 0.012;
  o.boundary_layer.growth = 1.2;
  return run_pipeline(o, silent());
}

// Arc length of the P2 edge a-m-b (5-point Gauss on x'(t) = (4t-3) a + (4-8t) m + (4t-1) b).
double arc_length(const Eigen::RowVector3d& a, const Eigen::RowVector3d& m, const Eigen::RowVector3d& b) {
  static const double t[5] = {0.0469100770306680, 0.2307653449471585, 0.5, 0.7692346550528415, 0.9530899229693320};
  static const double w[5] = {0.1184634425280945, 0.2393143352496832, 0.2844444444444444, 0.2393143352496832,
                              0.1184634425280945};
  double length = 0;
  for (int i = 0; i < 5; ++i) length += w[i] * ((4 * t[i] - 3) * a + (4 - 8 * t[i]) * m + (4 * t[i] - 1) * b).norm();
  return length;
}

// Per layer (index 0..9), |curved / straight - 1| of each column edge: the shortest straight edge
// of each layer tet (the layers' aspect ratio is >= 30: a column edge is far shorter than the others).
std::vector<std::vector<double>> column_changes(const PipelineResult& r, const QuadraticTetMesh& curved) {
  const Points& straight = r.volume.vertices;
  std::map<std::pair<int, int>, std::pair<int, double>> edges;  // (a, b) -> (layer, change)
  for (Eigen::Index t = 0; t < curved.tets.rows(); ++t) {
    if (r.tet_layer(t) <= 0) continue;
    int shortest = 0;
    double length = 1e300;
    for (int k = 0; k < 6; ++k) {
      const double l = (straight.row(curved.tets(t, kTetEdge[k][0])) - straight.row(curved.tets(t, kTetEdge[k][1]))).norm();
      if (l < length) length = l, shortest = k;
    }
    const int a = curved.tets(t, kTetEdge[shortest][0]), b = curved.tets(t, kTetEdge[shortest][1]);
    const double arc = arc_length(curved.nodes.row(a), curved.nodes.row(curved.tets(t, 4 + shortest)), curved.nodes.row(b));
    edges[{std::min(a, b), std::max(a, b)}] = {r.tet_layer(t) - 1, std::abs(arc / length - 1)};
  }
  std::vector<std::vector<double>> changes(kLayers);
  for (const auto& [edge, value] : edges) changes[value.first].push_back(value.second);
  return changes;
}

int over_ten_percent(const std::vector<double>& changes) {
  return static_cast<int>(std::count_if(changes.begin(), changes.end(), [](double c) { return c > 0.1; }));
}

TEST(OptimizeLayers, CylinderLayersKeepTheirThicknessAndTheMeshIsCertified) {
  const PipelineResult r = layered_cylinder();
  ASSERT_TRUE(r.boundary_layer && r.quality && r.curving);
  ASSERT_EQ(r.tet_layer.size(), r.curving->mesh.tets.rows());
  QuadraticTetMesh mesh = r.curving->mesh;
  OptimizeOptions options;
  options.threads = 2;
  options.keep_shape.assign(r.tet_layer.data(), r.tet_layer.data() + r.tet_layer.size());
  const OptimizeReport report = optimize_quality(r.cad, r.curving->report.relaxed_nodes, options, &mesh, silent());
  EXPECT_GT(report.moved_nodes, 0);
  // Certified, never worse than the curving's, and every boundary node on its CAD entity.
  CertifyOptions certify_options;
  certify_options.threads = 2;
  const QualityReport q = quality_report(certify(mesh.nodes, mesh.tets, certify_options));
  EXPECT_EQ(q.certified_invalid, 0);
  EXPECT_EQ(q.undecided, 0);
  EXPECT_GE(q.min_scaled_jacobian, r.quality->min_scaled_jacobian);
  const double tolerance = 1e-9 * r.cad.info.bbox_diagonal;
  for (Eigen::Index n = 0; n < mesh.nodes.rows(); ++n) {
    const Eigen::Vector3d p = mesh.nodes.row(n).transpose();
    if (mesh.node_dim(n) == 2) EXPECT_LT(project_to_face(r.cad, mesh.node_entity(n), p).distance, tolerance) << n;
    if (mesh.node_dim(n) == 1) EXPECT_LT(project_to_edge(r.cad, mesh.node_entity(n), p).distance, tolerance) << n;
  }
  const std::vector<std::vector<double>> changes = column_changes(r, mesh), elastic = column_changes(r, r.curving->mesh);
  for (int k = 0; k < kLayers; ++k) {
    std::vector<double> c = changes[k];
    ASSERT_GT(c.size(), 100u) << "layer " << k + 1;
    std::nth_element(c.begin(), c.begin() + c.size() / 2, c.end());
    EXPECT_LT(c[c.size() / 2], 0.01) << "layer " << k + 1 << ": median thickness change";
    // Within 10% for at least 95% of the columns, and no column more than the elastic curving
    // alone already changed (it leaves a few in the first layers, up to 6x: README).
    EXPECT_LE(over_ten_percent(changes[k]), 0.05 * changes[k].size()) << "layer " << k + 1;
    EXPECT_LE(over_ten_percent(changes[k]), over_ten_percent(elastic[k])) << "layer " << k + 1;
  }
}

}  // namespace
}  // namespace curvemesh::testing
