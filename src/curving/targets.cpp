#include "curvemesh/curving/targets.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>
#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/curving/control_net.h"
#include "curving/cad_params.h"
#include "curvemesh/core/parallel.h"

namespace curvemesh {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

struct Counters {
  std::atomic<int> curve_projected{0}, face_parametric{0}, straight{0};
};

Vector3d vertex_xyz(const TetMesh& mesh, int v) { return mesh.vertices.row(v).transpose(); }

Vector3d curve_target(const TetMesh& mesh, const CadModel& model, int edge, int a, int b, double jump,
                      Counters& count) {
  const Vector3d xa = vertex_xyz(mesh, a), xb = vertex_xyz(mesh, b), mid = 0.5 * (xa + xb);
  const double limit = jump * (xb - xa).norm();
  const detail::CurveSpan span = detail::curve_span(mesh, model, edge, a, b);
  double tm = span.at(0.5);
  const Vector3d p = edge_point(model, edge, tm);
  if ((p - mid).norm() <= limit) return p;
  ++count.curve_projected;
  const EdgePoint q = project_to_edge(model, edge, mid, &tm);
  if ((q.point - mid).norm() <= limit) return q.point;
  ++count.straight;
  return mid;
}

Vector3d face_target(const TetMesh& mesh, const CadModel& model, int face, int a, int b, double jump,
                     Counters& count) {
  const Vector3d xa = vertex_xyz(mesh, a), xb = vertex_xyz(mesh, b), mid = 0.5 * (xa + xb);
  const double limit = jump * (xb - xa).norm();
  Vector2d ua, ub;
  detail::edge_uvs(mesh, model, face, a, b, &ua, &ub);
  const Vector2d guess = 0.5 * (ua + ub);
  auto accept = [&](const FacePoint& fp) { return detail::normal_projection(model, face, mid, fp, limit, (xb - xa).norm()); };
  FacePoint best = project_to_face(model, face, mid, &guess);
  if (accept(best)) return best.point;
  const Vector2d* seeds[3] = {&ua, &ub, nullptr};
  for (const Vector2d* seed : seeds) {
    const FacePoint fp = project_to_face(model, face, mid, seed);
    if (accept(fp)) return fp.point;
  }
  ++count.face_parametric;
  // Poles: a vertex at a pole has an arbitrary u; the parametric midpoint then uses the other u.
  for (const Vector2d& uv : {guess, Vector2d(ua(0), guess(1)), Vector2d(ub(0), guess(1))}) {
    const Vector3d p = face_point(model, face, uv);
    if ((p - mid).norm() <= limit) return p;
  }
  ++count.straight;
  return mid;
}

}  // namespace

