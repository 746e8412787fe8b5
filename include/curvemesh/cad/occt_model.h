// The OpenCASCADE side of a CadModel. Only the cad and surface modules (and their tests) include this.
#pragma once

#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS_Shape.hxx>

#include <array>
#include <string>
#include <vector>

#include "curvemesh/cad/cad.h"

namespace curvemesh {

struct OcctModel {
  TopoDS_Shape shape;                          // compound of the final solids
  TopTools_IndexedMapOfShape solids;           // TopExp::MapShapes(shape, TopAbs_SOLID)
  TopTools_IndexedMapOfShape faces;            // TopAbs_FACE
  TopTools_IndexedMapOfShape edges;            // TopAbs_EDGE
  TopTools_IndexedMapOfShape vertices;         // TopAbs_VERTEX
  std::vector<std::vector<int>> face_solids;   // [face-1] -> solid ids that the face bounds
};

/// Builds a CadModel from an in-memory shape that is already made of closed solids
/// (the shape is fused when options.fuse_solids and it has several solids).
/// Used by load_cad after reading and healing, and by tests that build shapes directly.
/// `info_seed` supplies path, format and units; counts, bbox and volume are computed.
CadModel make_cad_model(const TopoDS_Shape& solids, const CadInfo& info_seed,
                        const CadOptions& options);

}  // namespace curvemesh
