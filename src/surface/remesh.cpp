// Isotropic remeshing of one face, every vertex anchored at its (u,v) on the surface.
//
// Split long / collapse short / flip to maximise the smallest angle / tangential relaxation
// (Botsch-Kobbelt style), with lengths and angles measured in 3D; then slivers and caps (an angle
// above 160 degrees, which fold once curved) are collapsed where possible. Every operation keeps the
// (u,v) triangulation valid (counter-clockwise), so the face stays embedded, and keeps the
// identification of boundary copies (seam sides, pole segments) manifold: a vertex may touch two
// local copies of one global vertex only through a degenerate (pole) triangle.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "surface/surface_internal.h"

namespace curvemesh::surface_detail {
namespace {

using Tri = std::array<int, 3>;

class Remesher {
 public:
  Remesher(FaceMesh& m, const FaceGeometry& geom, const FaceSize& size, const SegmentSet& segments)
      : m_(m), geom_(geom), size_(size), segments_(segments), vt_(m.uv.size()) {
    for (size_t t = 0; t < m.tris.size(); ++t)
      for (int v : m.tris[t]) vt_[v].push_back(int(t));
    alive_.assign(m.tris.size(), 1);
    vdead_.assign(m.uv.size(), 0);
  }

  void run(int iterations) {
    std::vector<std::pair<int, int>> boundary_before, boundary_after;
    boundary_edges(boundary_before);
    for (int it = 0; it < iterations; ++it) {
      check_deadline(size_.params().deadline, Stage::surface, "remeshing");
      split_long();
      collapse_short();
      flip_all();
      relax();
    }
    flip_all();
    relax();
    flip_all();
    for (int pass = 0; pass < 3 && cleanup_slivers(); ++pass) {
      flip_all();
      relax();
    }
    for (int pass = 0; pass < 3 && remove_caps(); ++pass) flip_all();
    boundary_edges(boundary_after);
    if (boundary_after != boundary_before)
      throw std::runtime_error("remeshing changed the face boundary (" + std::to_string(boundary_before.size()) +
                               " -> " + std::to_string(boundary_after.size()) + " boundary edges)");
    compact();
  }

  void boundary_edges(std::vector<std::pair<int, int>>& out) const {
    out.clear();
    for (size_t t = 0; t < m_.tris.size(); ++t) {
      if (!alive_[t]) continue;
      for (int i = 0; i < 3; ++i) {
        const int a = m_.tris[t][i], b = m_.tris[t][(i + 1) % 3];
        int tt[2];
        if (edge_tris(a, b, tt) == 1) out.push_back({a, b});
      }
    }
    std::sort(out.begin(), out.end());
  }

 private:
  FaceMesh& m_;
  const FaceGeometry& geom_;
  const FaceSize& size_;
  const SegmentSet& segments_;
  std::vector<std::vector<int>> vt_;
  std::vector<char> alive_, vdead_;

