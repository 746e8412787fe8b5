// Curving and the optimiser keep boundary layers (issue 13, "Done when": column angle to the CAD
// normal <= 5 deg median and <= 20 deg max outside CAD edges, layer thickness within 10% of the
// linear mesh's, certified, on the CAD). On cad-samples/cylinder_in_box.step with 10 layers on the
// cylinder (first height 0.012, 16 segments per circle, as in test_pipeline_boundary_layer.cpp):
//  - the whole pipeline (the layer's edges carried with the wall, stages.h's carry_layer_curving;
//    then the optimiser): every inner column edge's P2 tangent against the CAD normal and its arc
//    length against its length in the linear mesh (elastic curving of the layer's mid-nodes gave
//    tangents to 56 deg and a first layer 6.9x thicker at one column: bench/RESULTS-boundary-layer.md
//    of edc5804);
//  - the curving's mesh optimised with the layer's tets as shape targets (optimize.h's keep_shape):
//    certified, and no column edge changed more than the curving left (without targets the
//    optimiser tilts the top layer's columns: up to 14 deg on this cylinder).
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

PipelineResult layered_cylinder(bool optimize = false) {
  PipelineOptions o;
  o.input = std::string(CURVEMESH_SAMPLES_DIR) + "/cylinder_in_box.step";
  const CadModel cad = load_cad(o.input, {}, silent());
  o.order = 2;
  o.threads = 2;
  o.optimize = optimize;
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

// The column edge of layer tet t: its shortest straight edge (the layers' aspect ratio is >= 30: a
// column edge is far shorter than the others). Its local edge index and straight length.
std::pair<int, double> column_edge(const Points& straight, const Tets10& tets, Eigen::Index t) {
  int shortest = 0;
  double length = 1e300;
  for (int k = 0; k < 6; ++k) {
    const double l = (straight.row(tets(t, kTetEdge[k][0])) - straight.row(tets(t, kTetEdge[k][1]))).norm();
    if (l < length) length = l, shortest = k;
  }
  return {shortest, length};
}

// Per layer (index 0..9), |curved / straight - 1| of each column edge.
std::vector<std::vector<double>> column_changes(const PipelineResult& r, const QuadraticTetMesh& curved) {
  const Points& straight = r.volume.vertices;
  std::map<std::pair<int, int>, std::pair<int, double>> edges;  // (a, b) -> (layer, change)
  for (Eigen::Index t = 0; t < curved.tets.rows(); ++t) {
    if (r.tet_layer(t) <= 0) continue;
    const auto [shortest, length] = column_edge(straight, curved.tets, t);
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

// The tangents of the P2 edge a-m-b at its two ends.
std::pair<Eigen::Vector3d, Eigen::Vector3d> end_tangents(const Eigen::Vector3d& a, const Eigen::Vector3d& m,
                                                         const Eigen::Vector3d& b) {
  return {-3 * a + 4 * m - b, a - 4 * m + 3 * b};
}

double angle_deg(const Eigen::Vector3d& v, const Eigen::Vector3d& n) {
  return std::acos(std::min(1.0, std::abs(v.normalized().dot(n)))) * 180 / M_PI;
}

TEST(OptimizeLayers, CurvedCylinderColumnsFollowTheCadNormalAndKeepTheirThickness) {
  const PipelineResult r = layered_cylinder(true);
  ASSERT_TRUE(r.boundary_layer && r.quality && r.fidelity && r.curving);
  EXPECT_GE(r.boundary_layer->min_first_aspect, 100);
  EXPECT_EQ(r.quality->certified_invalid, 0);
  EXPECT_EQ(r.quality->undecided, 0);
  EXPECT_LT(r.fidelity->max_node_distance_rel, 1e-9);
  const QuadraticTetMesh& curved = r.curving->mesh;
  const Points& straight = r.volume.vertices;
  const int face = cylinder_face(r.cad);
  const Tags& dim = r.volume.vertex_on.dim;
  // Inner columns: nodes inside the volume, or the base inside the cylinder's face (not on a side
  // face or a CAD edge).
  auto inner = [&](int v) { return dim(v) == 3 || (dim(v) == 2 && r.volume.vertex_on.entity(v) == face); };
  std::vector<std::vector<double>> angles(kLayers), changes(kLayers);
  std::map<std::pair<int, int>, bool> seen;
  for (Eigen::Index t = 0; t < curved.tets.rows(); ++t) {
    if (r.tet_layer(t) <= 0) continue;
    const auto [shortest, length] = column_edge(straight, curved.tets, t);
    const int a = curved.tets(t, kTetEdge[shortest][0]), b = curved.tets(t, kTetEdge[shortest][1]);
    if (!inner(a) || !inner(b) || !seen.insert({{std::min(a, b), std::max(a, b)}, true}).second) continue;
    const Eigen::Vector3d pa = curved.nodes.row(a).transpose(), pb = curved.nodes.row(b).transpose();
    const Eigen::Vector3d pm = curved.nodes.row(curved.tets(t, 4 + shortest)).transpose();
    // The CAD normal where the edge's wall-side end projects onto the cylinder.
    const FacePoint fa = project_to_face(r.cad, face, pa), fb = project_to_face(r.cad, face, pb);
    const Eigen::Vector3d n = face_normal(r.cad, face, fa.distance < fb.distance ? fa.uv : fb.uv);
    const auto [ta, tb] = end_tangents(pa, pm, pb);
    const int layer = r.tet_layer(t) - 1;
    angles[layer].push_back(std::max(angle_deg(ta, n), angle_deg(tb, n)));
    changes[layer].push_back(std::abs(arc_length(pa.transpose(), pm.transpose(), pb.transpose()) / length - 1));
  }
  for (int k = 0; k < kLayers; ++k) {
    std::vector<double> a = angles[k];
    ASSERT_GT(a.size(), 150u) << "layer " << k + 1;
    std::nth_element(a.begin(), a.begin() + a.size() / 2, a.end());
    EXPECT_LE(a[a.size() / 2], 5) << "layer " << k + 1 << ": median column angle to the CAD normal";
    EXPECT_LE(*std::max_element(a.begin(), a.end()), 20) << "layer " << k + 1 << ": largest column angle";
    EXPECT_EQ(over_ten_percent(changes[k]), 0) << "layer " << k + 1 << ": columns whose thickness changed > 10%";
  }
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
