#include "curvemesh/quality/fidelity.h"

#include <algorithm>
#include <cmath>

#include "curvemesh/core/error.h"
#include "curvemesh/core/parallel.h"

namespace curvemesh {
namespace {

// A seeded projection closer than this (x diagonal) is taken as is; the unseeded projection
// accepts a point on the entity at the same distance.
constexpr double kOnCadRel = 1e-10;

// Distance of a node to its CAD entity. A projection seeded from the node's own parameters
// returns a point of the (trimmed) entity at distance ~0 within one Newton step; that point's
// distance is the measure, so the parameters are checked, not trusted. When it is farther than
// `on_cad` (stale parameters, or a node off its entity), the unseeded projection, which falls
// back to a global search, measures it as well and the nearer point counts (the unseeded one
// when the seeded distance is NaN, from a NaN parameter).
double nearer(double seeded, double unseeded) { return seeded < unseeded ? seeded : unseeded; }

double node_distance_to_cad(const CadModel& model, int dim, int entity, const Eigen::Vector3d& p,
                            const double* param, double on_cad) {
  switch (dim) {
    case 0: return (vertex_point(model, entity) - p).norm();
    case 1: {
      const double seeded = param ? project_to_edge(model, entity, p, param).distance : HUGE_VAL;
      return seeded <= on_cad ? seeded : nearer(seeded, project_to_edge(model, entity, p).distance);
    }
    case 2: {
      const Eigen::Vector2d uv = param ? Eigen::Vector2d(param[0], param[1]) : Eigen::Vector2d::Zero();
      const double seeded = param ? project_to_face(model, entity, p, &uv).distance : HUGE_VAL;
      return seeded <= on_cad ? seeded : nearer(seeded, project_to_face(model, entity, p).distance);
    }
    default: return 0;
  }
}

}  // namespace

Eigen::Matrix<double, Eigen::Dynamic, 3> triangle_sample_points(int n) {
  Eigen::Matrix<double, Eigen::Dynamic, 3> s((n - 1) * (n - 2) / 2, 3);
  int k = 0;
  for (int i = 1; i < n; ++i)
    for (int j = 1; i + j < n; ++j) s.row(k++) << double(i) / n, double(j) / n, double(n - i - j) / n;
  return s;
}

namespace {

// The gap the CAD itself leaves at the triangle's nodes on CAD edges: the distance from the 3D
// edge to the face's surface through the edge's pcurve on that face, at the node's curve parameter
// (CAD points, not the node: a node held back off its edge opens no gap). An OCCT edge tolerance
// bounds it; boxed_sphere has 5.5e-3 = 3e-3 x diagonal. 0 without such nodes.
double boundary_gap(const CadModel& model, const QuadraticTetMesh& mesh, Eigen::Index f) {
  double gap = 0;
  const int face = mesh.boundary_face(f);
  for (int k = 0; k < 6; ++k) {
    const int node = mesh.boundary_triangles(f, k);
    if (mesh.node_dim(node) != 1) continue;
    try {
      const int edge = mesh.node_entity(node);
      const double t = mesh.node_param(node, 0);
      gap = std::max(gap, (face_point(model, face, edge_uv_on_face(model, edge, face, t)) - edge_point(model, edge, t)).norm());
    } catch (const Error&) {
      // No pcurve of this edge on the face: no gap known there.
    }
  }
  return gap;
}

}  // namespace

FidelityReport geometric_fidelity(const CadModel& model, const QuadraticTetMesh& mesh,
                                  const FidelityOptions& options) {
  const Eigen::Index nn = mesh.nodes.rows(), nf = mesh.boundary_triangles.rows();
  CURVEMESH_VERIFY(options.sample_degree >= 3, Stage::quality, ExitCode::usage,
                   "fidelity: sample_degree=" << options.sample_degree << " must be >= 3");
  CURVEMESH_VERIFY(mesh.node_dim.size() == nn && mesh.node_entity.size() == nn && mesh.boundary_face.size() == nf,
                   Stage::quality, ExitCode::curving, "fidelity: node/face tag arrays do not match the mesh sizes");
  if (nf > 0) {
    CURVEMESH_VERIFY(mesh.boundary_triangles.minCoeff() >= 0 && mesh.boundary_triangles.maxCoeff() < nn,
                     Stage::quality, ExitCode::curving, "fidelity: triangle node index out of range");
  }
  const int counts[3] = {model.info.vertices, model.info.edges, model.info.faces};
  for (Eigen::Index i = 0; i < nn; ++i) {
    const int d = mesh.node_dim(i);
    if (d >= 0 && d <= 2) {
      CURVEMESH_VERIFY(mesh.node_entity(i) >= 1 && mesh.node_entity(i) <= counts[d], Stage::quality,
                       ExitCode::curving, "fidelity: node " << i << " on CAD entity " << mesh.node_entity(i)
                                                           << " of dim " << d << ", out of range");
    }
  }
  for (Eigen::Index f = 0; f < nf; ++f) {
    CURVEMESH_VERIFY(mesh.boundary_face(f) >= 1 && mesh.boundary_face(f) <= model.info.faces, Stage::quality,
                     ExitCode::curving, "fidelity: triangle " << f << " on CAD face " << mesh.boundary_face(f)
                                                              << ", out of range");
  }

  FidelityReport r;
  r.node_distance = Eigen::VectorXd::Zero(nn);
  r.triangle_curved_deviation = Eigen::VectorXd::Zero(nf);
  r.triangle_straight_deviation = Eigen::VectorXd::Zero(nf);

  const bool has_params = mesh.node_param.rows() == nn;
  const double on_cad = kOnCadRel * model.info.bbox_diagonal;
  parallel_for(nn, options.threads, [&](long long begin, long long end) {
    for (long long i = begin; i < end; ++i) {
      const double* param = has_params ? mesh.node_param.row(i).data() : nullptr;
      r.node_distance(i) = node_distance_to_cad(model, mesh.node_dim(i), mesh.node_entity(i),
                                                mesh.nodes.row(i).transpose(), param, on_cad);
    }
  }, 32);  // CAD projections: a few dozen per chunk balance the threads
  // Triangle samples are off the face, so an unseeded projection searches globally: the (u, v) of
  // a node of the triangle inside its face seeds the first sample instead (each later sample the
  // previous one's).
  auto param_of = [&](Eigen::Index i) { return Eigen::Vector2d(mesh.node_param.row(i).transpose()); };

  const auto samples = triangle_sample_points(options.sample_degree);
  const double no_gap = 1e-9 * model.info.bbox_diagonal;  // a CAD gap below this is none
  parallel_for(nf, options.threads, [&](long long begin, long long end) {
    for (long long f = begin; f < end; ++f) {
      const int face = mesh.boundary_face(f);
      Eigen::Matrix<double, 6, 3> x;
      for (int k = 0; k < 6; ++k) x.row(k) = mesh.nodes.row(mesh.boundary_triangles(f, k));
      Eigen::Vector2d guess;
      bool have_guess = false;
      for (int k : {3, 4, 5, 0, 1, 2}) {  // a node inside this face: its (u, v) seeds the first sample
        const int node = mesh.boundary_triangles(f, k);
        if (has_params && !have_guess && mesh.node_dim(node) == 2 && mesh.node_entity(node) == face) {
          guess = param_of(node);
          have_guess = true;
        }
      }
      // A seeded projection farther than the nearest node of the triangle (a point of the face) is
      // a wrong local minimum (measured on periodic_bspline): then the unseeded one.
      auto project = [&](const Eigen::Vector3d& p, const Eigen::Vector2d* seed) {
        const FacePoint fp = project_to_face(model, face, p, seed);
        if (!seed || fp.distance <= (x.rowwise() - p.transpose()).rowwise().norm().minCoeff()) return fp;
        return project_to_face(model, face, p);
      };
      // Where the nearest point of the trimmed face is on its boundary, the untrimmed surface's
      // nearest point counts when it is within the CAD's own gap (boundary_gap) of the trimmed face:
      // the face reaches the triangle's edge nodes only to that tolerance.
      const double gap = has_params ? boundary_gap(model, mesh, f) : 0;
      auto distance = [&](const Eigen::Vector3d& p, const FacePoint& fp) {
        if (gap <= no_gap || fp.distance <= no_gap) return fp.distance;
        const FacePoint q = project_to_surface(model, face, p, fp.uv);
        return q.distance < fp.distance && (q.point - fp.point).norm() <= gap ? q.distance : fp.distance;
      };
      double curved = 0, straight = 0;
      for (Eigen::Index s = 0; s < samples.rows(); ++s) {
        const Eigen::Vector3d l = samples.row(s).transpose();
        const Eigen::Vector3d flat = straight_triangle_point(x, l), bent = p2_triangle_point(x, l);
        const FacePoint pc = project(bent, have_guess ? &guess : nullptr);
        guess = pc.uv;
        have_guess = true;
        const FacePoint ps = project(flat, &guess);
        curved = std::max(curved, distance(bent, pc));
        straight = std::max(straight, distance(flat, ps));
      }
      r.triangle_curved_deviation(f) = curved;
      r.triangle_straight_deviation(f) = straight;
    }
  }, 32);

  std::vector<int> measured;
  for (Eigen::Index i = 0; i < nn; ++i)
    if (mesh.node_dim(i) >= 0 && mesh.node_dim(i) <= 2) measured.push_back(static_cast<int>(i));
  summarize_fidelity(r, measured, model.info.bbox_diagonal);
  return r;
}

Eigen::Vector3d p2_triangle_point(const Eigen::Matrix<double, 6, 3>& x, const Eigen::Vector3d& l) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) p += l(i) * (2 * l(i) - 1) * x.row(i).transpose();
  for (int k = 0; k < 3; ++k) p += 4 * l(kTriEdge[k][0]) * l(kTriEdge[k][1]) * x.row(3 + k).transpose();
  return p;
}