  bool locked(int v) const { return m_.global[v] >= 0; }
  bool same_global(int a, int b) const { return m_.global[a] >= 0 && m_.global[a] == m_.global[b]; }
  bool degenerate(const Tri& t) const {
    return same_global(t[0], t[1]) || same_global(t[1], t[2]) || same_global(t[2], t[0]);
  }
  double orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) const {
    const Eigen::Vector2d u = (b - a).cwiseProduct(geom_.scale), w = (c - a).cwiseProduct(geom_.scale);
    return u.x() * w.y() - u.y() * w.x();
  }
  bool valid_uv(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) const {
    const double l2 = ((b - a).cwiseProduct(geom_.scale)).squaredNorm() + ((c - b).cwiseProduct(geom_.scale)).squaredNorm() +
                      ((a - c).cwiseProduct(geom_.scale)).squaredNorm();
    return orient(a, b, c) > 1e-12 * l2;
  }
  bool valid_uv(const Tri& t) const { return valid_uv(m_.uv[t[0]], m_.uv[t[1]], m_.uv[t[2]]); }
  // Smallest 3D angle; negative when the 3D triangle faces away from the surface normal
  // (a fold, e.g. a fan around a pole in the wrong order), so that every operation repairs it.
  double quality(const Tri& t) const {
    if (degenerate(t)) return M_PI;
    const Eigen::Vector3d n = (m_.x[t[1]] - m_.x[t[0]]).cross(m_.x[t[2]] - m_.x[t[0]]);
    Eigen::Vector3d p, su, sv;
    geom_.d1((m_.uv[t[0]] + m_.uv[t[1]] + m_.uv[t[2]]) / 3, p, su, sv);
    const Eigen::Vector3d N = su.cross(sv);
    const double a = min_angle(m_.x[t[0]], m_.x[t[1]], m_.x[t[2]]);
    return n.dot(N) > 0.2 * n.norm() * N.norm() ? a : -1 + a;
  }
  double target(int a, int b) const { return 0.5 * (m_.h[a] + m_.h[b]); }

  // Triangles containing edge (a,b).
  int edge_tris(int a, int b, int out[2]) const {
    int n = 0;
    for (int t : vt_[a]) {
      const Tri& T = m_.tris[t];
      if (T[0] == b || T[1] == b || T[2] == b) {
        if (n < 2) out[n] = t;
        ++n;
      }
    }
    return n;
  }
  static int opposite(const Tri& t, int a, int b) {
    for (int v : t) if (v != a && v != b) return v;
    return -1;
  }
  // True when a -> b is a directed edge of t.
  static bool directed(const Tri& t, int a, int b) {
    for (int i = 0; i < 3; ++i) if (t[i] == a && t[(i + 1) % 3] == b) return true;
    return false;
  }
  std::vector<int> neighbours(int v) const {
    std::vector<int> n;
    for (int t : vt_[v]) for (int w : m_.tris[t]) if (w != v) n.push_back(w);
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    return n;
  }
  // Would a new mesh edge (a,b) duplicate a CAD segment or glue two local copies?
  bool new_edge_forbidden(int a, int b) const {
    if (same_global(a, b)) return true;
    if (locked(a) && locked(b) && segments_.count(segment_key(m_.global[a], m_.global[b]))) return true;
    return false;
  }
  // Star of v given as triangles: no two neighbours with the same global id unless they share a
  // triangle with v (the pole case).
  bool star_ok(int v, const std::vector<Tri>& star) const {
    std::vector<std::pair<int, int>> ng;  // (global, local)
    for (const Tri& t : star)
      for (int w : t)
        if (w != v && locked(w)) ng.push_back({m_.global[w], w});
    std::sort(ng.begin(), ng.end());
    ng.erase(std::unique(ng.begin(), ng.end()), ng.end());
    for (size_t i = 1; i < ng.size(); ++i) {
      if (ng[i].first != ng[i - 1].first) continue;
      const int p = ng[i].second, q = ng[i - 1].second;
      bool shared = false;
      for (const Tri& t : star)
        shared |= (t[0] == p || t[1] == p || t[2] == p) && (t[0] == q || t[1] == q || t[2] == q);
      if (!shared) return false;
    }
    return true;
  }
  std::vector<int> edges_to_check(std::vector<std::pair<int, int>>& edges) const {
    edges.clear();
    for (size_t t = 0; t < m_.tris.size(); ++t) {
      if (!alive_[t]) continue;
      const Tri& T = m_.tris[t];
      for (int i = 0; i < 3; ++i) {
        const int a = T[i], b = T[(i + 1) % 3];
        if (a < b) edges.push_back({a, b});
        else {  // keep (b,a) only when it is a boundary edge (no twin to report it)
          int tt[2];
          if (edge_tris(a, b, tt) == 1) edges.push_back({b, a});
        }
      }
    }
    return {};
  }