namespace detail {

bool normal_projection(const CadModel& model, int face, const Vector3d& from, const FacePoint& fp, double limit,
                       double length) {
  const Vector3d d = fp.point - from;
  if (d.norm() > limit) return false;
  if (d.norm() <= 1e-9 * length) return true;
  try {
    const Vector3d n = face_normal(model, face, fp.uv);
    if (!(n.norm() > 0.5)) return true;
    return (d - d.dot(n) * n).norm() <= 0.5 * d.norm();
  } catch (const Error&) {
    return true;  // no normal there: the distance test alone
  }
}

double CurveSpan::at(double s) const {
  double t = ta + s * (tb - ta);
  if (closed && t > range(1)) t -= range(1) - range(0);
  return t;
}

double vertex_t(const TetMesh& mesh, const CadModel& model, int edge, int v) {
  const auto& on = mesh.vertex_on;
  if (on.dim.size() > v && on.dim(v) == 1 && on.entity(v) == edge) return on.param(v, 0);
  return project_to_edge(model, edge, vertex_xyz(mesh, v)).t;
}

CurveSpan curve_span(const TetMesh& mesh, const CadModel& model, int edge, int a, int b) {
  CurveSpan span;
  span.ta = vertex_t(mesh, model, edge, a);
  span.tb = vertex_t(mesh, model, edge, b);
  span.range = edge_range(model, edge);
  const double length = span.range(1) - span.range(0);
  span.closed = (edge_point(model, edge, span.range(0)) - edge_point(model, edge, span.range(1))).norm() <=
                1e-9 * std::max(model.info.bbox_diagonal, 1e-300);
  if (span.closed && std::abs(span.ta - span.tb) > 0.5 * length) (span.ta < span.tb ? span.ta : span.tb) += length;
  return span;
}

// uv of vertex v on `face`, near `hint` when given (seams: the representative closest to it).
bool vertex_uv(const TetMesh& mesh, const CadModel& model, int face, int v, const Vector2d* hint, Vector2d* uv) {
  const auto& on = mesh.vertex_on;
  const int dim = on.dim.size() > v ? on.dim(v) : 3;
  if (dim == 2 && on.entity(v) == face) {
    *uv = on.param.row(v).transpose();
    return true;
  }
  if (dim == 1) {
    try {
      Vector2d best = edge_uv_on_face(model, on.entity(v), face, on.param(v, 0), 0);
      if (hint) {
        const Vector2d other = edge_uv_on_face(model, on.entity(v), face, on.param(v, 0), 1);
        if ((other - *hint).norm() < (best - *hint).norm()) best = other;
      }
      *uv = best;
      return true;
    } catch (const Error&) {
      // No pcurve of that edge on this face: project below.
    }
  }
  const FacePoint fp = project_to_face(model, face, vertex_xyz(mesh, v), hint);
  *uv = fp.uv;
  return true;
}

void edge_uvs(const TetMesh& mesh, const CadModel& model, int face, int a, int b, Vector2d* ua, Vector2d* ub) {
  // A vertex inside this face has unambiguous uv: take it first, then the other (on a seam, a
  // pole, or projected) near it. Otherwise a seam vertex could take the far copy of its u and the
  // uv midpoint would lie on the other side of the face (e.g. next to a sphere's pole).
  const auto& on = mesh.vertex_on;
  const bool b_first = on.dim.size() > std::max(a, b) && !(on.dim(a) == 2 && on.entity(a) == face) &&
                       on.dim(b) == 2 && on.entity(b) == face;
  if (b_first) {
    vertex_uv(mesh, model, face, b, nullptr, ub);
    vertex_uv(mesh, model, face, a, ub, ua);
  } else {
    vertex_uv(mesh, model, face, a, nullptr, ua);
    vertex_uv(mesh, model, face, b, ua, ub);
  }
}

}  // namespace detail

