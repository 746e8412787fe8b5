// Discretisation of every CAD edge once, shared by the faces that bound it.
#include <BRepAdaptor_Curve.hxx>
#include <BRepAdaptor_Curve2d.hxx>
#include <BRep_Tool.hxx>
#include <GCPnts_AbscissaPoint.hxx>
#include <Standard_Failure.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedDataMapOfShapeListOfShape.hxx>
#include <TopTools_ListOfShape.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Vertex.hxx>
#include <gp_Pnt.hxx>
#include <gp_Vec.hxx>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "curvemesh/core/error.h"
#include "surface/surface_internal.h"

namespace curvemesh::surface_detail {
namespace {

struct EdgeTopo {
  int v0 = 0, v1 = 0;  // CAD vertex ids at first / last parameter
  double first = 0, last = 0, length = 0;
  bool degenerated = false;
};

EdgeTopo edge_topology(const OcctModel& m, int id) {
  const TopoDS_Edge e = TopoDS::Edge(m.edges(id).Oriented(TopAbs_FORWARD));
  EdgeTopo t;
  TopoDS_Vertex a, b;
  TopExp::Vertices(e, a, b);
  t.v0 = a.IsNull() ? 0 : m.vertices.FindIndex(a);
  t.v1 = b.IsNull() ? 0 : m.vertices.FindIndex(b);
  BRep_Tool::Range(e, t.first, t.last);
  t.degenerated = BRep_Tool::Degenerated(e) || !BRep_Tool::IsGeometric(e);
  if (!t.degenerated) {
    BRepAdaptor_Curve c(e);
    t.length = GCPnts_AbscissaPoint::Length(c, t.first, t.last);
  }
  return t;
}

// Size along the edge: curve and face curvature, vertex grading.
struct EdgeSizer {
  const SizeParams& p;
  BRepAdaptor_Curve curve;
  std::vector<std::unique_ptr<FaceGeometry>> faces;
  std::vector<BRepAdaptor_Curve2d> pcurves;
  Eigen::Vector3d x0, x1;
  double h0, h1;
  const std::vector<std::pair<double, double>>* cap = nullptr;  // (t, h) samples, sorted by t
  double factor = 1;                                            // scales the size of this edge

  double cap_at(double t) const {
    if (!cap || cap->empty()) return std::numeric_limits<double>::infinity();
    const auto& c = *cap;
    auto it = std::lower_bound(c.begin(), c.end(), std::make_pair(t, -1.0));
    if (it == c.begin()) return c.front().second;
    if (it == c.end()) return c.back().second;
    const auto& [ta, ha] = *(it - 1);
    const auto& [tb, hb] = *it;
    return tb > ta ? ha + (hb - ha) * (t - ta) / (tb - ta) : std::min(ha, hb);
  }

