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

}  // namespace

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
  return dom;
}

UvState classify_uv(const UvDomain& dom, const Eigen::Vector2d& p) {
  bool inside = false;
  int nearest = -1;
  double nearest_d = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < dom.segments.size(); ++k) {
    const UvSegment& s = dom.segments[k];
    // Even-odd crossings of the ray from p towards +u.
    if ((s.a.y() > p.y()) != (s.b.y() > p.y())) {
      const double x = s.a.x() + (p.y() - s.a.y()) * (s.b.x() - s.a.x()) / (s.b.y() - s.a.y());
      if (x > p.x()) inside = !inside;
    }
    const double d = point_segment_distance(p, s.a, s.b);
    if (d <= s.band && d < nearest_d) {
      nearest_d = d;
      nearest = static_cast<int>(k);
    }
  }
  if (nearest < 0) return inside ? UvState::in : UvState::out;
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

}  // namespace curvemesh::cad_detail