BoundaryTargets compute_boundary_targets(const TetMesh& mesh, const CadModel& model, const TargetOptions& options,
                                         const Log& log, TargetStats* stats) {
  Stopwatch watch;
  const MeshEdges all = mesh_edges(mesh.tets, mesh.boundary_triangles);
  // Unique boundary edges (sorted by edge id), with one CAD face each.
  std::vector<int> edge_face(all.edges.rows(), 0);
  std::vector<int> edge_curve(all.edges.rows(), 0);
  std::vector<int> ids;
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int e = all.tri_edges(f, k);
      if (edge_face[e] == 0) {
        edge_face[e] = mesh.boundary_face.size() > f ? mesh.boundary_face(f) : 0;
        ids.push_back(e);
      }
    }
  for (Eigen::Index s = 0; s < mesh.curve_segments.rows(); ++s) {
    const int e = find_edge(all.edges, mesh.curve_segments(s, 0), mesh.curve_segments(s, 1));
    if (e >= 0 && mesh.segment_curve.size() > s) edge_curve[e] = mesh.segment_curve(s);
  }
  std::sort(ids.begin(), ids.end());
  const int n = static_cast<int>(ids.size());
  for (int e : ids) {
    CURVEMESH_VERIFY(edge_curve[e] > 0 || (edge_face[e] >= 1 && edge_face[e] <= model.info.faces), Stage::curving,
                     ExitCode::curving, "boundary edge " << e << " has CAD face " << edge_face[e] << " out of range");
    CURVEMESH_VERIFY(edge_curve[e] <= model.info.edges, Stage::curving, ExitCode::curving,
                     "boundary edge " << e << " has CAD edge " << edge_curve[e] << " out of range");
  }
  BoundaryTargets out;
  out.edges.resize(n, 2);
  out.midpoints.resize(n, 3);
  out.dim.resize(n);
  out.entity.resize(n);
  Counters count;
  parallel_for(n, options.threads, [&](long long begin, long long end) {
    for (long long i = begin; i < end; ++i) {
      const int e = ids[i];
      const int a = all.edges(e, 0), b = all.edges(e, 1);
      out.edges.row(i) << a, b;
      if (edge_curve[e] > 0) {
        out.dim(i) = 1;
        out.entity(i) = edge_curve[e];
        out.midpoints.row(i) = curve_target(mesh, model, edge_curve[e], a, b, options.jump_factor, count).transpose();
      } else {
        out.dim(i) = 2;
        out.entity(i) = edge_face[e];
        out.midpoints.row(i) = face_target(mesh, model, edge_face[e], a, b, options.jump_factor, count).transpose();
      }
    }
  }, 32);  // CAD projections: a few dozen per chunk balance the threads
  TargetStats s;
  s.curve_edges = static_cast<int>((out.dim.array() == 1).count());
  s.face_edges = n - s.curve_edges;
  s.curve_projected = count.curve_projected;
  s.face_parametric = count.face_parametric;
  s.straight = count.straight;
  if (stats) *stats = s;
  std::ostringstream os;
  os << "curving: targets for " << n << " boundary edges (" << s.curve_edges << " on CAD edges, " << s.face_edges
     << " on faces; fallbacks: " << s.curve_projected << " curve projections, " << s.face_parametric
     << " face uv midpoints, " << s.straight << " left straight) in " << watch.seconds() << " s";
  log.verbose(os.str());
  compute_target_parameters(mesh, model, {}, options.threads, &out);
  return out;
}

void compute_target_parameters(const TetMesh& mesh, const CadModel& model, const std::vector<int>& rows, int threads,
                               BoundaryTargets* targets) {
  const Eigen::Index n = targets->edges.rows();
  if (targets->params.rows() != n) targets->params = Params::Zero(n, 2);
  std::vector<int> todo = rows;
  if (todo.empty()) {
    todo.resize(n);
    for (Eigen::Index b = 0; b < n; ++b) todo[b] = static_cast<int>(b);
  }
  parallel_for(static_cast<long long>(todo.size()), threads, [&](long long begin, long long end) {
    for (long long i = begin; i < end; ++i) {
      const int b = todo[i], a = targets->edges(b, 0), c = targets->edges(b, 1), entity = targets->entity(b);
      const Vector3d p = targets->midpoints.row(b).transpose();
      // A seeded projection can end at another local minimum (measured on periodic_bspline): then
      // the unseeded one, which comes back at distance ~0 for a point on the entity.
      const double on_entity = 1e-9 * model.info.bbox_diagonal;
      try {
        if (targets->dim(b) == 1) {
          double guess = detail::curve_span(mesh, model, entity, a, c).at(0.5);
          EdgePoint q = project_to_edge(model, entity, p, &guess);
          if (q.distance > on_entity) q = project_to_edge(model, entity, p);
          targets->params(b, 0) = q.t;
        } else {
          Vector2d ua, uc;
          detail::edge_uvs(mesh, model, entity, a, c, &ua, &uc);
          const Vector2d guess = 0.5 * (ua + uc);
          FacePoint q = project_to_face(model, entity, p, &guess);
          if (q.distance > on_entity) q = project_to_face(model, entity, p);
          targets->params.row(b) = q.uv.transpose();
        }
      } catch (const Error&) {
        // No parameters: the row keeps zeros; users treat them as a guess only.
      }
    }
  });
}

BoundaryTargets compute_boundary_targets(const TetMesh& mesh, const CadModel& model, const Log& log) {
  return compute_boundary_targets(mesh, model, TargetOptions{}, log);
}

}  // namespace curvemesh