  void split_long() {
    std::vector<std::pair<int, int>> edges;
    for (int pass = 0; pass < 8; ++pass) {
      edges_to_check(edges);
      std::vector<std::pair<double, std::pair<int, int>>> todo;
      for (auto [a, b] : edges) {
        const double r = surface_edge_length(geom_, m_, a, b) / target(a, b);
        if (r > 4.0 / 3.0) todo.push_back({-r, {a, b}});
      }
      if (todo.empty()) return;
      std::sort(todo.begin(), todo.end());
      int done = 0;
      for (const auto& item : todo) done += split(item.second.first, item.second.second);
      if (!done) return;
    }
  }

  bool split(int a, int b) {
    int tt[2];
    if (edge_tris(a, b, tt) != 2) return false;
    int t1 = tt[0], t2 = tt[1];
    if (!directed(m_.tris[t1], a, b)) std::swap(t1, t2);
    if (!directed(m_.tris[t1], a, b) || !directed(m_.tris[t2], b, a)) return false;
    const int c = opposite(m_.tris[t1], a, b), d = opposite(m_.tris[t2], a, b);
    if (same_global(c, d)) return false;
    const Eigen::Vector2d q = 0.5 * (m_.uv[a] + m_.uv[b]);
    // An edge of a (u,v) sliver, e.g. a chord between boundary nodes of a straight pcurve: its
    // midpoint would sit on the face boundary and fold the 3D surface there.
    for (const auto& [p0, p1, p2] : {std::array<Eigen::Vector2d, 3>{m_.uv[a], q, m_.uv[c]},
                                     std::array<Eigen::Vector2d, 3>{q, m_.uv[b], m_.uv[c]},
                                     std::array<Eigen::Vector2d, 3>{m_.uv[b], q, m_.uv[d]},
                                     std::array<Eigen::Vector2d, 3>{q, m_.uv[a], m_.uv[d]}}) {
      const double l2 = ((p1 - p0).cwiseProduct(geom_.scale)).squaredNorm() + ((p2 - p1).cwiseProduct(geom_.scale)).squaredNorm() +
                        ((p0 - p2).cwiseProduct(geom_.scale)).squaredNorm();
      if (!(orient(p0, p1, p2) > 1e-6 * l2)) return false;
    }
    const Eigen::Vector3d x = geom_.point(q);
    const int v = m_.add(q, x, size_(q, x), -1);
    vt_.emplace_back();
    vdead_.push_back(0);
    m_.tris[t1] = {a, v, c};
    m_.tris[t2] = {b, v, d};
    const int n1 = add_tri({v, b, c}), n2 = add_tri({v, a, d});
    vt_[v] = {t1, t2, n1, n2};
    std::replace(vt_[b].begin(), vt_[b].end(), t1, n1);
    std::replace(vt_[a].begin(), vt_[a].end(), t2, n2);
    vt_[c].push_back(n1);
    vt_[d].push_back(n2);
    return true;
  }
  int add_tri(const Tri& t) {
    m_.tris.push_back(t);
    alive_.push_back(1);
    return int(m_.tris.size()) - 1;
  }

  // Collapses an interior vertex of every triangle whose smallest angle is below ~17 degrees
  // into one of that triangle's other vertices (shortest edge first). Returns the count.
  int cleanup_slivers() {
    int done = 0;
    for (size_t t = 0; t < m_.tris.size(); ++t) {
      if (!alive_[t] || quality(m_.tris[t]) > 0.3) continue;
      const Tri T = m_.tris[t];
      std::vector<std::pair<double, std::pair<int, int>>> options;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          if (i != j && !locked(T[i])) options.push_back({(m_.x[T[i]] - m_.x[T[j]]).norm(), {T[i], T[j]}});
      std::sort(options.begin(), options.end());
      for (const auto& o : options)
        if (collapse(o.second.first, o.second.second, true)) { ++done; break; }
    }
    return done;
  }

