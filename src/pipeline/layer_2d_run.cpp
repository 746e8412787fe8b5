// 2D boundary layers in the triangle pipeline: grown on the surface mesh (volume/boundary_layer_2d.h),
// their nodes given face parameters, and measured once curved (column angle, layer thickness).
#include <algorithm>
#include <cmath>
#include <map>

#include "curvemesh/core/error.h"
#include "pipeline/stages.h"

namespace curvemesh::pipeline_detail {
namespace {

using Eigen::Vector3d;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

// The mid-node of each corner pair of the P2 triangles.
std::map<std::pair<int, int>, int> mid_nodes(const QuadraticTriMesh& m) {
  static constexpr int kEdge[3][2] = {{0, 1}, {1, 2}, {2, 0}};
  std::map<std::pair<int, int>, int> mid;
  for (Eigen::Index f = 0; f < m.triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) mid[std::minmax(m.triangles(f, kEdge[k][0]), m.triangles(f, kEdge[k][1]))] = m.triangles(f, 3 + k);
  return mid;
}

// Arc length of the P2 edge x0, xm (mid-node), x1 (5-point Gauss-Legendre).
double p2_length(const Vector3d& x0, const Vector3d& xm, const Vector3d& x1) {
  static constexpr double kS[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
  static constexpr double kW[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665, 0.2369268850561891};
  double l = 0;
  for (int i = 0; i < 5; ++i) {
    const double s = 0.5 * (kS[i] + 1);
    l += 0.5 * kW[i] * (x0 * (4 * s - 3) + xm * (4 - 8 * s) + x1 * (4 * s - 1)).norm();
  }
  return l;
}

// The in-plane unit normal of CAD edge `edge` at parameter t (either sign).
Vector3d edge_normal(const CadModel& cad, int edge, double t, const Vector3d& plane_normal) {
  const Eigen::Vector2d range = edge_range(cad, edge);
  const double d = 1e-6 * (range(1) - range(0));
  const double a = std::max(range(0), t - d), b = std::min(range(1), t + d);
  return plane_normal.cross(edge_point(cad, edge, b) - edge_point(cad, edge, a)).normalized();
}

double angle_deg(const Vector3d& u, const Vector3d& n) {
  return std::acos(std::min(1.0, std::abs(u.normalized().dot(n)))) * 180 / M_PI;
}

}  // namespace

PlanarLayer grow_planar_layer(const PipelineOptions& options, const CadModel& cad, const io::MeshUnit& unit,
                              const SurfaceMesh& surface, const Vector3d& normal, const Log& log) {
  BoundaryLayerOptions o = options.boundary_layer;
  o.faces = boundary_layer_edges(options.boundary_layer_faces, cad);
  o.first_height /= unit.scale_from_file;
  o.thickness /= unit.scale_from_file;
  PlanarLayer layer = planar_boundary_layer(surface, normal, o, log);
  SurfaceMesh& m = layer.mesh;
  for (Eigen::Index i = 0; i < layer.column_nodes.size(); ++i) {
    const int v = layer.column_nodes.data()[i];
    m.vertex_on.param.row(v) = project_to_face(cad, m.vertex_on.entity(v), m.vertices.row(v).transpose()).uv.transpose();
  }
  return layer;
}

PlanarLayerReport measure_planar_layer(const CadModel& cad, const PlanarLayer& layer, const QuadraticTriMesh& curved,
                                       const Vector3d& normal) {
  PlanarLayerReport r;
  r.edges = layer.edges;
  r.layers = static_cast<int>(layer.heights.size());
  r.first_height = layer.heights.empty() ? 0 : layer.heights.front();
  for (double h : layer.heights) r.thickness += h;
  r.columns = static_cast<int>(layer.column_base.size());
  r.fans = layer.fans;
  r.layer_triangles = layer.layer_triangles;
  r.core_triangles = layer.core_triangles;
  const auto mid = mid_nodes(curved);
  const Points& straight = layer.mesh.vertices;
  const Points& x = curved.nodes;
  std::vector<double> straight_angle, angle, aspect;
  std::vector<std::vector<double>> change(r.layers);
  for (int c = 0; c < r.columns; ++c) {
    const int base = layer.column_base[c];
    if (layer.column_in_fan[c] || curved.node_dim(base) != 1) continue;
    ++r.measured_columns;
    const Vector3d n = edge_normal(cad, curved.node_entity(base), curved.node_param(base, 0), normal);
    const int c1 = layer.column_nodes(c, 0);
    const Vector3d x0 = x.row(base).transpose(), xm = x.row(mid.at(std::minmax(base, c1))).transpose(), x1 = x.row(c1).transpose();
    straight_angle.push_back(angle_deg((straight.row(c1) - straight.row(base)).transpose(), n));
    angle.push_back(angle_deg(-3 * x0 + 4 * xm - x1, n));
    for (int k = 0; k < r.layers; ++k) {
      const int a = k == 0 ? base : layer.column_nodes(c, k - 1), b = layer.column_nodes(c, k);
      const double l_straight = (straight.row(b) - straight.row(a)).norm();
      const double l = p2_length(x.row(a).transpose(), x.row(mid.at(std::minmax(a, b))).transpose(), x.row(b).transpose());
      change[k].push_back(std::abs(l / l_straight - 1));
    }
  }
  for (Eigen::Index s = 0; s < layer.mesh.curve_segments.rows(); ++s) {
    const double l = (straight.row(layer.mesh.curve_segments(s, 0)) - straight.row(layer.mesh.curve_segments(s, 1))).norm();
    if (std::find(r.edges.begin(), r.edges.end(), layer.mesh.segment_curve(s)) == r.edges.end()) continue;
    aspect.push_back(l / r.first_height);
  }
  r.straight_angle_median_deg = quantile(straight_angle, 0.5);
  r.straight_angle_max_deg = quantile(straight_angle, 1);
  r.angle_median_deg = quantile(angle, 0.5);
  r.angle_p95_deg = quantile(angle, 0.95);
  r.angle_max_deg = quantile(angle, 1);
  for (const auto& c : change) r.thickness_change_median.push_back(quantile(c, 0.5)), r.thickness_change_max.push_back(quantile(c, 1));
  r.min_first_aspect = quantile(aspect, 0);
  r.median_first_aspect = quantile(aspect, 0.5);
  return r;
}

nlohmann::json planar_layer_json(const PlanarLayerReport& r, double scale) {
  return {{"edges", r.edges}, {"layers", r.layers}, {"group", r.group}, {"group_name", "boundary_layer"},
          {"first_height", r.first_height * scale}, {"thickness", r.thickness * scale}, {"growth", r.growth},
          {"columns", r.columns}, {"fans", r.fans}, {"measured_columns", r.measured_columns},
          {"layer_triangles", r.layer_triangles}, {"core_triangles", r.core_triangles},
          {"min_first_aspect_ratio", r.min_first_aspect}, {"median_first_aspect_ratio", r.median_first_aspect},
          {"straight_angle_median_deg", r.straight_angle_median_deg}, {"straight_angle_max_deg", r.straight_angle_max_deg},
          {"angle_median_deg", r.angle_median_deg}, {"angle_p95_deg", r.angle_p95_deg}, {"angle_max_deg", r.angle_max_deg},
          {"thickness_change_median", r.thickness_change_median}, {"thickness_change_max", r.thickness_change_max}};
}

}  // namespace curvemesh::pipeline_detail