  double operator()(double t, Eigen::Vector3d& x, double& speed) const {
    gp_Pnt P;
    gp_Vec d1, d2;
    curve.D2(t, P, d1, d2);
    x = to_eigen(P);
    speed = d1.Magnitude();
    double h = p.size;
    if (speed > 0) h = std::min(h, curvature_size(to_eigen(d1).cross(to_eigen(d2)).norm() / std::pow(speed, 3), p));
    for (size_t i = 0; i < faces.size(); ++i) {
      const gp_Pnt2d q = pcurves[i].Value(t);
      h = std::min(h, curvature_size(faces[i]->max_curvature({q.X(), q.Y()}), p));
    }
    h = std::min({h * factor, cap_at(t), p.point_size(x)});
    h = std::min(h, h0 + p.gradation * (x - x0).norm());
    h = std::min(h, h1 + p.gradation * (x - x1).norm());
    return h;
  }
};

// Parameters of n+1 nodes equidistributing the integral of speed/h over [first, last].
std::vector<double> equidistribute(const EdgeSizer& s, double first, double last, int samples,
                                   int n_min, std::vector<double>& node_h) {
  std::vector<double> t(samples + 1), rho(samples + 1), h(samples + 1), cum(samples + 1, 0.0);
  for (int i = 0; i <= samples; ++i) {
    t[i] = first + (last - first) * i / samples;
    Eigen::Vector3d x;
    double speed;
    h[i] = s(t[i], x, speed);
    rho[i] = speed / h[i];
  }
  for (int i = 1; i <= samples; ++i) cum[i] = cum[i - 1] + 0.5 * (rho[i] + rho[i - 1]) * (t[i] - t[i - 1]);
  const int n = std::max(n_min, int(std::lround(cum.back())));
  std::vector<double> nodes(n + 1);
  node_h.assign(n + 1, 0.0);
  nodes[0] = first;
  nodes[n] = last;
  node_h[0] = h[0];
  node_h[n] = h[samples];
  int i = 0;
  for (int k = 1; k < n; ++k) {
    const double target = cum.back() * k / n;
    while (i < samples - 1 && cum[i + 1] < target) ++i;
    const double w = cum[i + 1] > cum[i] ? (target - cum[i]) / (cum[i + 1] - cum[i]) : 0.5;
    nodes[k] = t[i] + w * (t[i + 1] - t[i]);
    node_h[k] = h[i] + w * (h[i + 1] - h[i]);
  }
  return nodes;
}

}  // namespace

std::vector<EdgeMesh> discretise_edges(const OcctModel& m, const SizeParams& p, GlobalVertices& g,
                                       const EdgeCaps* caps, const std::vector<double>* factors) {
  const int ne = m.edges.Extent(), nv = m.vertices.Extent();
  std::vector<EdgeTopo> topo(ne + 1);
  for (int e = 1; e <= ne; ++e) topo[e] = edge_topology(m, e);

  // Vertex sizes: a short edge at a vertex makes its neighbours grade from its length.
  std::vector<double> vertex_h(nv + 1, p.size);
  std::map<std::pair<int, int>, int> pair_count;
  for (int e = 1; e <= ne; ++e) {
    const EdgeTopo& t = topo[e];
    if (t.degenerated) continue;
    for (int v : {t.v0, t.v1})
      if (v > 0) vertex_h[v] = std::min(vertex_h[v], std::max(t.length, 1e-12 * p.size));
    ++pair_count[{std::min(t.v0, t.v1), std::max(t.v0, t.v1)}];
  }
  for (int v = 1; v <= nv; ++v) {
    const gp_Pnt P = BRep_Tool::Pnt(TopoDS::Vertex(m.vertices(v)));
    g.add(to_eigen(P), 0, v, Eigen::Vector2d::Zero());
  }

  TopTools_IndexedDataMapOfShapeListOfShape edge_faces;
  TopExp::MapShapesAndUniqueAncestors(m.shape, TopAbs_EDGE, TopAbs_FACE, edge_faces);

  std::vector<EdgeMesh> out(ne);
  for (int e = 1; e <= ne; ++e) {
    const EdgeTopo& t = topo[e];
    EdgeMesh& em = out[e - 1];
    em.degenerated = t.degenerated;
    if (t.degenerated) {
      em.t = {t.first, t.last};
      em.global = {t.v0 - 1, t.v1 - 1};
      em.h = {vertex_h[t.v0], vertex_h[t.v1]};
      continue;
    }
    CURVEMESH_VERIFY(t.v0 > 0 && t.v1 > 0, Stage::surface, ExitCode::meshing,
                     "edge " << e << " has no end vertices");
    const TopoDS_Edge edge = TopoDS::Edge(m.edges(e).Oriented(TopAbs_FORWARD));
    try {
      OCC_CATCH_SIGNALS  // a fault of OCCT on this thread: the catch below (src/cad/faults.h)
      EdgeSizer s{p, BRepAdaptor_Curve(edge), {}, {}, g.x[t.v0 - 1], g.x[t.v1 - 1],
                  vertex_h[t.v0], vertex_h[t.v1], caps ? &(*caps)[e - 1] : nullptr,
                  factors ? (*factors)[e - 1] : 1.0};
      const int fi = edge_faces.FindIndex(edge);
      if (fi > 0 && p.segments_per_circle > 0) {
        for (TopTools_ListOfShape::Iterator it(edge_faces(fi)); it.More(); it.Next()) {
          const TopoDS_Face f = TopoDS::Face(it.Value());
          auto geom = std::make_unique<FaceGeometry>(f);
          if (geom->planar) continue;
          s.pcurves.emplace_back(edge, f);
          s.faces.push_back(std::move(geom));
        }
      }
      int n_min = 1;
      if (t.v0 == t.v1) n_min = 3;  // closed edge: a segment needs two distinct vertices
      else if (pair_count[{std::min(t.v0, t.v1), std::max(t.v0, t.v1)}] > 1) n_min = 2;
      std::vector<double> node_h;
      em.t = equidistribute(s, t.first, t.last, 128, n_min, node_h);
      if (em.t.size() > 33) em.t = equidistribute(s, t.first, t.last, 4 * int(em.t.size()), n_min, node_h);
      const int n = int(em.t.size()) - 1;
      em.global.resize(n + 1);
      em.h.resize(n + 1);
      em.global[0] = t.v0 - 1;
      em.global[n] = t.v1 - 1;
      std::vector<Eigen::Vector3d> x(n + 1);
      x[0] = g.x[t.v0 - 1];
      x[n] = g.x[t.v1 - 1];
      for (int k = 1; k < n; ++k) {
        x[k] = to_eigen(s.curve.Value(em.t[k]));
        em.global[k] = g.add(x[k], 1, e, Eigen::Vector2d(em.t[k], 0));
      }
      // Node size: the mean length of its segments (what the faces must grade from).
      for (int k = 0; k <= n; ++k) {
        double sum = 0;
        int cnt = 0;
        if (k > 0) sum += (x[k] - x[k - 1]).norm(), ++cnt;
        if (k < n) sum += (x[k + 1] - x[k]).norm(), ++cnt;
        em.h[k] = std::min(node_h[k], sum / cnt);
      }
    } catch (const Standard_Failure& f) {
      throw Error(Stage::surface, ExitCode::meshing,
                  "edge " + std::to_string(e) + ": OpenCASCADE failure while discretising: " +
                      f.GetMessageString());
    }
  }
  return out;
}

}  // namespace curvemesh::surface_detail
