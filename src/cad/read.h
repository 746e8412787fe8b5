// Internal to the cad module: reading STEP/IGES files and closing faces into solids.
#pragma once

#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>

#include <string>
#include <vector>

#include "curvemesh/cad/cad.h"

namespace curvemesh::cad_detail {

/// What read_cad_file found: the transferred shape and the file's length unit.
struct ReadResult {
  TopoDS_Shape shape;
  std::string format;        // "step" or "iges"
  std::string units;         // e.g. "mm", "in", "m"
  double unit_in_meters = 1e-3;
  double uncertainty = 0;    // STEP's UNCERTAINTY_MEASURE_WITH_UNIT (largest), file units; 0: none
};

/// Reads a STEP or IGES file in its own length unit (no rescaling). Throws Error(cad, input).
ReadResult read_cad_file(const std::string& path, const Log& log);

/// What close_into_solids produced.
struct ClosedShape {
  TopoDS_Shape solids;       // compound of positively oriented solids (may hold none)
  TopoDS_Shape surfaces;     // compound of the file's solids and of every sewn face (closed or open shells)
  int free_edges = 0;        // after sewing the faces that were not in a solid
  int open_faces = 0;        // faces left out of every solid
  bool sewn = false;         // some solids were made by sewing
  double sew_tolerance = 0;  // absolute tolerance kept, model units
  int tolerances_tried = 0;  // sewings run
};

/// A file's own uncertainty is taken as a sewing tolerance up to this share of the diagonal.
constexpr double kMaxFileSewToleranceRel = 1e-3;

/// The sewing tolerances (absolute) close_into_solids tries, in order: sew_tolerance_rel x diagonal,
/// then, with options.sew_retries, x10 each up to the bound max(max_sew_tolerance_rel x diagonal,
/// min(file_uncertainty, kMaxFileSewToleranceRel x diagonal)), the bound itself last.
std::vector<double> sew_tolerances_to_try(const CadOptions& options, double diagonal, double file_uncertainty);

/// Heals `shape` (ShapeFix_Shape), keeps its solids, sews the faces that are in no solid and makes
/// solids of the closed shells, at the first of sew_tolerances_to_try that closes them all.
ClosedShape close_into_solids(const TopoDS_Shape& shape, const CadOptions& options, double file_uncertainty,
                              const Log& log);

/// Bounding box and shortest non-degenerate edge of a shape (the figures of the scale check).
struct ScaleFacts {
  Eigen::Vector3d bbox_min = Eigen::Vector3d::Zero(), bbox_max = Eigen::Vector3d::Zero();
  double min_edge_length = 0;  // 0 when no edge is longer than 1e-10
};
ScaleFacts measure_scale(const TopoDS_Shape& shape);

/// Number of non-degenerate, non-seam edges of `shape` that bound exactly one face.
int count_free_edges(const TopoDS_Shape& shape);

/// Largest distance between the pcurve of `edge` on `face`, mapped onto the surface, and the edge's
/// 3D curve at the same parameters (1001, evenly spread over the edge; sewn edges are
/// SameParameter); -1 when either curve is missing.
double pcurve_deviation(const TopoDS_Edge& edge, const TopoDS_Face& face);

/// Every (non-seam) pcurve of `shape` that strays from its 3D curve by more than 10 x the edge's
/// tolerance (or `sew_tolerance` when larger) is projected again from the 3D curve, and the
/// projection kept when it strays at most half as far (in place). Returns how many were replaced.
/// Run on sewing's result: sewing approximates the pcurves of the edges it merges.
int reproject_stray_pcurves(const TopoDS_Shape& shape, double sew_tolerance);

}  // namespace curvemesh::cad_detail
