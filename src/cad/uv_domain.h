// Internal to the cad module: a fast test of whether a uv point lies on a trimmed face.
//
// BRepTopAdaptor_FClass2d falls back to an exact (and ~1 ms) classifier for every point within
// its polygon's sag of the boundary, i.e. for most points the mesher projects near CAD edges.
// UvDomain keeps the boundary pcurves as polygons with a per-segment error band; points clearly
// away from the band are classified by ray casting, points in the band by the side of the true
// pcurve at their nearest boundary point. Only near-corner points stay undecided.
// A uniform grid over the segments (UvGrid) limits both tests to the segments that can matter
// for a point: those spanning its row (ray crossings) and those whose band reaches its cell.
#pragma once

#include <Geom2d_Curve.hxx>
#include <TopoDS_Face.hxx>

#include <Eigen/Core>
#include <vector>

namespace curvemesh::cad_detail {

struct UvCurve {
  Handle(Geom2d_Curve) curve;
  double t0 = 0, t1 = 0;
  bool material_left = true;  // the face lies left of the pcurve (increasing t)
};

struct UvSegment {
  Eigen::Vector2d a, b;
  double ta = 0, tb = 0;  // curve parameters of a and b
  double band = 0;        // the pcurve stays within `band` of the segment
  int curve = 0;          // index into UvDomain::curves; -1: a bridge closing a gap of the wire
};

enum class UvState { in, out, unknown };

/// Segment lists of a uniform nx by ny grid over the segments' band-enlarged boxes: row r lists
/// (ascending) every segment whose y range meets row r, cell (r, c) every segment whose
/// band-enlarged box meets it, with a margin for round-off. Empty (nx = 0) without segments.
struct UvGrid {
  double x0 = 0, y0 = 0, inv_w = 0, inv_h = 0;  // cell index = floor((x - x0) * inv_w), clamped
  int nx = 0, ny = 0;
  std::vector<int> row_start, row_items;    // CSR, ny rows
  std::vector<int> cell_start, cell_items;  // CSR, ny * nx cells, row-major
};

struct UvDomain {
  std::vector<UvCurve> curves;
  std::vector<UvSegment> segments;
  double on_tolerance = 0;  // uv distance under which a point counts as on the boundary
  UvGrid grid;              // built from `segments` by build_uv_domain
};

/// Builds the domain of `face` (taken FORWARD) from the pcurves of its wires.
UvDomain build_uv_domain(const TopoDS_Face& face);

/// The grid of `segments` (UvDomain::grid; build_uv_domain calls it).
UvGrid build_uv_grid(const std::vector<UvSegment>& segments);

/// in / out of the trimmed face, or unknown (near a corner) when the caller must decide otherwise.
/// Const and thread-safe when the pcurves are (see OcctEdgeData::lock; callers hold the face lock).
UvState classify_uv(const UvDomain& domain, const Eigen::Vector2d& uv);

/// The same test over all segments, without the grid (the reference the grid must reproduce).
UvState classify_uv_all_segments(const UvDomain& domain, const Eigen::Vector2d& uv);

}  // namespace curvemesh::cad_detail