  static constexpr double kCapDeg = 160;
  static constexpr double kFlatDeg = 179;  // a cap this flat has its wide vertex on the opposite edge
  // Largest 3D angle of t (radians) and its corner's position in t (-1: every corner degenerate).
  std::pair<double, int> widest_corner(const Tri& t) const {
    const std::array<double, 3> angles = corner_angles(m_.x[t[0]], m_.x[t[1]], m_.x[t[2]]);
    std::pair<double, int> widest{0.0, -1};
    for (int i = 0; i < 3; ++i)
      if (angles[i] > widest.first) widest = {angles[i], i};
    return widest;
  }
  double max_angle(const Tri& t) const { return widest_corner(t).first; }

  // A cap (one angle above kCapDeg: a vertex almost on the opposite edge, typically an interior
  // vertex in a narrow wedge of the face) folds once that edge is curved onto the CAD. Its wide
  // vertex, when free, is collapsed into a neighbour (nearest first) if that leaves no cap; in a
  // wedge this turns caps into needles, which curve. When no collapse is allowed and the cap is flat
  // (above kFlatDeg; seen: a vertex 1e-6 of the uv width off a boundary edge of block_533f's face
  // 514, whose new edges would be too long), the vertex is relaxed off that edge instead. Returns
  // the number of changes.
  int remove_caps() {
    int done = 0;
    for (size_t t = 0; t < m_.tris.size(); ++t) {
      if (!alive_[t] || degenerate(m_.tris[t])) continue;
      const auto [angle, corner] = widest_corner(m_.tris[t]);
      if (angle <= kCapDeg * M_PI / 180) continue;
      const int wide = m_.tris[t][corner];
      if (locked(wide)) continue;
      std::vector<std::pair<double, int>> options;
      for (int w : neighbours(wide)) options.push_back({(m_.x[w] - m_.x[wide]).norm(), w});
      std::sort(options.begin(), options.end());
      bool collapsed = false;
      for (const auto& o : options)
        if (collapse(wide, o.second, true, true)) {
          collapsed = true;
          break;
        }
      done += collapsed || (angle > kFlatDeg * M_PI / 180 && relax_vertex(wide));
    }
    return done;
  }

  void collapse_short() {
    std::vector<std::pair<int, int>> edges;
    edges_to_check(edges);
    std::vector<std::pair<double, std::pair<int, int>>> todo;
    for (auto [a, b] : edges) {
      if (locked(a) && locked(b)) continue;
      const double r = (m_.x[a] - m_.x[b]).norm() / target(a, b);
      if (r < 0.8) todo.push_back({r, {a, b}});
    }
    std::sort(todo.begin(), todo.end());
    for (const auto& item : todo) {
      const auto [a, b] = item.second;
      if (vdead_[a] || vdead_[b]) continue;
      if (!locked(a) && collapse(a, b)) continue;
      if (!locked(b)) collapse(b, a);
    }
  }

  // Triangles around v after collapsing a into b.
  std::vector<Tri> post_star(int v, int a, int b) const {
    std::vector<Tri> s;
    auto take = [&](int t) {
      Tri T = m_.tris[t];
      const bool ha = T[0] == a || T[1] == a || T[2] == a, hb = T[0] == b || T[1] == b || T[2] == b;
      if (ha && hb) return;
      for (int& w : T) if (w == a) w = b;
      s.push_back(T);
    };
    for (int t : vt_[v]) take(t);
    if (v == b) for (int t : vt_[a]) take(t);
    return s;
  }

