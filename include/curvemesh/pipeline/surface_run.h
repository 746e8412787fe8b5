// pipeline/surface_run: curved P2 triangle meshes (core/tri_mesh.h) of surfaces and 2D domains.
//   cad (load_cad with CadOptions::surface_only: open shells, sheets and closed models alike)
//   -> surface (mesh_surface) -> mid-nodes on the CAD (curving/targets.h)
//   -> surface: certify by the normal Jacobian, fix the triangles it does not certify
//      2D:      the elasticity loop in the plane (curving/planar.h), or boundary-only
//   -> certification and distance of every node to its CAD entity.
// Validity: the 6 Bézier coefficients of det[∂x/∂ξ1, ∂x/∂ξ2, n] with n the unit normal of the
// straight triangle (its corners, oriented along the CAD face's normal). With that fixed n the
// normal Jacobian is a quadratic polynomial, so the coefficients bound it exactly: all > 0 means the
// curved triangle projects one-to-one onto the straight triangle's plane (no fold) with the CAD's
// orientation. In 2D, n is the plane's normal and this is det J itself.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/log.h"
#include "curvemesh/core/tri_mesh.h"
#include "curvemesh/curving/planar.h"
#include "curvemesh/io/units.h"
#include "curvemesh/pipeline/pipeline.h"
#include "curvemesh/surface/surface.h"
#include "curvemesh/volume/boundary_layer_2d.h"

namespace curvemesh {

enum class TriangleMode { surface, planar };

/// Whether every face of `cad` is planar and they all lie in one plane (within 1e-9 x diagonal;
/// opposite normals count as the same plane); its normal (that of face 1) in *normal.
bool coplanar_faces(const CadModel& cad, Eigen::Vector3d* normal = nullptr);

struct TriangleCertification {
  int valid = 0, invalid = 0;
  double min_ratio = 0;  // smallest coefficient over the straight value (twice the area), over the mesh
  int worst = -1;        // its triangle
};

/// A 2D boundary layer (--bl-faces with CAD edge ids) and how well the curved mesh kept it. Per
/// column on a CAD edge (not at a CAD vertex, not in a fan): the angle of its first edge to the
/// CAD edge's in-plane normal at its wall node, straight and curved (the P2 edge's tangent at the
/// wall), and per layer |curved length / straight length - 1| of the column's edge (P2 arc length).
struct PlanarLayerReport {
  std::vector<int> edges;
  int layers = 0, group = 0;
  double first_height = 0, thickness = 0, growth = 1;  // model units
  int columns = 0, fans = 0, measured_columns = 0, layer_triangles = 0, core_triangles = 0;
  double min_first_aspect = 0, median_first_aspect = 0;  // wall segment length over first height
  double straight_angle_median_deg = 0, straight_angle_max_deg = 0;
  double angle_median_deg = 0, angle_p95_deg = 0, angle_max_deg = 0;
  std::vector<double> thickness_change_median, thickness_change_max;  // per layer
};

struct SurfaceRunResult {
  CadModel cad;
  TriangleMode mode = TriangleMode::surface;
  io::MeshUnit mesh_unit;
  double size = 0;
  SurfaceMesh surface;
  QuadraticTriMesh mesh;
  /// Mid-nodes on the CAD as computed, before any fix or loop: the boundary-only mesh.
  TriangleCertification boundary_only;
  /// Surface: mid-nodes moved back toward the straight midpoint along the CAD (still on it), and
  /// those left at the straight midpoint (off the CAD) because no point along the way certified.
  int moved_back_nodes = 0;
  int straight_nodes = 0;  // 2D: the prescribed nodes the loop left short of the CAD
  bool allow_partial = false;  // options.curving.allow_partial: nodes off the CAD are no error
  std::optional<PlanarCurvingReport> planar;  // 2D with --curve elastic
  std::optional<PlanarLayer> layer;           // 2D with --bl-faces (its mesh is `surface`)
  std::optional<PlanarLayerReport> layer_report;
  TriangleCertification certification;
  double max_node_distance = 0;  // largest distance of a node to its CAD entity (model units)
  double max_node_distance_rel = 0;
  double seconds_cad = 0, seconds_surface = 0, seconds_curving = 0, seconds_quality = 0, seconds_total = 0;
};

/// The whole job. options.cad.surface_only is set; `mode` planar needs coplanar faces (else
/// Error(cad, input)). Throws as run_pipeline's stages do; an uncertified result is returned (see
/// triangle_certification_error).
SurfaceRunResult run_triangle_pipeline(const PipelineOptions& options, TriangleMode mode, const Log& log);

/// Error(quality, curving) when some triangle is not certified valid; Error(curving, curving) when
/// nodes are left off the CAD (straight_nodes) without allow_partial.
std::optional<Error> triangle_certification_error(const SurfaceRunResult& result);

/// The report (as report_json's layout where it applies): "mode", cad, mesh counts, curving, quality.
nlohmann::json triangle_report_json(const SurfaceRunResult& result, const std::string& output);

}  // namespace curvemesh
