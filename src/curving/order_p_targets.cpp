// The CAD positions of an order-p mesh's boundary nodes (order_p_nodes.h's place_order_p_nodes).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>

#include "curvemesh/bezier/order_p.h"
#include "curvemesh/core/error.h"
#include "curvemesh/core/parallel.h"
#include "curvemesh/curving/order_p_nodes.h"
#include "curving/cad_params.h"

namespace curvemesh {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

struct Counters {
  std::atomic<int> arc_length{0}, curve_projected{0}, face_edge_parametric{0}, face_projected{0}, straight{0};
};

// A (u, v) point farther than this share of the edge from the projection of the straight position
// is off sideways (a pole); measured on a circle at a half-angle of 0.3, the two differ by 1% of the
// chord at P3.
constexpr double kSideways = 0.1;

Vector3d row3(const Points& x, int i) { return x.row(i).transpose(); }

// Curve parameters of the p-1 inner nodes of a segment at equal arc-length steps, from a polyline
// of 16 points per step (the nodes themselves are then exact curve points).
std::vector<double> arc_length_steps(const CadModel& model, int curve, const detail::CurveSpan& span, int p) {
  const int n = 16 * p;
  std::vector<double> length(n + 1, 0.0);
  Vector3d previous = edge_point(model, curve, span.at(0));
  for (int i = 1; i <= n; ++i) {
    const Vector3d q = edge_point(model, curve, span.at(double(i) / n));
    length[i] = length[i - 1] + (q - previous).norm();
    previous = q;
  }
  std::vector<double> s(p - 1);
  for (int k = 1; k < p; ++k) {
    const double goal = length[n] * k / p;
    const int i = static_cast<int>(std::upper_bound(length.begin(), length.end(), goal) - length.begin()) - 1;
    const int j = std::clamp(i, 0, n - 1);
    const double w = length[j + 1] > length[j] ? (goal - length[j]) / (length[j + 1] - length[j]) : 0;
    s[k - 1] = (j + w) / n;
  }
  return s;
}

// The p-1 nodes of mesh edge (a, b) on CAD edge `curve`.
void place_curve_nodes(const TetMesh& mesh, const CadModel& model, int curve, int a, int b, int first, int p,
                       double jump, OrderPTargets* out, Counters& count) {
  const detail::CurveSpan span = detail::curve_span(mesh, model, curve, a, b);
  std::vector<double> s(p - 1);
  for (int k = 1; k < p; ++k) s[k - 1] = double(k) / p;
  auto chords_even = [&](const std::vector<double>& steps) {
    double lo = HUGE_VAL, hi = 0;
    Vector3d previous = row3(mesh.vertices, a);
    for (int k = 0; k <= p - 1; ++k) {
      const Vector3d q = k < p - 1 ? edge_point(model, curve, span.at(steps[k])) : row3(mesh.vertices, b);
      lo = std::min(lo, (q - previous).norm());
      hi = std::max(hi, (q - previous).norm());
      previous = q;
    }
    return lo >= 0.5 * hi;
  };
  if (!chords_even(s)) {
    s = arc_length_steps(model, curve, span, p);
    ++count.arc_length;
  }
  const double limit = jump * (mesh.vertices.row(b) - mesh.vertices.row(a)).norm();
  for (int k = 1; k < p; ++k) {
    const int node = first + k - 1;
    const Vector3d straight = row3(out->position, node);
    double t = span.at(s[k - 1]);
    Vector3d q = edge_point(model, curve, t);
    if ((q - straight).norm() > limit) {
      ++count.curve_projected;
      const EdgePoint e = project_to_edge(model, curve, straight, &t);
      q = e.point, t = e.t;
      if ((q - straight).norm() > limit) {
        ++count.straight;
        out->unplaced[node] = 1;
        continue;
      }
    }
    out->position.row(node) = q.transpose();
    out->param(node, 0) = t;
  }
}

// The p-1 nodes of mesh edge (a, b) inside CAD face `face`, at equal arc-length steps along the
// projection of the straight edge onto the face (4 samples per step, each projected from the
// straight point seeded at the (u, v) interpolated between the ends; the nodes are projections
// too, at the straight points whose projections split the polyline equally). When a projection is
// rejected (detail::normal_projection), the face points at equal (u, v) steps, else straight.
void place_face_edge_nodes(const TetMesh& mesh, const CadModel& model, int face, int a, int b, int first, int p,
                           double jump, OrderPTargets* out, Counters& count) {
  Vector2d ua, ub;
  detail::edge_uvs(mesh, model, face, a, b, &ua, &ub);
  const Vector3d xa = row3(mesh.vertices, a), xb = row3(mesh.vertices, b);
  const double length = (xb - xa).norm(), limit = jump * length;
  const FaceProjector projector(model, face);
  auto project = [&](double s, FacePoint* fp) {
    const Vector3d straight = (1 - s) * xa + s * xb;
    *fp = projector.project_to_face(straight, (1 - s) * ua + s * ub);
    if (detail::normal_projection(model, face, straight, *fp, limit, length)) return true;
    *fp = project_to_face(model, face, straight);  // a seam or pole can mislead the seed: unseeded
    return detail::normal_projection(model, face, straight, *fp, limit, length);
  };
  const int n = 4 * p;
  std::vector<double> arc(n + 1, 0.0);
  bool ok = true;
  Vector3d previous = xa;
  for (int i = 1; i <= n && ok; ++i) {
    FacePoint fp;
    fp.point = xb;
    ok = i == n || project(double(i) / n, &fp);
    arc[i] = arc[i - 1] + (fp.point - previous).norm();
    previous = fp.point;
  }
  for (int k = 1; k < p; ++k) {
    const int node = first + k - 1;
    if (ok) {
      const double goal = arc[n] * k / p;
      const int i = std::clamp(static_cast<int>(std::upper_bound(arc.begin(), arc.end(), goal) - arc.begin()) - 1, 0, n - 1);
      const double w = arc[i + 1] > arc[i] ? (goal - arc[i]) / (arc[i + 1] - arc[i]) : 0;
      FacePoint fp;
      if (project((i + w) / n, &fp)) {
        out->position.row(node) = fp.point.transpose();
        out->param.row(node) = fp.uv.transpose();
        continue;
      }
    } else {
      // A sample's projection was rejected (near a CAD curve, where the straight edge leaves the
      // trimmed face): the projection of the node's own straight position, as P2's mid-node. The
      // (u, v) steps below can be far off along the edge where the parametrisation is uneven
      // (wing_fuselage: 0.2-0.5 of the edge, 14 P3 triangles folded).
      FacePoint fp;
      if (project(double(k) / p, &fp)) {
        out->position.row(node) = fp.point.transpose();
        out->param.row(node) = fp.uv.transpose();
        continue;
      }
    }
    ++count.face_edge_parametric;
    const Vector2d guess = (1.0 - double(k) / p) * ua + (double(k) / p) * ub;
    const Vector3d q = face_point(model, face, guess);
    if ((q - row3(out->position, node)).norm() <= limit) {
      out->position.row(node) = q.transpose();
      out->param.row(node) = guess.transpose();
    } else {
      ++count.straight;
      out->unplaced[node] = 1;
    }
  }
}

// The interior nodes of boundary triangle f (p >= 3) on its CAD face.
void place_face_nodes(const TetMesh& mesh, const OrderPLayout& layout, const CadModel& model, const TriBasis& basis,
                      Eigen::Index f, double jump, OrderPTargets* out, Counters& count) {
  const int face = mesh.boundary_face(f);
  const std::vector<MultiIndex>& lattice = basis.conversion.nodes;
  const int n = static_cast<int>(lattice.size());
  // Corner (u, v) as one patch: a corner inside the face first, the others next to it.
  int ref = 0;
  for (int i = 0; i < 3; ++i) {
    const int v = mesh.boundary_triangles(f, i);
    if (mesh.vertex_on.dim.size() > v && mesh.vertex_on.dim(v) == 2 && mesh.vertex_on.entity(v) == face) {
      ref = i;
      break;
    }
  }
  Vector2d uv[3];
  detail::vertex_uv(mesh, model, face, mesh.boundary_triangles(f, ref), nullptr, &uv[ref]);
  for (int i = 0; i < 3; ++i)
    if (i != ref) detail::vertex_uv(mesh, model, face, mesh.boundary_triangles(f, i), &uv[ref], &uv[i]);
  double longest = 0;
  for (int i = 0; i < 3; ++i)
    longest = std::max(longest, (mesh.vertices.row(mesh.boundary_triangles(f, i)) -
                                 mesh.vertices.row(mesh.boundary_triangles(f, (i + 1) % 3))).norm());
  const double limit = jump * longest;
  Eigen::Matrix<double, Eigen::Dynamic, 3> parametric(n, 3), projected(n, 3);
  Eigen::Matrix<double, Eigen::Dynamic, 2> uv_parametric(n, 2), uv_projected(n, 2);
  bool parametric_ok = true, projected_ok = true;
  // The face nodes are projected from the point the curved edges give them (edge_blend: at P3 the
  // centroid of the quadratic through corners and edge nodes, 1/4 the edge nodes - 1/6 the corners).
  const int p = layout.order;
  ElementPoints current(n, 3);
  for (int k = 0; k < n; ++k) current.row(k) = out->position.row(layout.tri_nodes(f, k));
  const ElementPoints blended = edge_blend(lattice, p, current);
  for (int k = 0; k < n; ++k) {
    const int node = layout.tri_nodes(f, k);
    parametric.row(k) = projected.row(k) = out->position.row(node);
    const bool inner = lattice[k][0] > 0 && lattice[k][1] > 0 && lattice[k][2] > 0;
    if (!inner) continue;
    const Vector2d guess = (lattice[k][0] * uv[0] + lattice[k][1] * uv[1] + lattice[k][2] * uv[2]) / p;
    const Vector3d straight = row3(out->position, node);
    const Vector3d q = face_point(model, face, guess);
    parametric.row(k) = q.transpose();
    uv_parametric.row(k) = guess.transpose();
    const Vector3d from = blended.row(k).transpose();
    const FacePoint fp = project_to_face(model, face, from, &guess);
    projected.row(k) = fp.point.transpose();
    uv_projected.row(k) = fp.uv.transpose();
    const bool normal = detail::normal_projection(model, face, from, fp, limit, longest) &&
                        (fp.point - straight).norm() <= limit;
    projected_ok = projected_ok && normal;
    parametric_ok = parametric_ok && (q - straight).norm() <= limit &&
                    (!normal || (q - fp.point).norm() <= kSideways * longest);
  }
  bool use_projection = !parametric_ok || projected_ok;
  const double s_first = use_projection ? (projected_ok ? curved_triangle_spread(basis, projected) : -HUGE_VAL)
                                        : curved_triangle_spread(basis, parametric);
  if (s_first < 0.5 && (use_projection ? parametric_ok : projected_ok))
    use_projection = curved_triangle_spread(basis, use_projection ? parametric : projected) > s_first
                         ? !use_projection
                         : use_projection;
  if (use_projection && !projected_ok) {
    count.straight += (layout.order - 1) * (layout.order - 2) / 2;
    for (int k = 0; k < n; ++k)
      if (lattice[k][0] > 0 && lattice[k][1] > 0 && lattice[k][2] > 0) out->unplaced[layout.tri_nodes(f, k)] = 1;
    return;
  }
  count.face_projected += use_projection;
  for (int k = 0; k < n; ++k) {
    if (!(lattice[k][0] > 0 && lattice[k][1] > 0 && lattice[k][2] > 0)) continue;
    const int node = layout.tri_nodes(f, k);
    out->position.row(node) = (use_projection ? projected : parametric).row(k);
    out->param.row(node) = (use_projection ? uv_projected : uv_parametric).row(k);
  }
}

}  // namespace

