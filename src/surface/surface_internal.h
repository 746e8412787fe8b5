// Internal pieces of the surface mesher (not part of the public API).
//
// Data flow: discretise_edges (one polyline per CAD edge, shared by its faces)
//   -> per face: FaceGeometry + FaceSize, face_start_mesh (uv constrained Delaunay),
//      remesh_face (3D isotropic remeshing with every vertex anchored at its (u,v))
//   -> assembly in mesh_surface.cpp.
#pragma once

#include <BRepAdaptor_Surface.hxx>
#include <BRepLProp_SLProps.hxx>
#include <TopoDS_Face.hxx>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstdint>
#include <unordered_set>
#include <utility>
#include <limits>
#include <memory>
#include <vector>

#include "cad/occt_model.h"
#include "curvemesh/surface/surface.h"

namespace curvemesh::surface_detail {

/// Each solid's boundary triangles (index = solid id, 0 unused): t + 1 for triangle t oriented out
/// of the solid, -(t + 1) where the solid is the second of its face's solids (an interface, flipped).
std::vector<std::vector<int>> solid_shells(const SurfaceMesh& s, const OcctModel& m);

/// Resolved sizing parameters (all > 0, model units).
struct SizeParams {
  double size = 1;
  double min_size = 0.05;
  double gradation = 0.35;
  int segments_per_circle = 8;
  std::vector<SizePoint> points;  // SurfaceOptions::size_points
  Deadline deadline;              // SurfaceOptions::deadline
  /// min over the size points of h + gradation * |x - point| (+inf without points).
  double point_size(const Eigen::Vector3d& x) const {
    double h = std::numeric_limits<double>::infinity();
    for (const SizePoint& s : points) h = std::min(h, s.h + gradation * (x - s.x).norm());
    return h;
  }
};

SizeParams resolve_size_params(const SurfaceOptions& options);

/// Local size from a curvature kappa >= 0: clamp(2*pi/(N*kappa), min_size, size).
double curvature_size(double kappa, const SizeParams& p);

/// Evaluation of one face's surface (location included). Not thread-safe: one per thread.
class FaceGeometry {
 public:
  explicit FaceGeometry(const TopoDS_Face& face);
  Eigen::Vector3d point(const Eigen::Vector2d& uv) const;
  /// Point and first derivatives.
  void d1(const Eigen::Vector2d& uv, Eigen::Vector3d& p, Eigen::Vector3d& su, Eigen::Vector3d& sv) const;
  /// max(|k1|, |k2|) at uv; 0 for planes and where curvature is undefined.
  double max_curvature(const Eigen::Vector2d& uv) const;
  /// Foot of `target` on the (untrimmed, unbounded) surface, searched from `uv`: cad's
  /// newton_foot (src/cad/surface_newton.h): 4 Gauss-Newton steps at most.
  Eigen::Vector2d project(const Eigen::Vector3d& target, const Eigen::Vector2d& uv) const;

  const TopoDS_Face& face() const { return face_; }
  /// Scale factors making (u*su, v*sv) roughly isometric (mean |S_u|, |S_v| over the uv box).
  Eigen::Vector2d scale;
  Eigen::Vector4d uv_box;  // umin, umax, vmin, vmax
  bool planar = false;

