// extrude_boundary_layer (boundary_layer.h): columns, their directions and heights, the prisms.
#include "curvemesh/volume/boundary_layer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>

#include "curvemesh/core/error.h"
#include "volume/layer_geometry.h"

namespace curvemesh {
namespace {

using Vec = Eigen::Vector3d;
using layer_detail::TriangleGrid;

// Shrink reasons, as bits per column.
enum : int { kGap = 1, kAngle = 2, kSide = 4, kFlat = 8 };
// A direction leaning more than 60 degrees from a layered triangle's normal lowers its column.
constexpr double kLeanCos = 0.5;
// A side triangle keeps at least this share of its area once its column ends move up.
constexpr double kSideArea = 0.25;
// A prism's tets keep at least this share of the volume of a straight prism of the same height.
constexpr double kFlatVolume = 0.05;
// Neighbouring columns differ in scale by at most this factor.
constexpr double kScaleGrade = 1.5;
constexpr int kMaxRounds = 12;
// The smoothing tilts a column at most this far (degrees) from its own normal where its base lies
// inside a CAD face, or on a CAD edge between one layered face and a face without layers (a wing
// meeting a box wall): near a sharp edge (a trailing edge) the fanned edge columns otherwise pull
// their neighbours over (wing: up to 40 degrees from the CAD normal, 5 rings in; 22 along the walls).
constexpr double kMaxInnerTiltDeg = 10;
// Side-face vertices this many column thicknesses ahead of a column move to make room for it.
constexpr double kPushReach = 4;

Vec point(const Points& p, int v) { return p.row(v).transpose(); }

Vec triangle_normal(const Points& p, int a, int b, int c) {  // area-weighted (length = 2 x area)
  return (point(p, b) - point(p, a)).cross(point(p, c) - point(p, a));
}

// The surface seen from its vertices.
struct Topology {
  std::vector<std::vector<int>> vertex_triangles;
  std::map<std::pair<int, int>, std::vector<int>> edge_triangles;  // (min, max) vertex -> triangles
  std::vector<char> layered;                                       // per triangle
};

Topology topology(const SurfaceMesh& s, const std::vector<char>& layered_face) {
  Topology t;
  t.vertex_triangles.resize(static_cast<size_t>(s.vertices.rows()));
  t.layered.resize(static_cast<size_t>(s.triangles.rows()));
  for (int f = 0; f < s.triangles.rows(); ++f) {
    t.layered[f] = layered_face[s.triangle_face(f)];
    for (int k = 0; k < 3; ++k) {
      const int a = s.triangles(f, k), b = s.triangles(f, (k + 1) % 3);
      t.vertex_triangles[a].push_back(f);
      t.edge_triangles[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  }
  return t;
}

void check_options(const SurfaceMesh& s, const std::vector<std::vector<int>>& face_solids,
                   const BoundaryLayerOptions& o, std::vector<char>* layered_face) {
  check_layer_sizes(o);
  CURVEMESH_VERIFY(!o.faces.empty(), Stage::volume, ExitCode::usage, "boundary layer: no face chosen");
  const int faces = static_cast<int>(face_solids.size());
  layered_face->assign(static_cast<size_t>(faces) + 1, 0);
  for (int f : o.faces) {
    CURVEMESH_VERIFY(f >= 1 && f <= faces, Stage::volume, ExitCode::usage,
                     "boundary layer: face " << f << " does not exist (the model has faces 1.." << faces << ")");
    CURVEMESH_VERIFY(face_solids[f - 1].size() == 1, Stage::volume, ExitCode::usage,
                     "boundary layer: face " << f << " is an interface between two solids (layers grow on outer faces only)");
    (*layered_face)[f] = 1;
  }
  for (int f = 0; f < s.triangles.rows(); ++f)
    CURVEMESH_VERIFY(s.triangle_face(f) >= 1 && s.triangle_face(f) <= faces, Stage::volume, ExitCode::meshing,
                     "boundary layer: surface triangle " << f << " has face id " << s.triangle_face(f));
}

// A column's side: the faces without layers at its base, their normals, and the constraint on its
// direction they make.
struct Side {
  std::vector<int> faces;
  std::vector<Vec> normals;  // unit, out of the solid
  int dim = 3, entity = 0;
  Vec constrain(const Vec& d) const {
    if (faces.size() == 1) return d - d.dot(normals[0]) * normals[0];
    if (faces.size() == 2) {
      const Vec line = normals[0].cross(normals[1]).normalized();
      return d.dot(line) >= 0 ? line : Vec(-line);
    }
    return d;
  }
};

// The CAD edge at `v` between side faces a and b (a segment at v whose two triangles lie on them).
int edge_between(const SurfaceMesh& s, const Topology& t, int v, int a, int b) {
  for (int k = 0; k < s.curve_segments.rows(); ++k) {
    const int p = s.curve_segments(k, 0), q = s.curve_segments(k, 1);
    if (p != v && q != v) continue;
    const auto it = t.edge_triangles.find({std::min(p, q), std::max(p, q)});
    if (it == t.edge_triangles.end()) continue;
    std::set<int> faces;
    for (int f : it->second) faces.insert(s.triangle_face(f));
    if (faces == std::set<int>{a, b}) return s.segment_curve(k);
  }
  return 0;
}

Side column_side(const SurfaceMesh& s, const Topology& t, int v, int solid) {
  Side side;
  std::map<int, Vec> normal_of;
  for (int f : t.vertex_triangles[v])
    if (!t.layered[f]) {
      auto [it, fresh] = normal_of.try_emplace(s.triangle_face(f), Vec::Zero());
      it->second += triangle_normal(s.vertices, s.triangles(f, 0), s.triangles(f, 1), s.triangles(f, 2));
    }
  for (const auto& [face, n] : normal_of) side.faces.push_back(face), side.normals.push_back(n.normalized());
  CURVEMESH_VERIFY(side.faces.size() <= 2, Stage::volume, ExitCode::meshing,
                   "boundary layer: the column at surface vertex " << v << " (" << s.vertices.row(v)
                       << ") meets " << side.faces.size() << " faces without layers (at most 2 are supported)");
  side.dim = 3 - static_cast<int>(side.faces.size());
  side.entity = side.faces.empty() ? solid : side.faces[0];
  if (side.faces.size() == 2) {
    side.entity = edge_between(s, t, v, side.faces[0], side.faces[1]);
    CURVEMESH_VERIFY(side.entity > 0, Stage::volume, ExitCode::meshing,
                     "boundary layer: no CAD edge between faces " << side.faces[0] << " and " << side.faces[1]
                         << " at surface vertex " << v);
  }
  return side;
}

double corner_angle(const Points& p, int a, int b, int c) {  // angle at a
  const Vec u = point(p, b) - point(p, a), w = point(p, c) - point(p, a);
  return std::atan2(u.cross(w).norm(), u.dot(w));
}

// Angle-weighted mean of the inward normals of the layered triangles at each column's base.
Eigen::MatrixXd initial_directions(const SurfaceMesh& s, const Topology& t, const std::vector<int>& base) {
  Eigen::MatrixXd d(static_cast<Eigen::Index>(base.size()), 3);
  for (size_t c = 0; c < base.size(); ++c) {
    Vec sum = Vec::Zero();
    for (int f : t.vertex_triangles[base[c]]) {
      if (!t.layered[f]) continue;
      int k = 0;
      while (s.triangles(f, k) != base[c]) ++k;
      const int a = s.triangles(f, k), b = s.triangles(f, (k + 1) % 3), e = s.triangles(f, (k + 2) % 3);
      sum -= corner_angle(s.vertices, a, b, e) * triangle_normal(s.vertices, a, b, e).normalized();
    }
    d.row(static_cast<Eigen::Index>(c)) = sum.normalized().transpose();
  }
  return d;
}

struct Columns {
  std::vector<int> base, of_vertex;
  std::vector<Side> side;
  std::vector<std::vector<int>> neighbours;  // over layered triangles' edges
  std::vector<int> face;                     // smallest layered face at the base (for the report)
};

Columns make_columns(const SurfaceMesh& s, const Topology& t, const std::vector<std::vector<int>>& face_solids) {
  Columns c;
  c.of_vertex.assign(static_cast<size_t>(s.vertices.rows()), -1);
  for (int v = 0; v < s.vertices.rows(); ++v) {
    int face = 0;
    for (int f : t.vertex_triangles[v])
      if (t.layered[f] && (face == 0 || s.triangle_face(f) < face)) face = s.triangle_face(f);
    if (face == 0) continue;
    c.of_vertex[v] = static_cast<int>(c.base.size());
    c.base.push_back(v);
    c.face.push_back(face);
    c.side.push_back(column_side(s, t, v, face_solids[face - 1][0]));
  }
  std::vector<std::set<int>> n(c.base.size());
  for (int f = 0; f < s.triangles.rows(); ++f)
    if (t.layered[f])
      for (int k = 0; k < 3; ++k) {
        const int a = c.of_vertex[s.triangles(f, k)], b = c.of_vertex[s.triangles(f, (k + 1) % 3)];
        n[a].insert(b), n[b].insert(a);
      }
  for (auto& set : n) c.neighbours.emplace_back(set.begin(), set.end());
  return c;
}

// How many CAD faces the layered triangles at vertex v lie on.
int layered_faces_at(const SurfaceMesh& s, const Topology& t, int v) {
  std::set<int> faces;
  for (int f : t.vertex_triangles[v])
    if (t.layered[f]) faces.insert(s.triangle_face(f));
  return static_cast<int>(faces.size());
}

// d turned toward `axis` (unit) until it is within max_angle of it.
Vec within_cone(const Vec& d, const Vec& axis, double max_angle) {
  const Vec across = d - d.dot(axis) * axis;
  if (std::atan2(across.norm(), d.dot(axis)) <= max_angle) return d;
  return std::cos(max_angle) * axis + std::sin(max_angle) * across.normalized();
}

// `inner`: per column, its tilt is bounded (kMaxInnerTiltDeg; not at a fan between layered faces).
void smooth_directions(const Columns& c, const std::vector<char>& inner, int passes, Eigen::MatrixXd* d) {
  for (size_t k = 0; k < c.base.size(); ++k)
    d->row(static_cast<Eigen::Index>(k)) = c.side[k].constrain(d->row(static_cast<Eigen::Index>(k)).transpose()).normalized().transpose();
  const Eigen::MatrixXd own = *d;
  const double max_tilt = kMaxInnerTiltDeg * M_PI / 180;
  for (int pass = 0; pass < passes; ++pass) {
    Eigen::MatrixXd next = *d;
    for (size_t k = 0; k < c.base.size(); ++k) {
      if (c.side[k].faces.size() == 2 || c.neighbours[k].empty()) continue;  // on a line: nothing to smooth
      Vec mean = Vec::Zero();
      for (int j : c.neighbours[k]) mean += d->row(j).transpose();
      const auto row = static_cast<Eigen::Index>(k);
      Vec blended = c.side[k].constrain(0.5 * d->row(row).transpose() + 0.5 * mean.normalized()).normalized();
      if (inner[k]) blended = within_cone(blended, own.row(row).transpose(), max_tilt);
      next.row(row) = blended.transpose();
    }
    *d = next;
  }
}

// The smallest cosine between column k's direction and the inward normals of its layered triangles.
double lean_cosine(const SurfaceMesh& s, const Topology& t, int v, const Vec& d) {
  double lowest = 1;
  for (int f : t.vertex_triangles[v])
    if (t.layered[f])
      lowest = std::min(lowest, -d.dot(triangle_normal(s.vertices, s.triangles(f, 0), s.triangles(f, 1), s.triangles(f, 2)).normalized()));
  return lowest;
}

// Node of column c at layer k (0 = its base vertex).
int column_node(const BoundaryLayer& l, int vertices, int c, int k) {
  return k == 0 ? l.column_base[c] : vertices + c * l.layers + k - 1;
}

void place_nodes(const SurfaceMesh& s, BoundaryLayer* l) {
  const int n = static_cast<int>(s.vertices.rows()), columns = static_cast<int>(l->column_base.size());
  l->nodes.resize(n + columns * l->layers, 3);
  l->nodes.topRows(n) = s.vertices;
  for (int c = 0; c < columns; ++c) {
    double height = 0;
    for (int k = 1; k <= l->layers; ++k) {
      height += l->heights[k - 1] * l->scale(c);
      l->nodes.row(column_node(*l, n, c, k)) = s.vertices.row(l->column_base[c]) + height * l->direction.row(c);
    }
  }
}

// Makes room on the side faces: each vertex inside a side face within kPushReach column thicknesses
// of a column on that face (the nearest one) moves along the column's direction, from distance d
// of its base to T + (1 - 1/kPushReach) d: ahead of the top, in the same order as before.
std::vector<int> push_side_vertices(const SurfaceMesh& s, const Columns& c, BoundaryLayer* l) {
  const int n = static_cast<int>(s.vertices.rows());
  std::vector<int> pusher(static_cast<size_t>(n), -1);  // per vertex, the column that moved it
  l->moved_vertices.clear();
  if (s.vertex_on.dim.size() != n) return pusher;
  for (int w = 0; w < n; ++w) {
    if (s.vertex_on.dim(w) != 2 || l->column_of_vertex[w] >= 0) continue;
    const int face = s.vertex_on.entity(w);
    int nearest = -1;
    double best = 0;
    for (size_t k = 0; k < c.base.size(); ++k) {
      if (std::find(c.side[k].faces.begin(), c.side[k].faces.end(), face) == c.side[k].faces.end()) continue;
      const double d = (s.vertices.row(w) - s.vertices.row(c.base[k])).norm();
      if (nearest < 0 || d < best) nearest = static_cast<int>(k), best = d;
    }
    if (nearest < 0) continue;
    const Vec dir = l->direction.row(nearest).transpose();
    const Vec offset = point(s.vertices, w) - point(s.vertices, c.base[nearest]);
    const double along = offset.dot(dir);
    const double top = (point(l->nodes, column_node(*l, n, nearest, l->layers)) - point(s.vertices, c.base[nearest])).norm();
    if (!(along > 0) || along >= kPushReach * top) continue;
    l->nodes.row(w) = (point(s.vertices, w) + (top - along / kPushReach) * dir).transpose();
    l->moved_vertices.push_back(w);
    pusher[w] = nearest;
  }
  return pusher;
}

// Prism of layer k on layered triangle f, as split_prism takes it: a positive (a, c, b, a') corner.
std::array<int, 6> prism(const SurfaceMesh& s, const BoundaryLayer& l, int f, int k) {
  const int n = static_cast<int>(s.vertices.rows());
  std::array<int, 6> v;
  const int order[3] = {0, 2, 1};  // the triangle points out of the solid, the columns into it
  for (int i = 0; i < 3; ++i) {
    const int c = l.column_of_vertex[s.triangles(f, order[i])];
    v[i] = column_node(l, n, c, k);
    v[i + 3] = column_node(l, n, c, k + 1);
  }
  return v;
}

// Columns of prisms with a tet below kFlatVolume of the straight prism's share.
std::vector<int> flat_prism_columns(const SurfaceMesh& s, const Topology& t, const BoundaryLayer& l) {
  std::vector<int> bad;
  for (int f = 0; f < s.triangles.rows(); ++f) {
    if (!t.layered[f]) continue;
    const double area = 0.5 * triangle_normal(s.vertices, s.triangles(f, 0), s.triangles(f, 1), s.triangles(f, 2)).norm();
    double lowest_scale = 1;
    for (int i = 0; i < 3; ++i) lowest_scale = std::min(lowest_scale, l.scale(l.column_of_vertex[s.triangles(f, i)]));
    for (int k = 0; k < l.layers; ++k) {
      const auto v = prism(s, l, f, k);
      const Tets tets = split_prism(v.data());
      const double straight = area * l.heights[k] * lowest_scale / 3;
      bool flat = false;
      for (int r = 0; r < 3; ++r)
        flat = flat || !(tet_volume(l.nodes.row(tets(r, 0)), l.nodes.row(tets(r, 1)), l.nodes.row(tets(r, 2)),
                                    l.nodes.row(tets(r, 3))) > kFlatVolume * straight);
      if (flat) {
        for (int i = 0; i < 3; ++i) bad.push_back(l.column_of_vertex[s.triangles(f, i)]);
        break;
      }
    }
  }
  return bad;
}

// Columns at the corners of side triangles that their top nodes would squash or fold.
// (Side triangles with a vertex pushed by push_side_vertices count for the column that pushed it.)
std::vector<int> squashed_side_columns(const SurfaceMesh& s, const Topology& t, const BoundaryLayer& l,
                                       const std::vector<int>& pusher) {
  std::vector<int> bad;
  const int n = static_cast<int>(s.vertices.rows());
  for (int f = 0; f < s.triangles.rows(); ++f) {
    if (t.layered[f]) continue;
    int moved[3], any = 0;
    for (int i = 0; i < 3; ++i) {
      const int v = s.triangles(f, i), c = l.column_of_vertex[v];
      moved[i] = c < 0 ? v : column_node(l, n, c, l.layers);
      any += c >= 0 || pusher[v] >= 0;
    }
    if (!any) continue;
    const Vec before = triangle_normal(s.vertices, s.triangles(f, 0), s.triangles(f, 1), s.triangles(f, 2));
    const Vec after = triangle_normal(l.nodes, moved[0], moved[1], moved[2]);
    if (after.dot(before.normalized()) > kSideArea * before.norm()) continue;
    for (int i = 0; i < 3; ++i) {
      const int v = s.triangles(f, i);
      if (l.column_of_vertex[v] >= 0) bad.push_back(l.column_of_vertex[v]);
      if (pusher[v] >= 0) bad.push_back(pusher[v]);
    }
  }
  return bad;
}

// Lowers scales until neighbours differ by at most kScaleGrade.
void grade_scales(const Columns& c, Eigen::VectorXd* scale) {
  for (int pass = 0; pass < 100; ++pass) {
    bool changed = false;
    for (size_t k = 0; k < c.base.size(); ++k)
      for (int j : c.neighbours[k])
        if ((*scale)(k) > kScaleGrade * (*scale)(j)) (*scale)(k) = kScaleGrade * (*scale)(j), changed = true;
    if (!changed) return;
  }
}

// The side quadrilaterals: each layered triangle's edge whose other triangle has no layer.
void side_triangles(const SurfaceMesh& s, const Topology& t, const Columns& c, BoundaryLayer* l) {
  std::vector<std::array<int, 3>> tris;
  std::vector<int> faces;
  const int n = static_cast<int>(s.vertices.rows());
  for (const auto& [edge, around] : t.edge_triangles) {
    int layered = -1, other = -1;
    for (int f : around) (t.layered[f] ? layered : other) = f;
    if (layered < 0 || other < 0) continue;
    const int face = s.triangle_face(other);
    const Vec outward = triangle_normal(s.vertices, s.triangles(other, 0), s.triangles(other, 1), s.triangles(other, 2));
    const int ca = c.of_vertex[edge.first], cb = c.of_vertex[edge.second];
    for (int k = 0; k < l->layers; ++k) {
      const int q[4] = {column_node(*l, n, ca, k), column_node(*l, n, cb, k), column_node(*l, n, cb, k + 1),
                        column_node(*l, n, ca, k + 1)};
      const int m = static_cast<int>(std::min_element(q, q + 4) - q);
      for (int half = 0; half < 2; ++half) {
        std::array<int, 3> tri = {q[m], q[(m + 1 + half) % 4], q[(m + 2 + half) % 4]};
        if (triangle_normal(l->nodes, tri[0], tri[1], tri[2]).dot(outward) < 0) std::swap(tri[1], tri[2]);
        tris.push_back(tri);
        faces.push_back(face);
      }
    }
  }
  l->side_triangles.resize(static_cast<Eigen::Index>(tris.size()), 3);
  l->side_face.resize(static_cast<Eigen::Index>(tris.size()));
  for (size_t i = 0; i < tris.size(); ++i) {
    for (int k = 0; k < 3; ++k) l->side_triangles(static_cast<Eigen::Index>(i), k) = tris[i][k];
    l->side_face(static_cast<Eigen::Index>(i)) = faces[i];
  }
}

void layer_tets(const SurfaceMesh& s, const Topology& t, const std::vector<std::vector<int>>& face_solids, BoundaryLayer* l) {
  std::vector<std::array<int, 4>> tets;
  std::vector<int> layer, region, base;
  for (int f = 0; f < s.triangles.rows(); ++f) {
    if (!t.layered[f]) continue;
    for (int k = 0; k < l->layers; ++k) {
      const auto v = prism(s, *l, f, k);
      const Tets split = split_prism(v.data());
      for (int r = 0; r < 3; ++r) {
        tets.push_back({split(r, 0), split(r, 1), split(r, 2), split(r, 3)});
        layer.push_back(k + 1), region.push_back(face_solids[s.triangle_face(f) - 1][0]), base.push_back(f);
      }
    }
  }
  const auto count = static_cast<Eigen::Index>(tets.size());
  l->tets.resize(count, 4);
  l->tet_layer.resize(count), l->tet_region.resize(count), l->tet_base_triangle.resize(count);
  for (Eigen::Index i = 0; i < count; ++i) {
    for (int k = 0; k < 4; ++k) l->tets(i, k) = tets[i][k];
    l->tet_layer(i) = layer[i], l->tet_region(i) = region[i], l->tet_base_triangle(i) = base[i];
  }
}

void column_segments(const Columns& c, int vertices, BoundaryLayer* l) {
  std::vector<std::array<int, 3>> segs;
  for (size_t k = 0; k < c.base.size(); ++k)
    if (c.side[k].dim == 1)
      for (int j = 0; j < l->layers; ++j)
        segs.push_back({column_node(*l, vertices, static_cast<int>(k), j), column_node(*l, vertices, static_cast<int>(k), j + 1),
                        c.side[k].entity});
  l->column_segments.resize(static_cast<Eigen::Index>(segs.size()), 2);
  l->column_curve.resize(static_cast<Eigen::Index>(segs.size()));
  for (size_t i = 0; i < segs.size(); ++i) {
    l->column_segments(static_cast<Eigen::Index>(i), 0) = segs[i][0];
    l->column_segments(static_cast<Eigen::Index>(i), 1) = segs[i][1];
    l->column_curve(static_cast<Eigen::Index>(i)) = segs[i][2];
  }
}

std::vector<LayerShrink> shrink_report(const Columns& c, const std::vector<int>& reasons) {
  std::map<int, LayerShrink> by_face;
  for (size_t k = 0; k < c.base.size(); ++k) {
    if (!reasons[k]) continue;
    LayerShrink& s = by_face[c.face[k]];
    s.face = c.face[k];
    s.gap += (reasons[k] & kGap) != 0, s.angle += (reasons[k] & kAngle) != 0;
    s.side += (reasons[k] & kSide) != 0, s.flat += (reasons[k] & kFlat) != 0;
  }
  std::vector<LayerShrink> out;
  for (const auto& [face, s] : by_face) out.push_back(s);
  return out;
}

}  // namespace

void check_layer_sizes(const BoundaryLayerOptions& o) {
  CURVEMESH_VERIFY(o.layers >= 1 && o.layers <= 1000, Stage::volume, ExitCode::usage,
                   "boundary layer: the number of layers must be 1..1000, not " << o.layers);
  CURVEMESH_VERIFY(std::isfinite(o.growth) && o.growth >= 1 && o.growth <= 10, Stage::volume, ExitCode::usage,
                   "boundary layer: the growth ratio must be in [1, 10], not " << o.growth);
  CURVEMESH_VERIFY((o.first_height > 0 && std::isfinite(o.first_height)) || (o.thickness > 0 && std::isfinite(o.thickness)),
                   Stage::volume, ExitCode::usage, "boundary layer: give a first height or a thickness > 0");
}

std::vector<double> layer_heights(const BoundaryLayerOptions& o) {
  double first = o.first_height;
  if (!(first > 0)) {
    double sum = 0;
    for (int k = 0; k < o.layers; ++k) sum += std::pow(o.growth, k);
    first = o.thickness / sum;
  }
  std::vector<double> h(static_cast<size_t>(std::max(0, o.layers)));
  for (int k = 0; k < o.layers; ++k) h[k] = first * std::pow(o.growth, k);
  return h;
}

BoundaryLayer extrude_boundary_layer(const SurfaceMesh& s, const std::vector<std::vector<int>>& face_solids,
                                     const BoundaryLayerOptions& o, const Log& log) {
  std::vector<char> layered_face;
  check_options(s, face_solids, o, &layered_face);
  const Topology t = topology(s, layered_face);
  const Columns c = make_columns(s, t, face_solids);
  BoundaryLayer l;
  l.layers = o.layers;
  l.heights = layer_heights(o);
  double thickness = 0;
  for (double h : l.heights) thickness += h;
  l.column_base = c.base;
  l.column_of_vertex = c.of_vertex;
  l.direction = initial_directions(s, t, c.base);
  std::vector<char> inner(c.base.size(), 0);
  if (s.vertex_on.dim.size() == s.vertices.rows())
    for (size_t k = 0; k < c.base.size(); ++k) {
      const int v = c.base[k], dim = s.vertex_on.dim(v);
      inner[k] = (dim == 2 && c.side[k].faces.empty()) ||
                 (dim == 1 && c.side[k].faces.size() == 1 && layered_faces_at(s, t, v) == 1);
    }
  smooth_directions(c, inner, o.smoothing_passes, &l.direction);
  const int columns = static_cast<int>(c.base.size());
  l.scale = Eigen::VectorXd::Ones(columns);
  l.column_dim.resize(columns), l.column_entity.resize(columns);
  std::vector<int> reasons(static_cast<size_t>(columns), 0);
  const TriangleGrid grid(s.vertices, s.triangles, thickness / o.gap_share);
  for (int k = 0; k < columns; ++k) {
    l.column_dim(k) = c.side[k].dim, l.column_entity(k) = c.side[k].entity;
    l.side_columns += c.side[k].dim < 3;
    const Vec d = l.direction.row(k).transpose();
    CURVEMESH_VERIFY(d.allFinite() && d.norm() > 0.5, Stage::volume, ExitCode::meshing,
                     "boundary layer: no extrusion direction at surface vertex " << c.base[k] << " ("
                         << s.vertices.row(c.base[k]) << "): a face without layers is tangent to a layered one there");
    const double lean = lean_cosine(s, t, c.base[k], d);
    if (lean < kLeanCos) l.scale(k) = std::max(o.min_scale, lean / kLeanCos), reasons[k] |= kAngle;
    const double free = grid.first_hit(point(s.vertices, c.base[k]), d, thickness / o.gap_share, t.vertex_triangles[c.base[k]]);
    if (o.gap_share * free < l.scale(k) * thickness)
      l.scale(k) = std::max(o.min_scale, o.gap_share * free / thickness), reasons[k] |= kGap;
  }
  for (int round = 0;; ++round) {
    grade_scales(c, &l.scale);
    place_nodes(s, &l);
    const std::vector<int> pusher = push_side_vertices(s, c, &l);
    std::vector<int> flat = flat_prism_columns(s, t, l), squashed = squashed_side_columns(s, t, l, pusher);
    if (flat.empty() && squashed.empty()) break;
    bool stuck = round == kMaxRounds;
    for (int k : flat) reasons[k] |= kFlat;
    for (int k : squashed) reasons[k] |= kSide;
    flat.insert(flat.end(), squashed.begin(), squashed.end());
    std::sort(flat.begin(), flat.end());
    flat.erase(std::unique(flat.begin(), flat.end()), flat.end());
    for (int k : flat) {
      stuck = stuck || l.scale(k) <= o.min_scale;
      l.scale(k) = std::max(o.min_scale, 0.5 * l.scale(k));
    }
    CURVEMESH_VERIFY(!stuck, Stage::volume, ExitCode::meshing,
                     "boundary layer: " << flat.size() << " column(s) stay flat or fold a side triangle at "
                         << o.min_scale << " x the thickness, the first at surface vertex " << c.base[flat[0]] << " ("
                         << s.vertices.row(c.base[flat[0]]) << ") on face " << c.face[flat[0]]);
  }
  layer_tets(s, t, face_solids, &l);
  side_triangles(s, t, c, &l);
  column_segments(c, static_cast<int>(s.vertices.rows()), &l);
  l.shrunk = shrink_report(c, reasons);
  int lowered = 0;
  for (int r : reasons) lowered += r != 0;
  log.verbose("boundary layer: " + std::to_string(columns) + " columns (" + std::to_string(l.side_columns) +
              " on side faces), " + std::to_string(lowered) + " lowered, " + std::to_string(l.tets.rows()) + " tets");
  return l;
}

}  // namespace curvemesh
