// UvDomain: polygonised pcurves with error bands, and the point classification on them.
#include "cad/uv_domain.h"

#include <BRepTools.hxx>
#include <BRep_Tool.hxx>
#include <Geom2d_BSplineCurve.hxx>
#include <Geom2d_Line.hxx>
#include <Geom2d_TrimmedCurve.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <gp_Pnt2d.hxx>
#include <gp_Vec2d.hxx>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace curvemesh::cad_detail {
namespace {

Eigen::Vector2d E2(const gp_Pnt2d& p) { return {p.X(), p.Y()}; }

int segments_for(Handle(Geom2d_Curve) c) {
  while (auto t = Handle(Geom2d_TrimmedCurve)::DownCast(c)) c = t->BasisCurve();
  if (c->IsKind(STANDARD_TYPE(Geom2d_Line))) return 1;
  if (auto b = Handle(Geom2d_BSplineCurve)::DownCast(c)) return std::clamp(4 * b->NbPoles(), 32, 400);
  return 32;
}

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

// Consecutive pcurves of a wire meet only within the edge tolerance, so a ray through a vertex
// (points with the vertex's exact u or v are common) may slip through the gap and flip the
// parity. Snaps curve end points that are closer than a small tolerance to one common point.
void close_gaps(UvDomain& dom, double scale) {
  struct End { size_t segment; bool at_b; };
  std::vector<End> ends;
  std::vector<size_t> first(dom.curves.size(), SIZE_MAX), last(dom.curves.size(), 0);
  for (size_t k = 0; k < dom.segments.size(); ++k) {
    const size_t c = static_cast<size_t>(dom.segments[k].curve);
    first[c] = std::min(first[c], k);
    last[c] = std::max(last[c], k);
  }
  for (size_t c = 0; c < dom.curves.size(); ++c)
    if (first[c] != SIZE_MAX) ends.push_back({first[c], false}), ends.push_back({last[c], true});
  auto point = [&](const End& e) -> Eigen::Vector2d& {
    return e.at_b ? dom.segments[e.segment].b : dom.segments[e.segment].a;
  };
  const double tol = 1e-6 * scale;
  std::vector<char> done(ends.size(), 0), matched(ends.size(), 0);
  for (size_t i = 0; i < ends.size(); ++i) {
    if (done[i]) continue;
    const Eigen::Vector2d p = point(ends[i]);
    for (size_t j = i + 1; j < ends.size(); ++j)
      if (!done[j] && (point(ends[j]) - p).norm() <= tol) point(ends[j]) = p, done[j] = 1, matched[i] = matched[j] = 1;
  }
  // Ends still alone: the pcurves of a sloppy wire miss each other by more than that (seen:
  // 4.5e-3 of the uv range, crankshaft_fillets face 55). Bridge each to the nearest other lone end
  // so that the polygon is closed; points near a bridge are left to the exact classifier.
  std::vector<size_t> lone;
  for (size_t i = 0; i < ends.size(); ++i)
    if (!matched[i]) lone.push_back(i);
  std::vector<char> bridged(ends.size(), 0);
  for (size_t a : lone) {
    if (bridged[a]) continue;
    size_t best = SIZE_MAX;
    double best_d = std::numeric_limits<double>::infinity();
    for (size_t b : lone)
      if (b != a && !bridged[b] && (point(ends[b]) - point(ends[a])).norm() < best_d)
        best = b, best_d = (point(ends[b]) - point(ends[a])).norm();
    if (best == SIZE_MAX) continue;
    bridged[a] = bridged[best] = 1;
    UvSegment s;
    s.a = point(ends[a]);
    s.b = point(ends[best]);
    s.band = best_d;
    s.curve = -1;
    dom.segments.push_back(s);
  }
}

// Monotone in x (floating-point subtraction and scaling are), so a range [lo, hi] of x maps to
// the cells index(lo)..index(hi) and every x in it to one of them.
int grid_index(double x, double x0, double inv, int n) {
  const double v = (x - x0) * inv;
  if (!(v > 0)) return 0;
  return v >= n - 1 ? n - 1 : static_cast<int>(v);
}

// Lists the items of each bucket in CSR form; `ranges(k, add)` calls add(bucket) for item k.
template <class Ranges>
void fill_csr(int buckets, int items, const Ranges& ranges, std::vector<int>& start, std::vector<int>& out) {
  start.assign(buckets + 1, 0);
  for (int k = 0; k < items; ++k) ranges(k, [&](int b) { ++start[b + 1]; });
  for (int b = 0; b < buckets; ++b) start[b + 1] += start[b];
  out.resize(start[buckets]);
  std::vector<int> next(start.begin(), start.end() - 1);
  for (int k = 0; k < items; ++k) ranges(k, [&](int b) { out[next[b]++] = k; });  // ascending k
}

}  // namespace