 private:
  TopoDS_Face face_;
  BRepAdaptor_Surface surf_;
  mutable std::unique_ptr<BRepLProp_SLProps> props_;
};

/// The discretisation of one CAD edge: nodes at increasing curve parameters t (first and last
/// are the edge's CAD vertices). A degenerated edge (pole) has two nodes on the same vertex.
struct EdgeMesh {
  std::vector<double> t;
  std::vector<int> global;        // global vertex ids of the nodes
  std::vector<double> h;          // local mesh size at the nodes
  bool degenerated = false;
};

/// Global vertex table built with the edges: CAD vertex k (1-based) is global vertex k-1,
/// then the interior nodes of every edge in edge-id order.
struct GlobalVertices {
  std::vector<Eigen::Vector3d> x;
  std::vector<int> dim, entity;
  std::vector<Eigen::Vector2d> param;
  int add(const Eigen::Vector3d& p, int d, int e, const Eigen::Vector2d& prm) {
    x.push_back(p); dim.push_back(d); entity.push_back(e); param.push_back(prm);
    return int(x.size()) - 1;
  }
};

/// Discretises every CAD edge (index = edge id - 1) with sizes from the options, the curvature of
/// the curve and of its faces, and grading from short edges at its vertices.
/// Optional per-edge caps on the size: (curve parameter t, h) samples sorted by t, interpolated
/// linearly (index = edge id - 1; an empty list means no cap).
using EdgeCaps = std::vector<std::vector<std::pair<double, double>>>;
/// `factors` (optional, index = edge id - 1) scale the size of single edges (< 1 refines them).
std::vector<EdgeMesh> discretise_edges(const OcctModel& model, const SizeParams& p, GlobalVertices& g,
                                       const EdgeCaps* caps = nullptr, const std::vector<double>* factors = nullptr);

/// Thin-face caps: at every edge node, 1.5 x the distance across the face to a facing part of
/// its boundary (another edge, seen roughly at right angles), so that narrow strips get edges
/// short enough for well-shaped triangles across them. Lists every capped edge; returns an
/// empty vector when no node is much coarser than its cap (nothing to re-discretise).
EdgeCaps thin_face_caps(const OcctModel& model, const std::vector<EdgeMesh>& edges, const GlobalVertices& g,
                        const SizeParams& p);

/// Mesh size inside one face: min(size, curvature size, min over boundary nodes b of
/// h_b + gradation * |x - x_b|).
class FaceSize {
 public:
  FaceSize(const FaceGeometry& geom, const SizeParams& p) : geom_(geom), p_(p) {}
  void add_source(const Eigen::Vector3d& x, double h) { sources_.push_back({x, h}); }
  void finalize();  // sorts sources by h
  double operator()(const Eigen::Vector2d& uv, const Eigen::Vector3d& x) const;
  const SizeParams& params() const { return p_; }

 private:
  struct Source { Eigen::Vector3d x; double h; };
  const FaceGeometry& geom_;
  SizeParams p_;
  std::vector<Source> sources_;
};

/// A triangulation of one face in its (u,v) domain (triangles counter-clockwise in uv).
/// Boundary vertices carry their global id; face-interior vertices have global = -1.
struct FaceMesh {
  std::vector<Eigen::Vector2d> uv;
  std::vector<Eigen::Vector3d> x;
  std::vector<double> h;
  std::vector<int> global;
  std::vector<std::array<int, 3>> tris;
  int add(const Eigen::Vector2d& q, const Eigen::Vector3d& p, double size, int gid) {
    uv.push_back(q); x.push_back(p); h.push_back(size); global.push_back(gid);
    return int(uv.size()) - 1;
  }
};

/// Thrown by face_start_mesh when the polylines of some edges cross in the face's (u,v) domain
/// (too coarse for the face's curvature in uv): refine those edges and mesh again.
struct CrossingEdges {
  int face = 0;
  std::vector<int> edges;  // CAD edge ids with a crossing segment
};

/// Start triangulation of face `face_id`: boundary nodes from `edges`, constrained Delaunay in
/// scaled (u,v), interior points added until 3D edges are below ~1.5 h. Also fills the size
/// sources of `size` with the boundary nodes. Throws Error(surface, meshing) naming the face.
FaceMesh face_start_mesh(const OcctModel& model, int face_id, const FaceGeometry& geom,
                         const std::vector<EdgeMesh>& edges, const GlobalVertices& g, FaceSize& size);

/// Global vertex pairs joined by a CAD-edge segment (key = segment_key(a, b)).
using SegmentSet = std::unordered_set<std::uint64_t>;
inline std::uint64_t segment_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
}

/// Isotropic remeshing of a face mesh in place (boundary fixed; vertices stay at S(uv)).
/// New edges never join two global vertices of `segments` nor two copies of one vertex.
void remesh_face(FaceMesh& mesh, const FaceGeometry& geom, const FaceSize& size,
                 const SegmentSet& segments, int iterations);

/// Length of the surface curve S(segment ab in uv), approximated through the uv midpoint.
double surface_edge_length(const FaceGeometry& geom, const FaceMesh& m, int a, int b);

/// False when the chord a-b is a poor image of its (u,v) segment (the surface curve is > 8% longer,
/// e.g. an edge wrapping around a pole): such edges make 3D triangles overlap.
bool straight_edge(const FaceGeometry& geom, const FaceMesh& m, int a, int b);

/// The 3D triangle's angles (radians) at a, b and c; 0 at a corner with a zero-length edge.
std::array<double, 3> corner_angles(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

/// Smallest angle (radians) of the 3D triangle.
double min_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace curvemesh::surface_detail
