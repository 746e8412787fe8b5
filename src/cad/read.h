// Internal to the cad module: reading STEP/IGES files and closing faces into solids.
#pragma once

#include <TopoDS_Shape.hxx>

#include <string>

#include "curvemesh/cad/cad.h"

namespace curvemesh::cad_detail {

/// What read_cad_file found: the transferred shape and the file's length unit.
struct ReadResult {
  TopoDS_Shape shape;
  std::string format;        // "step" or "iges"
  std::string units;         // e.g. "mm", "in", "m"
  double unit_in_meters = 1e-3;
};

/// Reads a STEP or IGES file in its own length unit (no rescaling). Throws Error(cad, input).
ReadResult read_cad_file(const std::string& path, const Log& log);

/// What close_into_solids produced.
struct ClosedShape {
  TopoDS_Shape solids;       // compound of positively oriented solids (may hold none)
  int free_edges = 0;        // after sewing the faces that were not in a solid
  int open_faces = 0;        // faces left out of every solid
  bool sewn = false;         // some solids were made by sewing
  double sew_tolerance = 0;  // absolute tolerance used, model units
};

/// Heals `shape` (ShapeFix_Shape), keeps its solids, sews the faces that are in no solid at
/// sew_tolerance_rel * bbox diagonal and makes solids of the closed shells.
ClosedShape close_into_solids(const TopoDS_Shape& shape, double sew_tolerance_rel, const Log& log);

/// Number of non-degenerate, non-seam edges of `shape` that bound exactly one face.
int count_free_edges(const TopoDS_Shape& shape);

}  // namespace curvemesh::cad_detail