UvGrid build_uv_grid(const std::vector<UvSegment>& segments) {
  UvGrid g;
  const int n = static_cast<int>(segments.size());
  if (n == 0) return g;
  // Band-enlarged boxes, with a margin above the round-off of point_segment_distance.
  std::vector<Eigen::AlignedBox2d> boxes(n);
  Eigen::AlignedBox2d all;
  double magnitude = 0;
  for (const UvSegment& s : segments) magnitude = std::max({magnitude, s.a.cwiseAbs().maxCoeff(), s.b.cwiseAbs().maxCoeff()});
  for (int k = 0; k < n; ++k) {
    const UvSegment& s = segments[k];
    const double margin = s.band * (1 + 1e-9) + 1e-12 * magnitude + 1e-300;
    boxes[k] = Eigen::AlignedBox2d(s.a.cwiseMin(s.b), s.a.cwiseMax(s.b));
    boxes[k].min().array() -= margin;
    boxes[k].max().array() += margin;
    all.extend(boxes[k]);
  }
  if (!all.min().allFinite() || !all.max().allFinite()) return g;  // classified without the grid
  g.nx = g.ny = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(n))), 1, 128);
  g.x0 = all.min().x();
  g.y0 = all.min().y();
  const Eigen::Vector2d size = all.sizes();
  g.inv_w = size.x() > 0 ? g.nx / size.x() : 0;
  g.inv_h = size.y() > 0 ? g.ny / size.y() : 0;
  auto row = [&](double y) { return grid_index(y, g.y0, g.inv_h, g.ny); };
  auto col = [&](double x) { return grid_index(x, g.x0, g.inv_w, g.nx); };
  fill_csr(g.ny, n, [&](int k, auto add) {
    const UvSegment& s = segments[k];
    for (int r = row(std::min(s.a.y(), s.b.y())); r <= row(std::max(s.a.y(), s.b.y())); ++r) add(r);
  }, g.row_start, g.row_items);
  fill_csr(g.ny * g.nx, n, [&](int k, auto add) {
    const Eigen::AlignedBox2d& b = boxes[k];
    for (int r = row(b.min().y()); r <= row(b.max().y()); ++r)
      for (int c = col(b.min().x()); c <= col(b.max().x()); ++c) add(r * g.nx + c);
  }, g.cell_start, g.cell_items);
  return g;
}

UvDomain build_uv_domain(const TopoDS_Face& face_any) {
  const TopoDS_Face face = TopoDS::Face(face_any.Oriented(TopAbs_FORWARD));
  UvDomain dom;
  double u0, u1, v0, v1;
  BRepTools::UVBounds(face, u0, u1, v0, v1);
  const double scale = std::max({u1 - u0, v1 - v0, 1e-300});
  dom.on_tolerance = 1e-10 * scale;
  for (TopExp_Explorer ex(face, TopAbs_EDGE); ex.More(); ex.Next()) {
    const TopoDS_Edge& edge = TopoDS::Edge(ex.Current());
    const TopAbs_Orientation o = edge.Orientation();
    if (o != TopAbs_FORWARD && o != TopAbs_REVERSED) continue;  // internal/external: no boundary
    UvCurve c;
    c.curve = BRep_Tool::CurveOnSurface(edge, face, c.t0, c.t1);
    if (c.curve.IsNull()) continue;
    c.material_left = (o == TopAbs_FORWARD);
    const int n = segments_for(c.curve);
    const int id = static_cast<int>(dom.curves.size());
    dom.curves.push_back(c);
    Eigen::Vector2d prev = E2(c.curve->Value(c.t0));
    for (int i = 1; i <= n; ++i) {
      UvSegment s;
      s.ta = c.t0 + (c.t1 - c.t0) * (i - 1) / n;
      s.tb = c.t0 + (c.t1 - c.t0) * i / n;
      s.a = prev;
      s.b = E2(c.curve->Value(s.tb));
      // Sag from the chord at three interior points, with a safety factor.
      double sag = 0;
      for (double f : {0.25, 0.5, 0.75})
        sag = std::max(sag, point_segment_distance(E2(c.curve->Value(s.ta + f * (s.tb - s.ta))), s.a, s.b));
      s.band = 3 * sag + 1e-12 * scale;
      s.curve = id;
      dom.segments.push_back(s);
      prev = s.b;
    }
  }
  close_gaps(dom, scale);
  dom.grid = build_uv_grid(dom.segments);
  return dom;
}

