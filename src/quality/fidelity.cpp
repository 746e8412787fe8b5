#include "curvemesh/quality/fidelity.h"

#include <algorithm>
#include <functional>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "curvemesh/bezier/order_p.h"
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
                            const double* param, double on_cad, std::unique_ptr<FaceProjector>& projector) {
  switch (dim) {
    case 0: return (vertex_point(model, entity) - p).norm();
    case 1: {
      const double seeded = param ? project_to_edge(model, entity, p, param).distance : HUGE_VAL;
      return seeded <= on_cad ? seeded : nearer(seeded, project_to_edge(model, entity, p).distance);
    }
    case 2: {
      if (!projector || projector->face() != entity) projector = std::make_unique<FaceProjector>(model, entity);
      const double seeded = param ? projector->project_to_face(p, Eigen::Vector2d(param[0], param[1])).distance : HUGE_VAL;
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
// The boundary of a curved mesh of any order, as geometric_fidelity measures it.
struct BoundaryView {
  const Points& nodes;
  NodeIndices boundary_triangles;  // #F by the triangle's node count, corners first
  const Tags& boundary_face;
  const Tags& node_dim;
  const Tags& node_entity;
  const Params& node_param;
  TriangleShapeFunctions weights;  // Lagrange shape functions at λ
};

double boundary_gap(const CadModel& model, const BoundaryView& mesh, Eigen::Index f) {
  double gap = 0;
  const int face = mesh.boundary_face(f);
  for (Eigen::Index k = 0; k < mesh.boundary_triangles.cols(); ++k) {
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


// The P2 shape functions at barycentric `l` (corners 0-2, then the mid-nodes of kTriEdge).
Eigen::Matrix<double, 6, 1> p2_weights(const Eigen::Vector3d& l) {
  Eigen::Matrix<double, 6, 1> w;
  for (int i = 0; i < 3; ++i) w(i) = l(i) * (2 * l(i) - 1);
  for (int k = 0; k < 3; ++k) w(3 + k) = 4 * l(kTriEdge[k][0]) * l(kTriEdge[k][1]);
  return w;
}

// The (u, v) of triangle f's nodes on its face, as one patch (periodic parameters unwrapped next
// to the first node inside the face): a node's own parameters when it is inside the face, else
// its foot on the surface searched from that first node's (a node on a CAD edge or vertex).
// Without any node inside the face, the unseeded projection of a mid-node gives the reference.
using TrianglePoints = Eigen::Matrix<double, Eigen::Dynamic, 3>;

Eigen::Matrix<double, Eigen::Dynamic, 2> node_uvs(const CadModel& model, const FaceProjector& proj,
                                                  const BoundaryView& mesh, Eigen::Index f, const TrianglePoints& x,
                                                  bool has_params) {
  const int face = mesh.boundary_face(f);
  const int n = static_cast<int>(x.rows());
  std::vector<char> inside(n, 0);
  int ref = -1;
  for (int i = 0; i < n; ++i) {
    const int k = (i + 3) % n;  // the nodes after the corners first, then the corners
    const int node = mesh.boundary_triangles(f, k);
    inside[k] = has_params && mesh.node_dim(node) == 2 && mesh.node_entity(node) == face;
    if (inside[k] && ref < 0) ref = k;
  }
  auto param = [&](int k) { return Eigen::Vector2d(mesh.node_param.row(mesh.boundary_triangles(f, k)).transpose()); };
  const Eigen::Vector2d r = ref >= 0 ? param(ref) : project_to_face(model, face, x.row(3).transpose()).uv;
  Eigen::Matrix<double, Eigen::Dynamic, 2> uv(n, 2);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d q = inside[k] ? param(k) : proj.project_to_surface(x.row(k).transpose(), r).uv;
    uv.row(k) = proj.unwrap_near(q, r).transpose();
  }
  return uv;
}


// The largest distance to its CAD face of the samples inside curved triangle f (and, with
// `with_straight`, inside the straight one through its corners); `proj` is of f's face.
TriangleDeviation triangle_deviation(const CadModel& model, const FaceProjector& proj, const BoundaryView& mesh,
                                     Eigen::Index f, const Eigen::Matrix<double, Eigen::Dynamic, 3>& samples,
                                     bool has_params, bool with_straight) {
  const double no_gap = 1e-9 * model.info.bbox_diagonal;  // a CAD gap below this is none
  const int face = mesh.boundary_face(f);
  TrianglePoints x(mesh.boundary_triangles.cols(), 3);
  for (Eigen::Index k = 0; k < x.rows(); ++k) x.row(k) = mesh.nodes.row(mesh.boundary_triangles(f, k));
  const Eigen::Matrix<double, Eigen::Dynamic, 2> uv = node_uvs(model, proj, mesh, f, x, has_params);
  // A seeded projection farther than the nearest node of the triangle (a point of the face) is
  // a wrong local minimum (measured on periodic_bspline): then the unseeded one.
  auto project = [&](const Eigen::Vector3d& p, const Eigen::Vector2d& seed) {
    const FacePoint fp = proj.project_to_face(p, seed);
    if (fp.distance <= (x.rowwise() - p.transpose()).rowwise().norm().minCoeff()) return fp;
    return project_to_face(model, face, p);
  };
  // Where the nearest point of the trimmed face is on its boundary, the untrimmed surface's
  // nearest point counts when it is within the CAD's own gap (boundary_gap) of the trimmed face:
  // the face reaches the triangle's edge nodes only to that tolerance.
  const double gap = has_params ? boundary_gap(model, mesh, f) : 0;
  auto distance = [&](const Eigen::Vector3d& p, const FacePoint& fp) {
    if (gap <= no_gap || fp.distance <= no_gap) return fp.distance;
    const FacePoint q = proj.project_to_surface(p, fp.uv);
    return q.distance < fp.distance && (q.point - fp.point).norm() <= gap ? q.distance : fp.distance;
  };
  double curved = 0, straight = 0;
  for (Eigen::Index s = 0; s < samples.rows(); ++s) {
    const Eigen::Vector3d l = samples.row(s).transpose();
    const Eigen::VectorXd w = mesh.weights(l);
    const Eigen::Vector3d flat = (l(0) * x.row(0) + l(1) * x.row(1) + l(2) * x.row(2)).transpose();
    Eigen::Vector3d bent = Eigen::Vector3d::Zero();  // summed in node order, as p2_triangle_point
    for (Eigen::Index k = 0; k < x.rows(); ++k) bent += w(k) * x.row(k).transpose();
    // The curved face is the map of the nodes' (u, v) by the same shape functions: its point's
    // foot is within the surface's interpolation error of that (u, v).
    const FacePoint pc = project(bent, uv.transpose() * w);
    curved = std::max(curved, distance(bent, pc));
    if (with_straight) straight = std::max(straight, distance(flat, project(flat, pc.uv)));
  }
  return {curved, straight};
}

FidelityReport fidelity_of(const CadModel& model, const BoundaryView& mesh, const FidelityOptions& options) {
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
  // Nodes face by face (then by index), so that a chunk reuses one face's evaluator.
  std::vector<int> measured;
  for (Eigen::Index i = 0; i < nn; ++i)
    if (mesh.node_dim(i) >= 0 && mesh.node_dim(i) <= 2) measured.push_back(static_cast<int>(i));
  std::vector<int> by_entity = measured;
  std::stable_sort(by_entity.begin(), by_entity.end(), [&](int a, int b) {
    return std::make_pair(mesh.node_dim(a), mesh.node_entity(a)) < std::make_pair(mesh.node_dim(b), mesh.node_entity(b));
  });
  parallel_for(static_cast<long long>(by_entity.size()), options.threads, [&](long long begin, long long end) {
    std::unique_ptr<FaceProjector> projector;
    for (long long k = begin; k < end; ++k) {
      const int i = by_entity[k];
      const double* param = has_params ? mesh.node_param.row(i).data() : nullptr;
      r.node_distance(i) = node_distance_to_cad(model, mesh.node_dim(i), mesh.node_entity(i),
                                                mesh.nodes.row(i).transpose(), param, on_cad, projector);
    }
  }, 64);  // CAD projections: a few dozen per chunk balance the threads
  const auto samples = triangle_sample_points(options.sample_degree);
  parallel_for(nf, options.threads, [&](long long begin, long long end) {
    std::unique_ptr<FaceProjector> projector;  // of the chunk's current face (triangles come face by face)
    for (long long f = begin; f < end; ++f) {
      const int face = mesh.boundary_face(f);
      if (!projector || projector->face() != face) projector = std::make_unique<FaceProjector>(model, face);
      const TriangleDeviation d = triangle_deviation(model, *projector, mesh, f, samples, has_params, true);
      r.triangle_curved_deviation(f) = d.curved;
      r.triangle_straight_deviation(f) = d.straight;
    }
  }, 32);

  summarize_fidelity(r, measured, model.info.bbox_diagonal);
  return r;
}

}  // namespace

TriangleShapeFunctions triangle_shape_functions(int order) {
  if (order == 2) return [](const Eigen::Vector3d& l) { return Eigen::VectorXd(p2_weights(l)); };
  const SimplexConversion c = make_tri_conversion(order);
  // x(λ) = Σ B_α(λ) P_α with P = V⁻¹ X: the Lagrange weights are V⁻ᵀ b(λ).
  const Eigen::MatrixXd to_bezier_t = c.to_bezier.transpose();
  return [c, to_bezier_t](const Eigen::Vector3d& l) {
    Eigen::VectorXd b(static_cast<Eigen::Index>(c.nodes.size()));
    const Eigen::Vector4d lambda(l(0), l(1), l(2), 0.0);
    for (size_t i = 0; i < c.nodes.size(); ++i) b(static_cast<Eigen::Index>(i)) = bernstein(c.nodes[i], lambda);
    return Eigen::VectorXd(to_bezier_t * b);
  };
}

FidelityReport geometric_fidelity(const CadModel& model, const QuadraticTetMesh& mesh,
                                  const FidelityOptions& options) {
  const BoundaryView view{mesh.nodes,       mesh.boundary_triangles, mesh.boundary_face, mesh.node_dim,
                          mesh.node_entity, mesh.node_param,         triangle_shape_functions(2)};
  return fidelity_of(model, view, options);
}

FidelityReport geometric_fidelity(const CadModel& model, const HighOrderTetMesh& mesh,
                                  const FidelityOptions& options) {
  const BoundaryView view{mesh.nodes,       mesh.boundary_triangles, mesh.boundary_face, mesh.node_dim,
                          mesh.node_entity, mesh.node_param,         triangle_shape_functions(mesh.order)};
  return fidelity_of(model, view, options);
}

TriangleDeviation boundary_triangle_deviation(const CadModel& model, const FaceProjector& projector,
                                              const BoundaryTriangle& triangle, const TriangleShapeFunctions& weights,
                                              const Eigen::Matrix<double, Eigen::Dynamic, 3>& samples,
                                              bool with_straight) {
  const Eigen::Index n = triangle.nodes.rows();
  NodeIndices rows(1, n);
  for (Eigen::Index k = 0; k < n; ++k) rows(0, k) = static_cast<int>(k);
  const Tags face = Tags::Constant(1, triangle.face);
  const BoundaryView view{triangle.nodes,       rows, face, triangle.node_dim, triangle.node_entity,
                          triangle.node_param, weights};
  return triangle_deviation(model, projector, view, 0, samples, triangle.node_param.rows() == n, with_straight);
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
