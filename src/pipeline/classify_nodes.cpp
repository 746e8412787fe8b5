// The CAD edges and vertices of a mesh made elsewhere, and its nodes moved onto the CAD
// (classify_curves_and_nodes, classify_mesh.h).
#include <algorithm>
#include <array>
#include <limits>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/core/geometry.h"
#include "curvemesh/core/parallel.h"
#include "pipeline/classify_mesh.h"

namespace curvemesh::pipeline_detail {
namespace {

using Eigen::Vector3d;

// One boundary edge (a < b) with the sorted CAD faces of its triangles.
struct MeshEdge {
  int a = 0, b = 0;
  std::vector<int> faces;
};

std::vector<MeshEdge> boundary_edges(const Boundary& bd) {
  std::vector<std::array<int, 3>> rows;  // a, b, face
  for (Eigen::Index f = 0; f < bd.tris.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = bd.tris(f, k), b = bd.tris(f, (k + 1) % 3);
      rows.push_back({std::min(a, b), std::max(a, b), bd.face(f)});
    }
  std::sort(rows.begin(), rows.end());
  std::vector<MeshEdge> edges;
  for (const auto& r : rows) {
    if (edges.empty() || edges.back().a != r[0] || edges.back().b != r[1]) edges.push_back({r[0], r[1], {}});
    if (edges.back().faces.empty() || edges.back().faces.back() != r[2]) edges.back().faces.push_back(r[2]);
  }
  return edges;
}

// Distance of mesh edge (a, b) from CAD edge `curve` in units of its tolerances (<= 1: on it).
double edge_misfit(const CadModel& cad, int curve, const Points& nodes, int a, int b, const std::vector<double>& h) {
  const Vector3d xa = node(nodes, a), xb = node(nodes, b);
  const EdgePoint mid = project_to_edge(cad, curve, 0.5 * (xa + xb));
  double worst = mid.distance / (kCentroidTolerance * (xb - xa).norm());
  if (!(worst <= 1)) return worst;
  for (const auto& [x, v] : {std::pair{xa, a}, std::pair{xb, b}})
    worst = std::max(worst, project_to_edge(cad, curve, x, &mid.t).distance / (kNodeTolerance * h[v]));
  return worst;
}

// Per CAD face: its edges that have a curve (sorted), and its seams.
struct FaceCurves {
  std::vector<std::vector<int>> edges, seams;
};

FaceCurves face_curves_of(const CadModel& cad) {
  FaceCurves fc;
  for (int f = 1; f <= cad.info.faces; ++f) {
    std::vector<int> edges, seams;
    for (int e : face_edges(cad, f)) {
      if (edge_is_degenerate(cad, e)) continue;
      edges.push_back(e);
      if (edge_is_seam(cad, e, f)) seams.push_back(e);
    }
    std::sort(edges.begin(), edges.end());
    fc.edges.push_back(std::move(edges));
    fc.seams.push_back(std::move(seams));
  }
  return fc;
}

// The CAD edges a mesh edge may lie on: those its faces share (between faces), or the seams of its face.
std::vector<int> edge_candidates(const FaceCurves& fc, const std::vector<int>& faces) {
  if (faces.size() == 1) return fc.seams[faces[0] - 1];
  std::vector<int> common = fc.edges[faces[0] - 1];
  for (size_t i = 1; i < faces.size(); ++i) {
    const std::vector<int>& other = fc.edges[faces[i] - 1];
    std::vector<int> both;
    std::set_intersection(common.begin(), common.end(), other.begin(), other.end(), std::back_inserter(both));
    common = std::move(both);
  }
  return common;
}

// The CAD edge of every boundary edge that lies on one (0: none).
std::vector<int> classify_edges(const CadModel& cad, const Points& nodes, const std::vector<MeshEdge>& edges,
                                const std::vector<double>& h, int threads) {
  const FaceCurves face_curves = face_curves_of(cad);
  std::vector<int> curve(edges.size(), 0);
  std::vector<char> failed(edges.size(), 0);
  parallel_for(static_cast<long long>(edges.size()), threads, [&](long long begin, long long end) {
    for (long long i = begin; i < end; ++i) {
      const MeshEdge& e = edges[i];
      double best = 1;
      for (int c : edge_candidates(face_curves, e.faces)) {
        const double misfit = edge_misfit(cad, c, nodes, e.a, e.b, h);
        if (misfit <= best) best = misfit, curve[i] = c;
      }
      failed[i] = e.faces.size() > 1 && curve[i] == 0;
    }
  }, 64);
  const auto bad = std::count(failed.begin(), failed.end(), 1);
  if (bad > 0) {
    const MeshEdge& e = edges[std::find(failed.begin(), failed.end(), 1) - failed.begin()];
    std::ostringstream os;
    os << bad << " boundary edges of the input mesh join triangles on different CAD faces but lie on no CAD edge "
       << "of both; the first at " << point_text(0.5 * (node(nodes, e.a) + node(nodes, e.b))) << " between faces";
    for (int f : e.faces) os << " " << f;
    int nearest = 0;
    double misfit = std::numeric_limits<double>::infinity();
    for (int f : e.faces)
      for (int c : face_curves.edges[f - 1]) {
        const double m = edge_misfit(cad, c, nodes, e.a, e.b, h);
        if (m < misfit) misfit = m, nearest = c;
      }
    if (nearest > 0) os << "; the nearest CAD edge of theirs is " << nearest << " at " << misfit << " x the tolerance";
    reject(os.str());
  }
  return curve;
}

// Per node: the CAD vertex it is on (0: none). Each CAD vertex takes its nearest boundary node.
std::vector<int> match_cad_vertices(const CadModel& cad, const Points& nodes, const std::vector<int>& boundary,
                                    const std::vector<double>& h, int threads) {
  const int nv = cad.info.vertices;
  std::vector<int> nearest(static_cast<size_t>(nv), -1);
  std::vector<double> distance(static_cast<size_t>(nv), std::numeric_limits<double>::infinity());
  parallel_for(nv, threads, [&](long long begin, long long end) {
    for (long long k = begin; k < end; ++k) {
      const Vector3d p = vertex_point(cad, static_cast<int>(k) + 1);
      for (int v : boundary) {
        const double d = (node(nodes, v) - p).norm();
        if (d < distance[k]) distance[k] = d, nearest[k] = v;
      }
    }
  }, 16);
  std::vector<int> on(static_cast<size_t>(nodes.rows()), 0);
  for (int k = 0; k < nv; ++k) {
    const int v = nearest[k];
    if (v < 0 || !(distance[k] <= kNodeTolerance * h[v])) {
      std::ostringstream os;
      os << "CAD vertex " << k + 1 << " at " << point_text(vertex_point(cad, k + 1)) << " has no node of the input mesh";
      if (v >= 0) os << " (the nearest is " << distance[k] << " away, " << distance[k] / h[v] << " x its edge length)";
      reject(os.str());
    }
    if (on[v] != 0)
      reject("CAD vertices " + std::to_string(on[v]) + " and " + std::to_string(k + 1) + " share one node of the input mesh at " +
             point_text(node(nodes, v)) + ": the mesh is too coarse there");
    on[v] = k + 1;
  }
  return on;
}

struct NodeOn {
  int dim = 3, entity = 0;
  Eigen::Vector2d param = Eigen::Vector2d::Zero();
  Vector3d x;
};

// Where boundary node v lies: its CAD vertex, else the CAD edge of its edges, else its one face.
NodeOn place_node(const CadModel& cad, const Vector3d& x, int corner, const std::vector<int>& curves,
                  const std::vector<int>& faces) {
  NodeOn on;
  if (corner > 0) {
    on.dim = 0, on.entity = corner, on.x = vertex_point(cad, corner);
  } else if (!curves.empty()) {
    if (curves.size() > 1)
      reject("a node of the input mesh at " + point_text(x) + " is on CAD edges " + std::to_string(curves[0]) + " and " +
             std::to_string(curves[1]) + " but on no CAD vertex");
    const EdgePoint p = project_to_edge(cad, curves[0], x);
    on.dim = 1, on.entity = curves[0], on.param(0) = p.t, on.x = p.point;
  } else {
    if (faces.size() > 1)
      reject("a node of the input mesh at " + point_text(x) + " is on CAD faces " + std::to_string(faces[0]) + " and " +
             std::to_string(faces[1]) + " but on no CAD edge or vertex");
    const FacePoint p = project_to_face(cad, faces[0], x);
    on.dim = 2, on.entity = faces[0], on.param = p.uv, on.x = p.point;
  }
  return on;
}

void check_positive(const TetMesh& m) {
  long long flat = 0, first = -1;
  for (Eigen::Index t = 0; t < m.tets.rows(); ++t)
    if (!(tet_volume(m.vertices.row(m.tets(t, 0)), m.vertices.row(m.tets(t, 1)), m.vertices.row(m.tets(t, 2)),
                     m.vertices.row(m.tets(t, 3))) > 0) && flat++ == 0)
      first = t;
  if (flat > 0)
    reject("moving the boundary nodes of the input mesh onto the CAD inverts " + std::to_string(flat) +
           " tetrahedra, the first at " + point_text(m.vertices.row(m.tets(first, 0)).transpose()));
}

}  // namespace

void classify_curves_and_nodes(const CadModel& cad, const Points& nodes, const Boundary& b,
                               const std::vector<double>& h, int threads, TetMesh* mesh, InputMeshReport* report) {
  const std::vector<MeshEdge> edges = boundary_edges(b);
  const std::vector<int> curve = classify_edges(cad, nodes, edges, h, threads);
  const Eigen::Index nn = nodes.rows();
  std::vector<std::vector<int>> node_curves(static_cast<size_t>(nn)), node_faces(static_cast<size_t>(nn));
  std::vector<std::array<int, 2>> segments;
  for (size_t i = 0; i < edges.size(); ++i) {
    for (int v : {edges[i].a, edges[i].b}) {
      for (int f : edges[i].faces) node_faces[v].push_back(f);
      if (curve[i] > 0) node_curves[v].push_back(curve[i]);
    }
    if (curve[i] > 0) segments.push_back({edges[i].a, edges[i].b});
  }
  std::vector<int> boundary;
  for (Eigen::Index v = 0; v < nn; ++v) {
    for (auto* list : {&node_curves[v], &node_faces[v]}) {
      std::sort(list->begin(), list->end());
      list->erase(std::unique(list->begin(), list->end()), list->end());
    }
    if (!node_faces[v].empty()) boundary.push_back(static_cast<int>(v));
  }
  const std::vector<int> corner = match_cad_vertices(cad, nodes, boundary, h, threads);
  TetMesh& m = *mesh;
  m.curve_segments.resize(static_cast<Eigen::Index>(segments.size()), 2);
  m.segment_curve.resize(m.curve_segments.rows());
  for (size_t s = 0, i = 0; i < edges.size(); ++i)
    if (curve[i] > 0) {
      m.curve_segments.row(static_cast<Eigen::Index>(s)) << edges[i].a, edges[i].b;
      m.segment_curve(static_cast<Eigen::Index>(s++)) = curve[i];
    }
  m.vertices = nodes;
  VertexClassification& on = m.vertex_on;
  on.dim = Tags::Constant(nn, 3);
  on.entity = Tags::Zero(nn);
  on.param = Params::Zero(nn, 2);
  for (Eigen::Index t = 0; t < m.tets.rows(); ++t)
    for (int k = 0; k < 4; ++k) on.entity(m.tets(t, k)) = m.tet_region(t);
  std::vector<NodeOn> placed(boundary.size());
  parallel_for(static_cast<long long>(boundary.size()), threads, [&](long long begin, long long end) {
    for (long long i = begin; i < end; ++i) {
      const int v = boundary[i];
      placed[i] = place_node(cad, node(nodes, v), corner[v], node_curves[v], node_faces[v]);
    }
  }, 64);
  for (size_t i = 0; i < boundary.size(); ++i) {
    const int v = boundary[i];
    const NodeOn& p = placed[i];
    on.dim(v) = p.dim, on.entity(v) = p.entity, on.param.row(v) = p.param.transpose();
    m.vertices.row(v) = p.x.transpose();
    report->max_snap_rel = std::max(report->max_snap_rel, (p.x - node(nodes, v)).norm() / h[v]);
    (p.dim == 0 ? report->nodes_on_vertices : p.dim == 1 ? report->nodes_on_edges : report->nodes_on_faces)++;
  }
  check_positive(m);
}

}  // namespace curvemesh::pipeline_detail