namespace {

// A ray from p towards +u crosses segment s (even-odd rule; half-open in y).
bool ray_crosses(const UvSegment& s, const Eigen::Vector2d& p) {
  if ((s.a.y() > p.y()) == (s.b.y() > p.y())) return false;
  const double x = s.a.x() + (p.y() - s.a.y()) * (s.b.x() - s.a.x()) / (s.b.y() - s.a.y());
  return x > p.x();
}

UvState classify_near(const UvDomain& dom, const Eigen::Vector2d& p, int nearest);

// `crossing(visit)` and `banded(visit)` call visit(k) on (at least) every segment k that the ray
// may cross, and whose band may hold p, in ascending k: the first nearest segment wins ties.
template <class Crossing, class Banded>
UvState classify_over(const UvDomain& dom, const Eigen::Vector2d& p, const Crossing& crossing, const Banded& banded) {
  bool inside = false;
  crossing([&](int k) { inside ^= ray_crosses(dom.segments[k], p); });
  int nearest = -1;
  double nearest_d = std::numeric_limits<double>::infinity();
  banded([&](int k) {
    const UvSegment& s = dom.segments[k];
    const double d = point_segment_distance(p, s.a, s.b);
    if (d <= s.band && d < nearest_d) {
      nearest_d = d;
      nearest = k;
    }
  });
  if (nearest < 0) return inside ? UvState::in : UvState::out;
  return classify_near(dom, p, nearest);
}

}  // namespace

UvState classify_uv_all_segments(const UvDomain& dom, const Eigen::Vector2d& p) {
  const auto all = [&](auto visit) {
    for (size_t k = 0; k < dom.segments.size(); ++k) visit(static_cast<int>(k));
  };
  return classify_over(dom, p, all, all);
}

UvState classify_uv(const UvDomain& dom, const Eigen::Vector2d& p) {
  const UvGrid& g = dom.grid;
  if (g.nx == 0 || !p.allFinite()) return classify_uv_all_segments(dom, p);
  const int r = grid_index(p.y(), g.y0, g.inv_h, g.ny), c = grid_index(p.x(), g.x0, g.inv_w, g.nx);
  const auto list = [](const std::vector<int>& start, const std::vector<int>& items, int b) {
    return [&start, &items, b](auto visit) {
      for (int i = start[b]; i < start[b + 1]; ++i) visit(items[i]);
    };
  };
  return classify_over(dom, p, list(g.row_start, g.row_items, r), list(g.cell_start, g.cell_items, r * g.nx + c));
}

namespace {

UvState classify_near(const UvDomain& dom, const Eigen::Vector2d& p, int nearest) {
  // In the band: the side of the true pcurve at the nearest boundary point decides.
  const UvSegment& s = dom.segments[nearest];
  if (s.curve < 0) return UvState::unknown;  // next to a bridge over a gap of the wire
  const UvCurve& c = dom.curves[s.curve];
  double t = 0.5 * (s.ta + s.tb);
  const double lo = std::min(c.t0, c.t1), hi = std::max(c.t0, c.t1);
  gp_Pnt2d q;
  gp_Vec2d d1, d2;
  for (int it = 0; it < 20; ++it) {  // Newton on |c(t) - p|^2
    c.curve->D2(t, q, d1, d2);
    const Eigen::Vector2d r = E2(q) - p, c1(d1.X(), d1.Y()), c2(d2.X(), d2.Y());
    double h = c1.squaredNorm() + r.dot(c2);
    if (!(h > 0)) h = c1.squaredNorm() + 1e-300;
    const double next = std::clamp(t - r.dot(c1) / h, lo, hi);
    const bool done = std::abs(next - t) <= 1e-14 * (hi - lo + 1e-300);
    t = next;
    if (done) break;
  }
  c.curve->D1(t, q, d1);
  const Eigen::Vector2d off = p - E2(q);
  if (off.norm() <= dom.on_tolerance) return UvState::in;  // on the boundary
  const double end_gap = 1e-9 * (hi - lo);
  if (t <= lo + end_gap || t >= hi - end_gap) return UvState::unknown;  // at a corner
  const double side = d1.X() * off.y() - d1.Y() * off.x();
  if (side == 0) return UvState::unknown;
  return ((side > 0) == c.material_left) ? UvState::in : UvState::out;
}

}  // namespace

}  // namespace curvemesh::cad_detail
