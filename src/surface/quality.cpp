// surface_quality: angles, edge lengths and vertex-to-CAD distances of a SurfaceMesh.
#include <algorithm>
#include <cmath>

#include "surface/surface_internal.h"

namespace curvemesh {

SurfaceQuality surface_quality(const SurfaceMesh& s, const CadModel* model) {
  SurfaceQuality q;
  q.triangles = int(s.triangles.rows());
  q.min_angle_deg = 180;
  q.min_edge = std::numeric_limits<double>::max();
  int below20 = 0, below10 = 0;
  for (int t = 0; t < s.triangles.rows(); ++t) {
    Eigen::Vector3d x[3];
    for (int i = 0; i < 3; ++i) x[i] = s.vertices.row(s.triangles(t, i)).transpose();
    const double a = surface_detail::min_angle(x[0], x[1], x[2]) * 180 / M_PI;
    double big = 0;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d u = x[(i + 1) % 3] - x[i], v = x[(i + 2) % 3] - x[i];
      big = std::max(big, std::atan2(u.cross(v).norm(), u.dot(v)) * 180 / M_PI);
      q.min_edge = std::min(q.min_edge, u.norm());
      q.max_edge = std::max(q.max_edge, u.norm());
    }
    q.max_angle_deg = std::max(q.max_angle_deg, big);
    if (a < q.min_angle_deg) q.min_angle_deg = a, q.worst_triangle = t;
    below20 += a < 20;
    below10 += a < 10;
  }
  if (q.triangles) {
    q.pct_below_20deg = 100.0 * below20 / q.triangles;
    q.pct_below_10deg = 100.0 * below10 / q.triangles;
  } else {
    q.min_angle_deg = q.min_edge = 0;
  }
  if (model) {
    q.max_vertex_distance = 0;
    for (int v = 0; v < s.vertices.rows(); ++v) {
      const Eigen::Vector3d p = s.vertices.row(v).transpose();
      const int dim = s.vertex_on.dim(v), e = s.vertex_on.entity(v);
      double d = 0;
      if (dim == 0) {
        d = (vertex_point(*model, e) - p).norm();
      } else if (dim == 1) {
        const double t = s.vertex_on.param(v, 0);
        d = std::max(project_to_edge(*model, e, p, &t).distance, (edge_point(*model, e, t) - p).norm());
      } else if (dim == 2) {
        const Eigen::Vector2d uv = s.vertex_on.param.row(v).transpose();
        d = std::max(project_to_face(*model, e, p, &uv).distance, (face_point(*model, e, uv) - p).norm());
      }
      if (d > q.max_vertex_distance) q.max_vertex_distance = d, q.farthest_vertex = v;
    }
  }
  return q;
}

}  // namespace curvemesh
