// The OpenCASCADE side of a CadModel, private to cad; the surface module (which meshes OCCT faces)
// and tests include it too. No public header includes it.
#pragma once

#include <BRepTopAdaptor_FClass2d.hxx>
#include <Bnd_Box.hxx>
#include <Geom2d_Curve.hxx>
#include <Geom_Curve.hxx>
#include <Geom_Surface.hxx>
#include <TopAbs_Orientation.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS_Shape.hxx>
#include <gp_Pnt.hxx>
#include <gp_Vec.hxx>
#include <gp_XYZ.hxx>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "cad/faults.h"
#include "curvemesh/cad/cad.h"

namespace curvemesh {

/// OCCT <-> Eigen points and vectors.
inline Eigen::Vector3d to_eigen(const gp_XYZ& p) { return {p.X(), p.Y(), p.Z()}; }
inline Eigen::Vector3d to_eigen(const gp_Pnt& p) { return to_eigen(p.XYZ()); }
inline Eigen::Vector3d to_eigen(const gp_Vec& v) { return to_eigen(v.XYZ()); }
inline gp_Pnt to_occt(const Eigen::Vector3d& p) { return gp_Pnt(p.x(), p.y(), p.z()); }
/// An OCCT box (Bnd_Box::Get, gaps included) as an Eigen one; empty when void.
inline Eigen::AlignedBox3d to_eigen(const Bnd_Box& box) {
  if (box.IsVoid()) return Eigen::AlignedBox3d();
  double x0, y0, z0, x1, y1, z1;
  box.Get(x0, y0, z0, x1, y1, z1);
  return Eigen::AlignedBox3d(Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1));
}

namespace cad_detail {
struct UvDomain;  // polygonised trimming loops (src/cad/uv_domain.h)
}

/// Per-face query data, built once by make_cad_model and only read afterwards.
struct OcctFaceData {
  Handle(Geom_Surface) surface;                 // BRep_Tool::Surface (location applied)
  TopAbs_Orientation orientation = TopAbs_FORWARD;  // of the face in solid face_solids[0]
  double u0 = 0, u1 = 0, v0 = 0, v1 = 0;        // BRepTools::UVBounds of the face
  double u_period = 0, v_period = 0;            // > 0 when the surface is periodic in u / v
  std::shared_ptr<BRepTopAdaptor_FClass2d> classifier;  // trimmed-domain test (const use only)
  std::shared_ptr<const cad_detail::UvDomain> domain;   // fast trimmed-domain test used by queries
  Eigen::Matrix<double, Eigen::Dynamic, 2> seed_uv;     // #seeds x 2, samples inside the face
  Eigen::Matrix<double, Eigen::Dynamic, 3> seed_xyz;    // #seeds x 3, their surface points
  std::vector<int> edges;                       // ids of the edges bounding the face
  /// Non-null when evaluating `surface` mutates shared OCCT caches (offset, revolution,
  /// extrusion surfaces hold adaptors): queries on such faces are serialised on it.
  std::shared_ptr<std::mutex> lock;
};

/// Per-edge query data.
struct OcctEdgeData {
  Handle(Geom_Curve) curve;                     // null for a degenerate edge (location applied)
  double t0 = 0, t1 = 0;                        // BRep_Tool::Range
  double period = 0;                            // > 0 when the curve is periodic and the edge closed
  Eigen::Matrix<double, Eigen::Dynamic, 3> seed_xyz;  // samples at t0 + (t1-t0) i/(n-1)
  Eigen::AlignedBox3d box;                      // contains the whole edge (samples + sag margin)
  std::shared_ptr<std::mutex> lock;             // as OcctFaceData::lock, for offset curves
};

struct OcctModel {
  TopoDS_Shape shape;                          // compound of the final solids
  TopTools_IndexedMapOfShape solids;           // TopExp::MapShapes(shape, TopAbs_SOLID)
  TopTools_IndexedMapOfShape faces;            // TopAbs_FACE
  TopTools_IndexedMapOfShape edges;            // TopAbs_EDGE
  TopTools_IndexedMapOfShape vertices;         // TopAbs_VERTEX
  std::vector<std::vector<int>> face_solids;   // [face-1] -> solid ids that the face bounds

  // Query caches (built by make_cad_model, read-only afterwards).
  std::vector<OcctFaceData> face_data;         // [face-1]
  std::vector<OcctEdgeData> edge_data;         // [edge-1]
  /// (edge, face) -> pcurves of the edge on the face: [0] with the edge FORWARD, [1] REVERSED
  /// (they differ only for a seam edge). Face taken FORWARD.
  std::map<std::pair<int, int>, std::array<Handle(Geom2d_Curve), 2>> pcurves;
  double diagonal = 0;                         // bbox diagonal (tolerance scale)
  /// OCCT's fault handlers stay installed while a model lives, for the queries and the surface
  /// mesher's OCCT calls on any thread (src/cad/faults.h).
  cad_detail::OcctFaultHandlers fault_handlers;
};

/// Builds a CadModel from an in-memory shape that is already made of closed solids
/// (the shape is fused when options.fuse_solids and it has several solids).
/// Used by load_cad after reading and healing, and by tests that build shapes directly.
/// `info_seed` supplies path, format and units; counts, bbox and volume are computed.
CadModel make_cad_model(const TopoDS_Shape& solids, const CadInfo& info_seed,
                        const CadOptions& options);

/// Axis-aligned bounding box of `shape` (BRepBndLib::AddOptimal, without the tolerances); empty
/// when the shape has no extent.
Eigen::AlignedBox3d shape_box(const TopoDS_Shape& shape);

/// Runs the general fuse (BRepAlgoAPI_BuilderAlgo) on the solids of `shape` so that touching
/// solids share their interface faces. Returns a compound of solids. Throws Error(cad, input).
/// `parallel`: OCCT's own parallel loops (the result is the same).
TopoDS_Shape fuse_solids(const TopoDS_Shape& shape, bool parallel);

}  // namespace curvemesh