double curved_triangle_spread(const TriBasis& basis, const Eigen::Matrix<double, Eigen::Dynamic, 3>& lagrange) {
  const Vector3d a = lagrange.row(0).transpose(), b = lagrange.row(1).transpose(), c = lagrange.row(2).transpose();
  const Vector3d n = (b - a).cross(c - a);
  if (!(n.norm() > 0)) return 0;
  const ElementPoints control = to_bezier(basis.conversion, lagrange);
  return tri_jacobian_coefficients(basis, control, n.normalized()).minCoeff() / n.norm();
}

OrderPTargets place_order_p_nodes(const TetMesh& mesh, const OrderPLayout& layout, const CadModel& model,
                                  const TargetOptions& options, const Log& log, OrderPTargetStats* stats) {
  Stopwatch watch;
  const int p = layout.order;
  OrderPTargets out;
  out.position = straight_nodes(mesh, layout);
  out.param = Params::Zero(layout.num_nodes, 2);
  if (mesh.vertex_on.param.rows() == layout.num_vertices) out.param.topRows(layout.num_vertices) = mesh.vertex_on.param;
  out.boundary.assign(layout.num_nodes, 0);
  out.unplaced.assign(layout.num_nodes, 0);
  for (Eigen::Index i = 0; i < layout.tri_nodes.size(); ++i) out.boundary[layout.tri_nodes.data()[i]] = 1;
  // One CAD entity per boundary edge: its curve, else the face of the first triangle using it.
  const Eigen::Index ne = layout.edges.edges.rows();
  std::vector<int> edge_face(ne, 0), edge_curve(ne, 0), ids;
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int e = layout.edges.tri_edges(f, k);
      if (edge_face[e] == 0 && mesh.boundary_face.size() > f) {
        edge_face[e] = mesh.boundary_face(f);
        ids.push_back(e);
      }
    }
  for (Eigen::Index s = 0; s < mesh.curve_segments.rows(); ++s) {
    const int e = find_edge(layout.edges.edges, mesh.curve_segments(s, 0), mesh.curve_segments(s, 1));
    if (e >= 0 && mesh.segment_curve.size() > s) edge_curve[e] = mesh.segment_curve(s);
  }
  std::sort(ids.begin(), ids.end());
  for (int e : ids)
    CURVEMESH_VERIFY(edge_curve[e] <= model.info.edges && edge_face[e] >= 1 && edge_face[e] <= model.info.faces,
                     Stage::curving, ExitCode::curving, "boundary edge " << e << " has a CAD id out of range");
  Counters count;
  parallel_for(static_cast<long long>(ids.size()), options.threads, [&](long long begin, long long end) {
    for (long long i = begin; i < end; ++i) {
      const int e = ids[i], a = layout.edges.edges(e, 0), b = layout.edges.edges(e, 1);
      const int first = layout.edge_base + e * (p - 1);
      if (edge_curve[e] > 0)
        place_curve_nodes(mesh, model, edge_curve[e], a, b, first, p, options.jump_factor, &out, count);
      else
        place_face_edge_nodes(mesh, model, edge_face[e], a, b, first, p, options.jump_factor, &out, count);
    }
  }, 32);
  OrderPTargetStats s;
  for (int e : ids) (edge_curve[e] > 0 ? s.curve_nodes : s.face_edge_nodes) += p - 1;
  if (p >= 3) {
    const TriBasis basis = make_tri_basis(p);
    parallel_for(mesh.boundary_triangles.rows(), options.threads, [&](long long begin, long long end) {
      for (long long f = begin; f < end; ++f) place_face_nodes(mesh, layout, model, basis, f, options.jump_factor, &out, count);
    }, 32);
    s.face_nodes = static_cast<int>(mesh.boundary_triangles.rows()) * (p - 1) * (p - 2) / 2;
  }
  {
    const TriBasis basis = make_tri_basis(p);
    for (Eigen::Index f = 0; f < layout.tri_nodes.rows(); ++f) {
      Eigen::Matrix<double, Eigen::Dynamic, 3> x(layout.tri_nodes.cols(), 3);
      for (Eigen::Index k = 0; k < x.rows(); ++k) x.row(k) = out.position.row(layout.tri_nodes(f, k));
      s.folded_triangles += curved_triangle_spread(basis, x) <= 0;
    }
  }
  s.curve_arc_length = count.arc_length;
  s.curve_projected = count.curve_projected;
  s.face_edge_parametric = count.face_edge_parametric;
  s.face_projected = count.face_projected;
  s.straight = count.straight;
  if (stats) *stats = s;
  std::ostringstream os;
  os << "curving: order " << p << " boundary nodes: " << s.curve_nodes << " on CAD edges (" << s.curve_arc_length
     << " segments at arc-length steps, " << s.curve_projected << " projected), " << s.face_edge_nodes
     << " on face edges (" << s.face_edge_parametric << " at (u, v) steps), " << s.face_nodes << " inside faces ("
     << s.face_projected << " triangles projected), " << s.straight << " left straight; " << s.folded_triangles
     << " curved boundary triangles fold (a Jacobian coefficient <= 0), in " << watch.seconds() << " s";
  log.verbose(os.str());
  return out;
}

}  // namespace curvemesh
