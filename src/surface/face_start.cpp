// Start triangulation of one face: constrained Delaunay in scaled (u,v) with the edge polylines.
// CGAL first: OpenCASCADE defines a Handle() macro that breaks CGAL::Handle.
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <BRepAdaptor_Curve2d.hxx>
#include <BRepTopAdaptor_FClass2d.hxx>
#include <BRep_Tool.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <gp_Pnt2d.hxx>

#include <algorithm>
#include <map>
#include <queue>

#include "curvemesh/core/error.h"
#include "surface/surface_internal.h"

namespace curvemesh::surface_detail {
namespace {

struct VInfo { int id = -1; };
struct FInfo { int component = -1; };
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<VInfo, K>;
using Fb0 = CGAL::Triangulation_face_base_with_info_2<FInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, Fb0>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;

// Each refinement round can double the vertices: a bound on them, not only on the rounds.
constexpr size_t kMaxFaceVertices = 4000000;

[[noreturn]] void fail(int face, const std::string& what) {
  throw Error(Stage::surface, ExitCode::meshing, "face " + std::to_string(face) + ": " + what);
}

// Boundary nodes of the face in uv, merged per CAD vertex; segments between them.
struct Boundary {
  std::vector<std::pair<int, int>> segments;  // local vertex ids, along the curve parameter
  std::vector<int> edge;                      // per segment: CAD edge id
  std::vector<char> material_left;            // per segment: the face lies left of it in (u,v)
};

// The pcurve image S(pcurve(t)) and the 3D curve point C(t) agree only within the edge's
// tolerance, and often differ along the surface (parametrisations that are not "same parameter").
// Then a face would join boundary nodes to interior points through a gap of that size, and
// lengths measured through S never shrink below it. Moves the node's (u,v) to the foot of C(t)
// on the surface when that is a small, local correction.
Eigen::Vector2d consistent_uv(const FaceGeometry& geom, const Eigen::Vector2d& uv, const Eigen::Vector3d& x) {
  // Only real gaps: rounding-level corrections would break the exact collinearity of nodes on
  // straight pcurves (iso-lines), and the constrained triangulation would get zero-area slivers.
  const double extent = std::max((geom.uv_box[1] - geom.uv_box[0]) * geom.scale.x(),
                                 (geom.uv_box[3] - geom.uv_box[2]) * geom.scale.y());
  const double gap = (geom.point(uv) - x).norm();
  if (!(gap > 1e-7 * extent)) return uv;
  const Eigen::Vector2d q = geom.project(x, uv);
  if (!q.allFinite()) return uv;
  const double gap_q = (geom.point(q) - x).norm();
  if (!(gap_q < 0.5 * gap) || (q - uv).cwiseProduct(geom.scale).norm() > 3 * gap) return uv;
  return q;
}

Boundary collect_boundary(const OcctModel& m, int face_id, const FaceGeometry& geom,
                          const std::vector<EdgeMesh>& edges, const GlobalVertices& g,
                          FaceMesh& out) {
  Boundary b;
  std::multimap<int, int> by_global;  // global id -> local ids
  const TopoDS_Face& face = geom.face();
  struct Occurrence { int id; bool forward; std::vector<Eigen::Vector2d> uv; };
  std::vector<Occurrence> occurrences;
  double shortest = std::numeric_limits<double>::max();
  for (TopExp_Explorer ex(face, TopAbs_EDGE); ex.More(); ex.Next()) {
    const TopoDS_Edge e = TopoDS::Edge(ex.Current());
    const int id = m.edges.FindIndex(e);
    if (id <= 0) fail(face_id, "an edge is missing from the model's edge map");
    if (e.Orientation() == TopAbs_INTERNAL || e.Orientation() == TopAbs_EXTERNAL) continue;
    const EdgeMesh& em = edges[id - 1];
    BRepAdaptor_Curve2d pc(e, face);
    std::vector<Eigen::Vector2d> uv(em.t.size());
    for (size_t k = 0; k < em.t.size(); ++k) {
      const gp_Pnt2d q = pc.Value(em.t[k]);
      uv[k] = consistent_uv(geom, {q.X(), q.Y()}, g.x[em.global[k]]);
      if (k > 0 && !em.degenerated) shortest = std::min(shortest, (g.x[em.global[k]] - g.x[em.global[k - 1]]).norm());
    }
    occurrences.push_back({id, e.Orientation() == TopAbs_FORWARD, std::move(uv)});
  }
  const double merge_tol = 0.3 * shortest;
  auto local = [&](int gid, const Eigen::Vector2d& q, double h) {
    const Eigen::Vector2d qs = q.cwiseProduct(geom.scale);
    auto range = by_global.equal_range(gid);
    for (auto it = range.first; it != range.second; ++it)
      if ((out.uv[it->second].cwiseProduct(geom.scale) - qs).norm() < merge_tol) return it->second;
    const int l = out.add(q, g.x[gid], h, gid);
    by_global.insert({gid, l});
    return l;
  };
  for (const auto& [id, forward, uv] : occurrences) {
    const EdgeMesh& em = edges[id - 1];
    int prev = -1;
    for (size_t k = 0; k < uv.size(); ++k) {
      const int l = local(em.global[k], uv[k], em.h[k]);
      if (prev >= 0 && prev != l) b.segments.push_back({prev, l}), b.material_left.push_back(forward), b.edge.push_back(id);
      prev = l;
    }
  }
  return b;
}

double tri_length_excess(const FaceGeometry& geom, const FaceMesh& m, const FaceSize& size,
                         const std::array<int, 3>& t, const bool constrained[3], Eigen::Vector2d& centroid) {
  centroid = (m.uv[t[0]] + m.uv[t[1]] + m.uv[t[2]]) / 3;
  const Eigen::Vector3d xc = geom.point(centroid);
  const double h = size(centroid, xc);
  double worst = 0;
  for (int i = 0; i < 3; ++i)
    if (!constrained[i]) {  // a long boundary segment is the edge discretisation's business
      worst = std::max(worst, surface_edge_length(geom, m, t[i], t[(i + 1) % 3]) / h);
    }
  // The centroid of a sliver lies almost on its long side: inserting it only makes more slivers
  // (a cascade along nearly straight boundary polylines). Leave those to the remesher.
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& a = m.x[t[i]];
    const Eigen::Vector3d ab = m.x[t[(i + 1) % 3]] - a;
    const double s = std::clamp(ab.dot(xc - a) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
    if ((a + s * ab - xc).norm() < 0.2 * h) return 0;
  }
  return worst;
}

// Boundary copies of one global vertex (seam sides, pole segment ends) are glued after meshing.
// That stays manifold only if a vertex touches two copies through a single (pole) triangle whose
// third vertex is free. Adds centroids of the triangles that break this.
void add_star_repairs(const std::vector<std::array<int, 3>>& tris, const FaceMesh& m,
                      std::vector<Eigen::Vector2d>& add) {
  std::vector<std::vector<int>> vt(m.uv.size());
  for (size_t t = 0; t < tris.size(); ++t)
    for (int v : tris[t]) vt[v].push_back(int(t));
  std::vector<char> flagged(tris.size(), 0);
  auto same = [&](int a, int b) { return a != b && m.global[a] >= 0 && m.global[a] == m.global[b]; };
  for (size_t t = 0; t < tris.size(); ++t) {
    const auto& T = tris[t];
    for (int i = 0; i < 3; ++i)
      if (same(T[i], T[(i + 1) % 3]) && m.global[T[(i + 2) % 3]] >= 0) flagged[t] = 1;
  }
  for (size_t v = 0; v < m.uv.size(); ++v) {
    std::vector<std::pair<int, int>> ng;  // (global, local) of locked neighbours
    for (int t : vt[v])
      for (int w : tris[t])
        if (w != int(v) && m.global[w] >= 0) ng.push_back({m.global[w], w});
    std::sort(ng.begin(), ng.end());
    ng.erase(std::unique(ng.begin(), ng.end()), ng.end());
    for (size_t i = 1; i < ng.size(); ++i) {
      if (ng[i].first != ng[i - 1].first) continue;
      const int p = ng[i].second, q = ng[i - 1].second;
      bool shared = false;
      for (int t : vt[v]) {
        const auto& T = tris[t];
        shared |= std::count(T.begin(), T.end(), p) && std::count(T.begin(), T.end(), q);
      }
      if (shared) continue;
      for (int t : vt[v]) {
        const auto& T = tris[t];
        if (std::count(T.begin(), T.end(), p) || std::count(T.begin(), T.end(), q)) flagged[t] = 1;
      }
    }
  }
  for (size_t t = 0; t < tris.size(); ++t)
    if (flagged[t]) add.push_back((m.uv[tris[t][0]] + m.uv[tris[t][1]] + m.uv[tris[t][2]]) / 3);
}

// Every boundary segment must border exactly one face triangle (two when the face holds the
// same CAD edge twice on the same nodes, e.g. an edge inside the face).
void check_boundary_used(int face_id, const Boundary& b, const FaceMesh& m) {
  std::map<std::pair<int, int>, int> count;
  for (const auto& T : m.tris)
    for (int i = 0; i < 3; ++i) ++count[std::minmax(T[i], T[(i + 1) % 3])];
  std::map<std::pair<int, int>, int> want;
  for (const auto& [a, c] : b.segments) ++want[std::minmax(a, c)];
  for (const auto& [s, n] : want) {
    const auto it = count.find(s);
    const int have = it == count.end() ? 0 : it->second;
    if (have != n && !(n == 1 && have == 1))
      fail(face_id, "boundary segment (" + std::to_string(m.global[s.first]) + "," + std::to_string(m.global[s.second]) +
                        ") borders " + std::to_string(have) + " triangle(s) of the face, expected " + std::to_string(n));
  }
}

// The edges of the segments that cross another segment in scaled (u,v) (quadratic: rare path).
CrossingEdges crossing_edges(int face_id, const Boundary& b, const FaceMesh& m, const FaceGeometry& geom) {
  auto P = [&](int v) { return K::Point_2(m.uv[v].x() * geom.scale.x(), m.uv[v].y() * geom.scale.y()); };
  CrossingEdges c;
  c.face = face_id;
  const size_t n = b.segments.size();
  std::vector<K::Segment_2> seg(n);
  std::vector<CGAL::Bbox_2> box(n);
  for (size_t i = 0; i < n; ++i) seg[i] = {P(b.segments[i].first), P(b.segments[i].second)}, box[i] = seg[i].bbox();
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      if (!CGAL::do_overlap(box[i], box[j])) continue;
      const auto [a, bb] = b.segments[i];
      const auto [cc, d] = b.segments[j];
      if (a == cc || a == d || bb == cc || bb == d) continue;  // neighbours share an end
      if (CGAL::do_intersect(seg[i], seg[j])) c.edges.push_back(b.edge[i]), c.edges.push_back(b.edge[j]);
    }
  std::sort(c.edges.begin(), c.edges.end());
  c.edges.erase(std::unique(c.edges.begin(), c.edges.end()), c.edges.end());
  return c;
}

}  // namespace