  // cap_mode (remove_caps): accepted when no triangle of the new star has an angle above kCapDeg
  // and the smallest angle keeps a quarter of its value, instead of "the smallest angle does not drop".
  bool collapse(int a, int b, bool any_length = false, bool cap_mode = false) {
    int tt[2];
    if (edge_tris(a, b, tt) != 2) return false;
    const int c = opposite(m_.tris[tt[0]], a, b), d = opposite(m_.tris[tt[1]], a, b);
    // Link condition: a and b share exactly the two opposite vertices.
    const std::vector<int> na = neighbours(a), nb = neighbours(b);
    std::vector<int> common;
    std::set_intersection(na.begin(), na.end(), nb.begin(), nb.end(), std::back_inserter(common));
    if (common.size() != 2 || !((common[0] == c && common[1] == d) || (common[0] == d && common[1] == c))) return false;
    double before = M_PI;
    for (int t : vt_[a]) before = std::min(before, quality(m_.tris[t]));
    const double hb = m_.h[b];
    double after = M_PI, widest = 0;
    for (int t : vt_[a]) {
      Tri T = m_.tris[t];
      if (T[0] == b || T[1] == b || T[2] == b) continue;
      if (degenerate(T)) return false;  // keep pole triangles' apexes
      for (int& w : T) if (w == a) w = b;
      if (degenerate(T) || !valid_uv(T)) return false;
      after = std::min(after, quality(T));
      widest = std::max(widest, max_angle(T));
      for (int w : T)
        if (w != b) {
          if ((m_.x[w] - m_.x[b]).norm() > (any_length ? 2.0 : 4.0 / 3.0) * 0.5 * (m_.h[w] + hb)) return false;
          if (std::find(nb.begin(), nb.end(), w) == nb.end() &&
              (new_edge_forbidden(w, b) || !straight_edge(geom_, m_, w, b)))
            return false;
        }
    }
    if (cap_mode ? (widest > kCapDeg * M_PI / 180 || after < 0.25 * before) : after < std::min(before, 0.35)) return false;
    if (!star_ok(b, post_star(b, a, b))) return false;
    for (int w : na)
      if (w != b && !star_ok(w, post_star(w, a, b))) return false;
    // Apply.
    for (int t : std::vector<int>(vt_[a])) {
      Tri& T = m_.tris[t];
      if (T[0] == b || T[1] == b || T[2] == b) {
        alive_[t] = 0;
        for (int w : T) if (w != a) vt_[w].erase(std::remove(vt_[w].begin(), vt_[w].end(), t), vt_[w].end());
      } else {
        for (int& w : T) if (w == a) w = b;
        vt_[b].push_back(t);
      }
    }
    vt_[a].clear();
    vdead_[a] = 1;
    return true;
  }

  void flip_all() {
    std::vector<std::pair<int, int>> edges;
    for (int pass = 0; pass < 6; ++pass) {
      edges_to_check(edges);
      int flips = 0;
      for (auto [a, b] : edges) flips += flip(a, b);
      if (!flips) return;
    }
  }

  bool flip(int a, int b) {
    int tt[2];
    if (edge_tris(a, b, tt) != 2) return false;
    int t1 = tt[0], t2 = tt[1];
    if (!directed(m_.tris[t1], a, b)) std::swap(t1, t2);
    if (!directed(m_.tris[t1], a, b) || !directed(m_.tris[t2], b, a)) return false;
    if (degenerate(m_.tris[t1]) || degenerate(m_.tris[t2])) return false;
    const int c = opposite(m_.tris[t1], a, b), d = opposite(m_.tris[t2], a, b);
    const Tri n1 = {a, d, c}, n2 = {d, b, c};
    const double before = std::min(quality(m_.tris[t1]), quality(m_.tris[t2]));
    const double after = std::min(quality(n1), quality(n2));
    if (!(after > before + 1e-4)) return false;
    if (degenerate(n1) || degenerate(n2) || !valid_uv(n1) || !valid_uv(n2)) return false;
    if (new_edge_forbidden(c, d) || !straight_edge(geom_, m_, c, d)) return false;
    for (int w : neighbours(c)) if (w == d || (locked(d) && same_global(w, d))) return false;
    for (int w : neighbours(d)) if (locked(c) && same_global(w, c)) return false;
    m_.tris[t1] = n1;
    m_.tris[t2] = n2;
    vt_[a].erase(std::remove(vt_[a].begin(), vt_[a].end(), t2), vt_[a].end());
    vt_[b].erase(std::remove(vt_[b].begin(), vt_[b].end(), t1), vt_[b].end());
    vt_[a].push_back(t1);  // a is in n1 = t1 (already listed: keep unique)
    vt_[b].push_back(t2);
    for (int v : {a, b}) {
      std::sort(vt_[v].begin(), vt_[v].end());
      vt_[v].erase(std::unique(vt_[v].begin(), vt_[v].end()), vt_[v].end());
    }
    vt_[c].push_back(t2);
    vt_[d].push_back(t1);
    for (int v : {c, d}) {
      std::sort(vt_[v].begin(), vt_[v].end());
      vt_[v].erase(std::unique(vt_[v].begin(), vt_[v].end()), vt_[v].end());
    }
    return true;
  }

