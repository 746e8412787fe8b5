// Boundary layers of 2D domains, see curvemesh/volume/boundary_layer_2d.h.
// CGAL first: OpenCASCADE defines a Handle() macro that breaks CGAL::Handle.
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include "curvemesh/volume/boundary_layer_2d.h"

#include <algorithm>
#include <cmath>
#include <list>
#include <map>
#include <set>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/volume/volume.h"

namespace curvemesh {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

constexpr double kFanAngle = 40 * M_PI / 180;  // a sharper turn away from the domain gets a fan
constexpr double kFanStep = 20 * M_PI / 180;   // largest angle between a fan's columns

struct VInfo { int id = -1; };
struct FInfo { int level = -1; };  // nesting level: constrained edges crossed from the outside
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<VInfo, K>;
using Fb = CGAL::Constrained_triangulation_face_base_2<K, CGAL::Triangulation_face_base_with_info_2<FInfo, K>>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, CGAL::Triangulation_data_structure_2<Vb, Fb>,
                                                       CGAL::Exact_predicates_tag>;

double cross2(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
Vector2d left_of(const Vector2d& t) { return {-t.y(), t.x()}; }
Vector2d rotated(const Vector2d& v, double a) {
  return {std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y()};
}
double area(const std::vector<Vector2d>& p, int a, int b, int c) { return 0.5 * cross2(p[b] - p[a], p[c] - p[a]); }

// In-plane coordinates, e1 x e2 = n.
struct Frame {
  Vector3d e1, e2;
  explicit Frame(const Vector3d& normal) {
    const Vector3d n = normal.normalized();
    const Vector3d a = std::abs(n.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
    e1 = (a - a.dot(n) * n).normalized();
    e2 = n.cross(e1);
  }
  Vector2d at(const Vector3d& x) const { return {x.dot(e1), x.dot(e2)}; }
};

// The layered edges' segments, each with the domain on its left.
struct Wall {
  std::vector<std::pair<int, int>> segments;
  std::vector<int> curve;
};

Wall wall_segments(const SurfaceMesh& s, const std::vector<Vector2d>& p, const std::set<int>& edges) {
  std::map<std::pair<int, int>, std::vector<int>> third;  // sorted mesh edge -> opposite vertices
  for (Eigen::Index f = 0; f < s.triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = s.triangles(f, k), b = s.triangles(f, (k + 1) % 3);
      third[std::minmax(a, b)].push_back(s.triangles(f, (k + 2) % 3));
    }
  Wall w;
  std::set<int> seen;
  for (Eigen::Index i = 0; i < s.curve_segments.rows(); ++i) {
    const int curve = s.segment_curve(i);
    if (!edges.count(curve)) continue;
    seen.insert(curve);
    int a = s.curve_segments(i, 0), b = s.curve_segments(i, 1);
    const auto it = third.find(std::minmax(a, b));
    CURVEMESH_VERIFY(it != third.end() && it->second.size() == 1, Stage::volume, ExitCode::usage,
                     "2D boundary layer: edge " << curve << " is not on the domain's boundary (layers grow into one side only)");
    if (cross2(p[b] - p[a], p[it->second[0]] - p[a]) < 0) std::swap(a, b);
    w.segments.emplace_back(a, b);
    w.curve.push_back(curve);
  }
  for (int e : edges)
    CURVEMESH_VERIFY(seen.count(e), Stage::volume, ExitCode::usage,
                     "2D boundary layer: edge " << e << " does not exist or has no mesh segment");
  return w;
}

// The wall's closed loops, each as its segments in order (segment j ends where j + 1 starts).
std::vector<std::vector<int>> wall_loops(const Wall& w) {
  std::map<int, int> leaving;  // vertex -> the segment that starts there
  for (size_t i = 0; i < w.segments.size(); ++i)
    CURVEMESH_VERIFY(leaving.emplace(w.segments[i].first, static_cast<int>(i)).second, Stage::volume, ExitCode::usage,
                     "2D boundary layer: the layered edges branch at a vertex of edge " << w.curve[i]);
  std::vector<char> used(w.segments.size(), 0);
  std::vector<std::vector<int>> loops;
  for (size_t i = 0; i < w.segments.size(); ++i) {
    if (used[i]) continue;
    std::vector<int> loop;
    int j = static_cast<int>(i);
    do {
      CURVEMESH_VERIFY(!used[j], Stage::volume, ExitCode::usage,
                       "2D boundary layer: the layered edges branch at a vertex of edge " << w.curve[j]);
      used[j] = 1;
      loop.push_back(j);
      const auto next = leaving.find(w.segments[j].second);
      CURVEMESH_VERIFY(next != leaving.end(), Stage::volume, ExitCode::usage,
                       "2D boundary layer: the layered edges must form closed loops; edge "
                           << w.curve[j] << " ends where an edge without layers goes on (give that edge too)");
      j = next->second;
    } while (j != static_cast<int>(i));
    loops.push_back(std::move(loop));
  }
  return loops;
}

struct Column {
  int base;
  Vector2d direction;
  double scale;  // of the layer heights
  bool fan;
};

// Per loop, its columns in the loop's order: the bisector at each vertex, or a fan.
std::vector<std::vector<Column>> loop_columns(const Wall& w, const std::vector<std::vector<int>>& loops,
                                              const std::vector<Vector2d>& p) {
  std::vector<std::vector<Column>> out;
  for (const std::vector<int>& loop : loops) {
    std::vector<Column> columns;
    for (size_t j = 0; j < loop.size(); ++j) {
      const auto& in = w.segments[loop[(j + loop.size() - 1) % loop.size()]];
      const auto& leave = w.segments[loop[j]];
      const Vector2d t_in = (p[in.second] - p[in.first]).normalized(), t_out = (p[leave.second] - p[leave.first]).normalized();
      const double turn = std::atan2(cross2(t_in, t_out), t_in.dot(t_out));  // < 0: the wall turns away from the domain
      const Vector2d n_in = left_of(t_in), n_out = left_of(t_out);
      if (turn < -kFanAngle) {
        const int steps = static_cast<int>(std::ceil(-turn / kFanStep));
        for (int i = 0; i <= steps; ++i) columns.push_back({leave.first, rotated(n_in, turn * i / steps), 1.0, true});
      } else {
        columns.push_back({leave.first, (n_in + n_out).normalized(), 1 / std::cos(0.5 * turn), false});
      }
    }
    out.push_back(std::move(columns));
  }
  return out;
}

// Nesting levels of the triangulation's faces (CGAL's polygon-with-holes example): 0 outside,
// + 1 across each constrained edge.
void mark_levels(CDT& cdt) {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info().level = -1;
  std::list<CDT::Edge> border;
  auto flood = [&](CDT::Face_handle start, int level) {
    std::list<CDT::Face_handle> queue{start};
    while (!queue.empty()) {
      const CDT::Face_handle f = queue.front();
      queue.pop_front();
      if (f->info().level != -1) continue;
      f->info().level = level;
      for (int i = 0; i < 3; ++i) {
        const CDT::Face_handle n = f->neighbor(i);
        if (n->info().level != -1) continue;
        if (cdt.is_constrained(CDT::Edge(f, i))) border.emplace_back(f, i);
        else queue.push_back(n);
      }
    }
  };
  flood(cdt.infinite_face(), 0);
  while (!border.empty()) {
    const CDT::Edge e = border.front();
    border.pop_front();
    const CDT::Face_handle n = e.first->neighbor(e.second);
    if (n->info().level == -1) flood(n, e.first->info().level + 1);
  }
}

// Mean length of each vertex's mesh edges.
std::vector<double> local_sizes(const SurfaceMesh& s) {
  std::vector<double> sum(s.vertices.rows(), 0), count(s.vertices.rows(), 0);
  for (Eigen::Index f = 0; f < s.triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = s.triangles(f, k), b = s.triangles(f, (k + 1) % 3);
      const double l = (s.vertices.row(a) - s.vertices.row(b)).norm();
      sum[a] += l, sum[b] += l, count[a] += 1, count[b] += 1;
    }
  for (size_t v = 0; v < sum.size(); ++v) sum[v] = count[v] > 0 ? sum[v] / count[v] : 0;
  return sum;
}

double segment_distance(const Vector2d& x, const Vector2d& a, const Vector2d& b) {
  const Vector2d d = b - a;
  const double t = std::clamp(d.squaredNorm() > 0 ? (x - a).dot(d) / d.squaredNorm() : 0.0, 0.0, 1.0);
  return (x - a - t * d).norm();
}

// Interior vertices of the surface mesh the core keeps: farther from the wall than the layer plus half their size.
std::vector<char> kept_vertices(const SurfaceMesh& s, const std::vector<Vector2d>& p, const Wall& w, double thickness) {
  const std::vector<double> h = local_sizes(s);
  std::vector<char> keep(s.vertices.rows(), 1);
  for (Eigen::Index v = 0; v < s.vertices.rows(); ++v) {
    if (s.vertex_on.dim(v) <= 1) continue;
    double d = std::numeric_limits<double>::infinity();
    for (const auto& [a, b] : w.segments) d = std::min(d, segment_distance(p[v], p[a], p[b]));
    keep[v] = d > thickness + 0.5 * h[v];
  }
  return keep;
}

std::string near(const Points& x, int v) {
  std::ostringstream os;
  os << "(" << x(v, 0) << ", " << x(v, 1) << ", " << x(v, 2) << ")";
  return os.str();
}

// The layer's triangles between neighbouring columns of each loop; `node(c, k)` is column c's
// node of level k (0: its wall vertex).
template <class NodeOf>
void layer_triangles(const std::vector<std::vector<Column>>& loops, int layers, const NodeOf& node, int first_column,
                     std::vector<Eigen::RowVector3i>* tris, std::vector<int>* tri_layer) {
  int c0 = first_column;
  for (const std::vector<Column>& loop : loops) {
    const int n = static_cast<int>(loop.size());
    for (int i = 0; i < n; ++i) {
      const int c = c0 + i, d = c0 + (i + 1) % n;
      for (int k = 0; k < layers; ++k) {
        if (k == 0 && loop[i].base == loop[(i + 1) % n].base) {  // in a fan
          tris->emplace_back(node(c, 0), node(d, 1), node(c, 1));
          tri_layer->push_back(1);
          continue;
        }
        const int q[4] = {node(c, k), node(d, k), node(d, k + 1), node(c, k + 1)};
        const Tris t = split_quad(q);
        for (int r = 0; r < 2; ++r) tris->emplace_back(t.row(r)), tri_layer->push_back(k + 1);
      }
    }
    c0 += n;
  }
}

// Constrained Delaunay triangulation of `points` (rows of q) with the segments `constraints`: its
// triangles inside the domain (odd nesting level), counter-clockwise. Error(volume, meshing) when
// two points coincide or two constraints cross (CGAL would insert their intersection).
std::vector<Eigen::RowVector3i> constrained_core(const std::vector<Vector2d>& q, const Points& x,
                                                 const std::vector<int>& points,
                                                 const std::vector<std::pair<int, int>>& constraints) {
  CDT cdt;
  std::map<int, CDT::Vertex_handle> handle;
  for (int id : points) {
    const CDT::Vertex_handle h = cdt.insert(CDT::Point(q[id].x(), q[id].y()));
    CURVEMESH_VERIFY(h->info().id == -1, Stage::volume, ExitCode::meshing,
                     "2D boundary layer: two nodes coincide near " << near(x, id));
    h->info().id = id;
    handle[id] = h;
  }
  for (const auto& [a, b] : constraints) cdt.insert_constraint(handle.at(a), handle.at(b));
  CURVEMESH_VERIFY(cdt.number_of_vertices() == points.size(), Stage::volume, ExitCode::meshing,
                   "2D boundary layer: the top layer crosses an edge without layers: lower --bl-thickness or --bl-first");
  mark_levels(cdt);
  std::vector<Eigen::RowVector3i> out;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    if (f->info().level % 2 == 1)
      out.emplace_back(f->vertex(0)->info().id, f->vertex(1)->info().id, f->vertex(2)->info().id);
  return out;
}

}  // namespace

PlanarLayer planar_boundary_layer(const SurfaceMesh& s, const Vector3d& normal, const BoundaryLayerOptions& o,
                                  const Log& log) {
  check_layer_sizes(o);
  CURVEMESH_VERIFY(!o.faces.empty(), Stage::volume, ExitCode::usage, "2D boundary layer: no edge chosen");
  CURVEMESH_VERIFY(s.triangle_face.size() > 0, Stage::volume, ExitCode::meshing, "2D boundary layer: no surface triangles");
  const int face = s.triangle_face(0);
  CURVEMESH_VERIFY((s.triangle_face.array() == face).all(), Stage::volume, ExitCode::usage,
                   "2D boundary layer: the domain must be one face (faces " << s.triangle_face.minCoeff() << ".."
                                                                              << s.triangle_face.maxCoeff() << " here)");
  const Frame frame(normal);
  std::vector<Vector2d> p(s.vertices.rows());
  for (Eigen::Index v = 0; v < s.vertices.rows(); ++v) p[v] = frame.at(s.vertices.row(v).transpose());
  const std::set<int> edges(o.faces.begin(), o.faces.end());
  const Wall wall = wall_segments(s, p, edges);
  const std::vector<std::vector<Column>> loops = loop_columns(wall, wall_loops(wall), p);

  PlanarLayer out;
  out.heights = layer_heights(o);
  out.edges.assign(edges.begin(), edges.end());
  const int layers = o.layers;
  double thickness = 0;
  for (double h : out.heights) thickness += h;
  const std::vector<char> keep = kept_vertices(s, p, wall, thickness);
  std::vector<int> new_id(s.vertices.rows(), -1);
  int nv = 0;
  for (Eigen::Index v = 0; v < s.vertices.rows(); ++v)
    if (keep[v]) new_id[v] = nv++;
  std::vector<Column> columns;
  for (const auto& loop : loops) columns.insert(columns.end(), loop.begin(), loop.end());
  const int nc = static_cast<int>(columns.size()), total = nv + nc * layers;

  SurfaceMesh& m = out.mesh;
  m.vertices.resize(total, 3);
  m.vertex_on.dim.resize(total), m.vertex_on.entity.resize(total);
  m.vertex_on.param = Params::Zero(total, 2);
  std::vector<Vector2d> q(total);
  for (Eigen::Index v = 0; v < s.vertices.rows(); ++v) {
    if (new_id[v] < 0) continue;
    m.vertices.row(new_id[v]) = s.vertices.row(v);
    m.vertex_on.dim(new_id[v]) = s.vertex_on.dim(v);
    m.vertex_on.entity(new_id[v]) = s.vertex_on.entity(v);
    m.vertex_on.param.row(new_id[v]) = s.vertex_on.param.row(v);
    q[new_id[v]] = p[v];
  }
  out.column_nodes.resize(nc, layers);
  for (int c = 0; c < nc; ++c) {
    const Column& col = columns[c];
    out.column_base.push_back(new_id[col.base]);
    out.column_in_fan.push_back(col.fan);
    double height = 0;
    for (int k = 0; k < layers; ++k) {
      height += col.scale * out.heights[k];
      const int id = nv + c * layers + k;
      const Vector2d offset = height * col.direction;
      m.vertices.row(id) = s.vertices.row(col.base) + (offset.x() * frame.e1 + offset.y() * frame.e2).transpose();
      m.vertex_on.dim(id) = 2;
      m.vertex_on.entity(id) = face;
      q[id] = p[col.base] + offset;
      out.column_nodes(c, k) = id;
    }
  }
  for (size_t i = 1; i < columns.size(); ++i) out.fans += columns[i].fan && !columns[i - 1].fan;
  auto node = [&](int c, int k) { return k == 0 ? out.column_base[c] : out.column_nodes(c, k - 1); };
  std::vector<Eigen::RowVector3i> tris;
  std::vector<int> tri_layer;
  layer_triangles(loops, layers, node, 0, &tris, &tri_layer);
  int folded = 0, first_fold = -1;
  for (size_t t = 0; t < tris.size(); ++t)
    if (!(area(q, tris[t](0), tris[t](1), tris[t](2)) > 0)) folded += 1, first_fold = first_fold < 0 ? tris[t](0) : first_fold;
  CURVEMESH_VERIFY(folded == 0, Stage::volume, ExitCode::meshing,
                   "2D boundary layer: " << folded << " layer triangle(s) fold, the first near "
                                         << near(m.vertices, first_fold)
                                         << ": lower --bl-thickness or --bl-first, or refine the wall");
  out.layer_triangles = static_cast<int>(tris.size());

  // The core: the kept vertices but the wall's, the top layer and the edges without layers.
  std::set<int> wall_vertex;
  for (const auto& [a, b] : wall.segments) wall_vertex.insert(new_id[a]), wall_vertex.insert(new_id[b]);
  std::vector<int> points;
  for (int v = 0; v < nv; ++v)
    if (!wall_vertex.count(v)) points.push_back(v);
  for (int c = 0; c < nc; ++c) points.push_back(node(c, layers));
  std::vector<std::pair<int, int>> constraints;
  int c0 = 0;
  for (const auto& loop : loops) {
    const int n = static_cast<int>(loop.size());
    for (int i = 0; i < n; ++i) constraints.emplace_back(node(c0 + i, layers), node(c0 + (i + 1) % n, layers));
    c0 += n;
  }
  for (Eigen::Index i = 0; i < s.curve_segments.rows(); ++i)
    if (!edges.count(s.segment_curve(i))) {
      const int a = new_id[s.curve_segments(i, 0)], b = new_id[s.curve_segments(i, 1)];
      CURVEMESH_VERIFY(!wall_vertex.count(a) && !wall_vertex.count(b), Stage::volume, ExitCode::usage,
                       "2D boundary layer: edge " << s.segment_curve(i) << " without layers meets a layered edge");
      constraints.emplace_back(a, b);
    }
  for (const Eigen::RowVector3i& t : constrained_core(q, m.vertices, points, constraints)) tris.push_back(t), tri_layer.push_back(0);
  out.core_triangles = static_cast<int>(tris.size()) - out.layer_triangles;

  double before = 0, after = 0;
  for (Eigen::Index f = 0; f < s.triangles.rows(); ++f) before += std::abs(area(p, s.triangles(f, 0), s.triangles(f, 1), s.triangles(f, 2)));
  for (const auto& t : tris) after += area(q, t(0), t(1), t(2));
  CURVEMESH_VERIFY(std::abs(after - before) <= 1e-8 * before, Stage::volume, ExitCode::meshing,
                   "2D boundary layer: the layer and the core cover " << after << " instead of the domain's " << before
                                                                      << " (a hole or an edge inside the layer?): lower --bl-thickness or --bl-first");
  m.triangles.resize(static_cast<Eigen::Index>(tris.size()), 3);
  out.triangle_layer.resize(m.triangles.rows());
  for (size_t t = 0; t < tris.size(); ++t) m.triangles.row(t) = tris[t], out.triangle_layer(t) = tri_layer[t];
  m.triangle_face = Tags::Constant(m.triangles.rows(), face);
  m.curve_segments.resize(s.curve_segments.rows(), 2);
  m.segment_curve = s.segment_curve;
  for (Eigen::Index i = 0; i < s.curve_segments.rows(); ++i)
    m.curve_segments.row(i) << new_id[s.curve_segments(i, 0)], new_id[s.curve_segments(i, 1)];
  log.info("2d layer: " + std::to_string(layers) + " layers on " + std::to_string(edges.size()) + " edge(s): " +
           std::to_string(nc) + " columns (" + std::to_string(out.fans) + " fan(s)), " + std::to_string(out.layer_triangles) +
           " layer and " + std::to_string(out.core_triangles) + " core triangles");
  return out;
}

}  // namespace curvemesh
