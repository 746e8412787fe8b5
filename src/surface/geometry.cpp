// Surface evaluation, curvature and size field of the surface mesher.
#include <BRepTools.hxx>
#include <TopoDS.hxx>
#include <GeomAbs_SurfaceType.hxx>
#include <gp_Pnt.hxx>
#include <gp_Vec.hxx>

#include <algorithm>
#include <cmath>

#include "cad/surface_newton.h"
#include "curvemesh/core/error.h"
#include "surface/surface_internal.h"

namespace curvemesh::surface_detail {
SizeParams resolve_size_params(const SurfaceOptions& o) {
  SizeParams p;
  p.size = o.size;
  p.min_size = o.min_size > 0 ? std::min(o.min_size, o.size) : o.size / 20;
  p.gradation = o.gradation > 0 ? o.gradation : 0.35;
  p.segments_per_circle = o.segments_per_circle;
  for (const SizePoint& point : o.size_points)
    CURVEMESH_VERIFY(point.h > 0 && point.x.allFinite(), Stage::surface, ExitCode::usage,
                     "surface: a size point needs a finite position and h > 0, got h = " << point.h);
  p.points = o.size_points;
  p.deadline = o.deadline;
  return p;
}

double curvature_size(double kappa, const SizeParams& p) {
  if (p.segments_per_circle <= 0 || !(kappa > 0)) return p.size;
  const double h = 2 * M_PI / (p.segments_per_circle * kappa);
  return std::clamp(h, p.min_size, p.size);
}

FaceGeometry::FaceGeometry(const TopoDS_Face& face_any)
    : face_(TopoDS::Face(face_any.Oriented(TopAbs_FORWARD))), surf_(face_) {
  const TopoDS_Face& face = face_;
  planar = surf_.GetType() == GeomAbs_Plane;
  double u0, u1, v0, v1;
  BRepTools::UVBounds(face, u0, u1, v0, v1);
  uv_box << u0, u1, v0, v1;
  double su = 0, sv = 0;
  const int n = 5;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Eigen::Vector3d p, du, dv;
      d1({u0 + (u1 - u0) * (i + 0.5) / n, v0 + (v1 - v0) * (j + 0.5) / n}, p, du, dv);
      su += du.norm();
      sv += dv.norm();
    }
  su /= n * n;
  sv /= n * n;
  const double fallback = std::max({su, sv, 1e-300});
  scale << (su > 1e-12 * fallback ? su : fallback), (sv > 1e-12 * fallback ? sv : fallback);
  if (!planar) props_ = std::make_unique<BRepLProp_SLProps>(surf_, 2, 1e-12);
}

Eigen::Vector3d FaceGeometry::point(const Eigen::Vector2d& uv) const {
  return to_eigen(surf_.Value(uv.x(), uv.y()).XYZ());
}

void FaceGeometry::d1(const Eigen::Vector2d& uv, Eigen::Vector3d& p, Eigen::Vector3d& su,
                      Eigen::Vector3d& sv) const {
  gp_Pnt P;
  gp_Vec U, V;
  surf_.D1(uv.x(), uv.y(), P, U, V);
  p = to_eigen(P.XYZ());
  su = to_eigen(U.XYZ());
  sv = to_eigen(V.XYZ());
}

double FaceGeometry::max_curvature(const Eigen::Vector2d& uv) const {
  if (planar) return 0;
  props_->SetParameters(uv.x(), uv.y());
  if (!props_->IsCurvatureDefined()) return 0;
  return std::max(std::abs(props_->MaxCurvature()), std::abs(props_->MinCurvature()));
}

Eigen::Vector2d FaceGeometry::project(const Eigen::Vector3d& target, const Eigen::Vector2d& uv) const {
  // A few plain Gauss-Newton steps: the mesher projects points that are near the surface already
  // (boundary nodes, smoothed positions), and its meshes were tuned with them.
  cad_detail::FootSearch search;
  search.max_iterations = 4;
  search.step_scale = scale;
  search.step_tol_rel = 1e-12;
  search.second_order = false;
  search.line_search = false;
  return cad_detail::newton_foot(surf_, target, uv, search, [](const Eigen::Vector2d& q) { return q; }).uv;
}

void FaceSize::finalize() {
  std::sort(sources_.begin(), sources_.end(), [](const Source& a, const Source& b) { return a.h < b.h; });
}

double FaceSize::operator()(const Eigen::Vector2d& uv, const Eigen::Vector3d& x) const {
  double h = std::min({p_.size, curvature_size(geom_.max_curvature(uv), p_), p_.point_size(x)});
  for (const Source& s : sources_) {
    if (s.h >= h) break;  // sorted by h: no later source can lower h
    h = std::min(h, s.h + p_.gradation * (x - s.x).norm());
  }
  return h;
}

std::array<double, 3> corner_angles(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d e[3] = {b - a, c - b, a - c};
  std::array<double, 3> angles;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& u = e[i];
    const Eigen::Vector3d v = -e[(i + 2) % 3];
    const bool degenerate = !(u.norm() > 0) || !(v.norm() > 0);
    angles[i] = degenerate ? 0.0 : std::atan2(u.cross(v).norm(), u.dot(v));
  }
  return angles;
}

double min_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const std::array<double, 3> angles = corner_angles(a, b, c);
  return std::min({M_PI, angles[0], angles[1], angles[2]});
}

}  // namespace curvemesh::surface_detail
