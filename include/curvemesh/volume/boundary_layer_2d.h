// Boundary layers of a 2D domain (a planar face): quadrilateral layers along chosen CAD edges,
// split into triangles, and the rest of the domain triangulated against the top layer.
//
// Method. The layered edges' mesh segments are oriented with the domain on their left and chained
// into closed loops. Each loop vertex gets a column of `layers` nodes along the bisector of its two
// segments' inward normals (heights scaled by 1 / cos(half the turn), so that each layer keeps its
// height off both segments); where the wall turns away from the domain by more than 40 degrees
// (an airfoil's trailing edge) the vertex gets a fan of columns instead, 20 degrees apart, whose
// first layer is a fan of triangles. Quadrilaterals between neighbouring columns are split by
// split_quad (the diagonal through the smallest index). The core keeps the surface mesh's
// interior vertices farther than the layer thickness plus half their local size from the wall and
// gets a constrained Delaunay triangulation (CGAL) of them, the top layer's nodes and the edges
// without layers. Pure mesh math: putting the new nodes' parameters onto the CAD face is the caller's.
#pragma once

#include <vector>

#include "curvemesh/core/log.h"
#include "curvemesh/core/mesh.h"
#include "curvemesh/volume/boundary_layer.h"

namespace curvemesh {

struct PlanarLayer {
  /// The whole domain: kept surface vertices first (in the surface's order), then the column nodes;
  /// triangles counter-clockwise about the plane's normal, layer triangles first; the surface's
  /// curve segments (renumbered). Column nodes: dim 2 on the face, param 0 (the caller sets it).
  SurfaceMesh mesh;
  Tags triangle_layer;                 // per triangle: 1..layers in the layer, 0 in the core
  std::vector<int> edges;              // the layered CAD edges
  std::vector<double> heights;         // per layer of a full column
  std::vector<int> column_base;        // per column, its wall vertex in `mesh`
  Eigen::MatrixXi column_nodes;        // #C by layers: node of layer k + 1 in `mesh`
  std::vector<char> column_in_fan;     // per column: one of several at a sharp wall corner
  int layer_triangles = 0, core_triangles = 0, fans = 0;
};

/// Grows the layers of `options` (options.faces: the CAD edge ids that get layers) into the one
/// face of the planar `surface` (unit normal `normal`). Throws Error(volume, usage) for bad options,
/// an edge between two faces, a domain of several faces, or layered edges that do not form closed
/// loops; Error(volume, meshing) when a layer triangle folds or the top layer crosses an edge
/// without layers. Deterministic.
PlanarLayer planar_boundary_layer(const SurfaceMesh& surface, const Eigen::Vector3d& normal,
                                  const BoundaryLayerOptions& options, const Log& log);

}  // namespace curvemesh