  double star_quality(int v) const {
    double q = M_PI;
    for (int t : vt_[v]) q = std::min(q, quality(m_.tris[t]));
    return q;
  }
  bool star_valid(int v) const {
    for (int t : vt_[v]) if (!valid_uv(m_.tris[t])) return false;
    for (int t : vt_[v])
      for (int w : m_.tris[t])
        if (w != v && !straight_edge(geom_, m_, v, w)) return false;
    return true;
  }

  void relax() {
    for (size_t v = 0; v < m_.uv.size(); ++v)
      if (!vdead_[v] && !locked(int(v)) && !vt_[v].empty()) relax_vertex(int(v));
  }

  // Moves free vertex v toward the area-weighted centroid of its star (full, half or quarter step,
  // projected onto the face) when that keeps the star valid and its smallest angle does not drop
  // below min(current, 0.45 rad). Returns whether v moved.
  bool relax_vertex(int v) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    double w = 0;
    for (int t : vt_[v]) {
      const Tri& T = m_.tris[t];
      if (degenerate(T)) continue;
      const double area = (m_.x[T[1]] - m_.x[T[0]]).cross(m_.x[T[2]] - m_.x[T[0]]).norm();
      c += area * (m_.x[T[0]] + m_.x[T[1]] + m_.x[T[2]]) / 3;
      w += area;
    }
    if (!(w > 0)) return false;
    c /= w;
    const Eigen::Vector2d uv0 = m_.uv[v];
    const Eigen::Vector3d x0 = m_.x[v];
    const double before = star_quality(v);
    const Eigen::Vector2d uv1 = geom_.project(c, uv0);
    // The projection must land near the target (not on another sheet of the surface).
    if (!((geom_.point(uv1) - c).norm() < 0.5 * m_.h[v] + (c - x0).norm())) return false;
    for (double s : {1.0, 0.5, 0.25}) {
      m_.uv[v] = uv0 + s * (uv1 - uv0);
      m_.x[v] = geom_.point(m_.uv[v]);
      if (star_valid(v) && star_quality(v) >= std::min(before, 0.45)) return true;
    }
    m_.uv[v] = uv0, m_.x[v] = x0;
    return false;
  }

  void compact() {
    std::vector<int> map(m_.uv.size(), -1);
    FaceMesh out;
    for (size_t v = 0; v < m_.uv.size(); ++v)
      if (!vdead_[v]) map[v] = out.add(m_.uv[v], m_.x[v], m_.h[v], m_.global[v]);
    for (size_t t = 0; t < m_.tris.size(); ++t)
      if (alive_[t]) out.tris.push_back({map[m_.tris[t][0]], map[m_.tris[t][1]], map[m_.tris[t][2]]});
    m_ = std::move(out);
  }
};

}  // namespace

void remesh_face(FaceMesh& mesh, const FaceGeometry& geom, const FaceSize& size,
                 const SegmentSet& segments, int iterations) {
  Remesher(mesh, geom, size, segments).run(iterations);
}

}  // namespace curvemesh::surface_detail