FaceMesh face_start_mesh(const OcctModel& m, int face_id, const FaceGeometry& geom,
                         const std::vector<EdgeMesh>& edges, const GlobalVertices& g, FaceSize& size) {
  FaceMesh out;
  const Boundary b = collect_boundary(m, face_id, geom, edges, g, out);
  if (b.segments.size() < 2) fail(face_id, "fewer than two boundary segments");
  for (size_t i = 0; i < out.uv.size(); ++i) size.add_source(out.x[i], out.h[i]);
  size.finalize();

  CDT cdt;
  std::vector<CDT::Vertex_handle> vh(out.uv.size());
  auto P = [&](const Eigen::Vector2d& q) { return K::Point_2(q.x() * geom.scale.x(), q.y() * geom.scale.y()); };
  for (size_t i = 0; i < out.uv.size(); ++i) {
    vh[i] = cdt.insert(P(out.uv[i]));
    if (vh[i]->info().id != -1) fail(face_id, "two boundary nodes coincide in the (u,v) domain");
    vh[i]->info().id = int(i);
  }
  for (const auto& [a, c] : b.segments) cdt.insert_constraint(vh[a], vh[c]);
  if (cdt.number_of_vertices() != out.uv.size())
    throw crossing_edges(face_id, b, out, geom);

  BRepTopAdaptor_FClass2d classifier(geom.face(), 1e-9 * (geom.uv_box[1] - geom.uv_box[0] + geom.uv_box[3] - geom.uv_box[2]));
  const int n_boundary = int(out.uv.size());
  // Side votes: a triangle holding directed edge (a,b) lies left of it; +1 when that is the
  // face's side of a boundary segment, -1 when it is the outside.
  std::map<std::pair<int, int>, int> side_vote;
  for (size_t k = 0; k < b.segments.size(); ++k) {
    const auto [a, c] = b.segments[k];
    side_vote[{a, c}] += b.material_left[k] ? 1 : -1;
    side_vote[{c, a}] += b.material_left[k] ? -1 : 1;
  }
  std::vector<char> inside;
  auto mark = [&]() {  // components of faces separated by constraints; in/out per component
    for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info().component = -1;
    inside.clear();
    int comp = 0;
    for (auto seed = cdt.finite_faces_begin(); seed != cdt.finite_faces_end(); ++seed) {
      if (seed->info().component != -1) continue;
      bool infinite = false, interior_vertex = false;
      long votes = 0;
      double best_area = -1;
      Eigen::Vector2d best_c(0, 0);
      std::queue<CDT::Face_handle> q;
      seed->info().component = comp;
      q.push(seed);
      while (!q.empty()) {
        CDT::Face_handle f = q.front();
        q.pop();
        const Eigen::Vector2d a = out.uv[f->vertex(0)->info().id], bb = out.uv[f->vertex(1)->info().id],
                              c = out.uv[f->vertex(2)->info().id];
        for (int i = 0; i < 3; ++i) interior_vertex |= f->vertex(i)->info().id >= n_boundary;
        const double area = std::abs(((bb - a).cwiseProduct(geom.scale)).x() * ((c - a).cwiseProduct(geom.scale)).y() -
                                     ((bb - a).cwiseProduct(geom.scale)).y() * ((c - a).cwiseProduct(geom.scale)).x());
        if (area > best_area) best_area = area, best_c = (a + bb + c) / 3;
        for (int i = 0; i < 3; ++i) {
          if (f->is_constrained(i)) {
            auto it = side_vote.find({f->vertex((i + 1) % 3)->info().id, f->vertex((i + 2) % 3)->info().id});
            if (it != side_vote.end()) votes += it->second;
            continue;
          }
          CDT::Face_handle n = f->neighbor(i);
          if (cdt.is_infinite(n)) { infinite = true; continue; }
          if (n->info().component == -1) n->info().component = comp, q.push(n);
        }
      }
      // The orientation of the boundary decides; the classifier only when it cannot (a
      // discretised loop can cut the true boundary, so centroids may lie outside the CAD face).
      bool in = false;
      if (votes != 0) in = votes > 0;
      else if (interior_vertex) in = true;
      else if (!infinite) in = classifier.Perform(gp_Pnt2d(best_c.x(), best_c.y())) == TopAbs_IN;
      inside.push_back(in);
      ++comp;
    }
  };

  auto cdt_triangles = [&]() {
    std::vector<std::array<int, 3>> tris;
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
      if (inside[f->info().component])
        tris.push_back({f->vertex(0)->info().id, f->vertex(1)->info().id, f->vertex(2)->info().id});
    return tris;
  };

  // Refine: add centroids of in-domain triangles whose edges are much longer than the size.
  for (int round = 0; round < 40; ++round) {
    check_deadline(size.params().deadline, Stage::surface, "face " + std::to_string(face_id));
    if (out.uv.size() > kMaxFaceVertices)
      fail(face_id, "more than " + std::to_string(kMaxFaceVertices) + " vertices in its parametric refinement (" +
                        "the face is far larger than the size, or its parametrisation degenerate)");
    mark();
    std::vector<Eigen::Vector2d> add;
    for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
      if (!inside[f->info().component]) continue;
      const std::array<int, 3> t = {f->vertex(0)->info().id, f->vertex(1)->info().id, f->vertex(2)->info().id};
      Eigen::Vector2d c;
      // Edge i of CGAL's face is opposite vertex i; ours joins t[i], t[i+1] (opposite t[i+2]).
      const bool constrained[3] = {f->is_constrained(2), f->is_constrained(0), f->is_constrained(1)};
      if (tri_length_excess(geom, out, size, t, constrained, c) > 1.5) add.push_back(c);
    }
    add_star_repairs(cdt_triangles(), out, add);
    if (add.empty()) break;
    for (const Eigen::Vector2d& q : add) {
      CDT::Locate_type lt;
      int li;
      CDT::Face_handle fh = cdt.locate(P(q), lt, li);
      if (lt != CDT::FACE) continue;  // on a vertex or an edge (possibly a constraint): skip
      // A centroid of a sliver may round into a neighbouring region outside the face: an
      // interior vertex there would mark that whole region inside.
      const int comp = fh->info().component;
      if (comp >= 0 && !inside[comp]) continue;
      CDT::Vertex_handle v = cdt.insert(P(q), fh);
      if (v->info().id != -1) continue;
      const Eigen::Vector3d x = geom.point(q);
      v->info().id = out.add(q, x, size(q, x), -1);
    }
    if (cdt.number_of_vertices() != out.uv.size()) fail(face_id, "a constraint was split during refinement");
  }
  mark();
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    if (inside[f->info().component])
      out.tris.push_back({f->vertex(0)->info().id, f->vertex(1)->info().id, f->vertex(2)->info().id});
  if (out.tris.empty()) fail(face_id, "no triangle inside the face's boundary");
  check_boundary_used(face_id, b, out);
  return out;
}

bool straight_edge(const FaceGeometry& geom, const FaceMesh& m, int a, int b) {
  // Edges to a singular boundary point (pole, apex) are spirals in (u,v) but fine in 3D.
  for (int v : {a, b})
    if (m.global[v] >= 0) {
      Eigen::Vector3d p, su, sv;
      geom.d1(m.uv[v], p, su, sv);
      if (su.norm() < 1e-6 * geom.scale.x() || sv.norm() < 1e-6 * geom.scale.y()) return true;
    }
  const double chord = (m.x[a] - m.x[b]).norm();
  return surface_edge_length(geom, m, a, b) <= 1.08 * chord + 1e-300;
}

double surface_edge_length(const FaceGeometry& geom, const FaceMesh& m, int a, int b) {
  const Eigen::Vector3d xm = geom.point(0.5 * (m.uv[a] + m.uv[b]));
  return (m.x[a] - xm).norm() + (xm - m.x[b]).norm();
}

}  // namespace curvemesh::surface_detail