Eigen::Vector3d straight_triangle_point(const Eigen::Matrix<double, 6, 3>& x, const Eigen::Vector3d& l) {
  return (l(0) * x.row(0) + l(1) * x.row(1) + l(2) * x.row(2)).transpose();
}

void summarize_fidelity(FidelityReport& r, const std::vector<int>& measured, double diagonal) {
  const double diag = diagonal > 0 ? diagonal : 1.0;
  const Eigen::Index nf = r.triangle_curved_deviation.size();
  for (const int i : measured) {
    ++r.nodes_checked;
    if (r.node_distance(i) > r.max_node_distance || r.worst_node < 0)
      r.max_node_distance = r.node_distance(i), r.worst_node = i;
  }
  r.triangles_checked = nf;
  double sum_curved = 0, sum_straight = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    if (r.triangle_curved_deviation(f) > r.max_curved_deviation || r.worst_triangle < 0)
      r.max_curved_deviation = r.triangle_curved_deviation(f), r.worst_triangle = static_cast<int>(f);
    r.max_straight_deviation = std::max(r.max_straight_deviation, r.triangle_straight_deviation(f));
    // Triangles whose straight version already lies on the CAD (planar faces) have no ratio.
    if (r.triangle_straight_deviation(f) > 1e-9 * diag)
      r.max_triangle_deviation_ratio =
          std::max(r.max_triangle_deviation_ratio, r.triangle_curved_deviation(f) / r.triangle_straight_deviation(f));
    sum_curved += r.triangle_curved_deviation(f);
    sum_straight += r.triangle_straight_deviation(f);
  }
  r.max_node_distance_rel = r.max_node_distance / diag;
  r.max_curved_deviation_rel = r.max_curved_deviation / diag;
  r.max_straight_deviation_rel = r.max_straight_deviation / diag;
  if (nf > 0) {
    r.mean_curved_deviation_rel = sum_curved / nf / diag;
    r.mean_straight_deviation_rel = sum_straight / nf / diag;
  }
}

}  // namespace curvemesh
