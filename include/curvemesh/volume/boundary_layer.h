// Volume stage, boundary layers: prism layers extruded from the surface mesh of chosen CAD faces,
// split into tets, and joined to TetGen's mesh of the core that the top layer bounds.
//
// Method. Each vertex of a layered face gets a column of `layers` nodes along its extrusion
// direction: the angle-weighted mean of the inward normals of its layered triangles, smoothed by a
// few Laplacian passes. Where a column starts on the boundary of a face without layers (a "side"
// face: the box wall a wing goes through), the direction is projected into that face's plane (two
// side faces: onto their common line), so that the layer's side quadrilaterals lie on the side face;
// that face's triangles at the column then start from the column's top node instead of its base.
// Columns shrink (all their heights scaled alike) where the ray ahead hits the surface (thin gaps,
// facing walls), where the direction leans far from a layered triangle's normal (sharp edges), where
// a side triangle would be squashed, and where a prism's tets would be flat or inverted; the side
// faces' own vertices just ahead of a column move along it first, to make room. Prisms are
// split by split_prism (global indices), so shared quadrilaterals are cut alike from both sides; the
// core gets TetGen (mesh_volume) against the top layer and the faces without layers.
// This module does not depend on OCCT: putting the side nodes onto their CAD face is the caller's.
#pragma once

#include <string>
#include <vector>

#include "curvemesh/core/log.h"
#include "curvemesh/core/mesh.h"
#include "curvemesh/volume/volume.h"

namespace curvemesh {

/// What layers to build. Lengths in model units.
struct BoundaryLayerOptions {
  std::vector<int> faces;     // CAD face ids (1-based) that get layers; empty = no layers
  int layers = 0;             // layers per column (0 = none)
  double first_height = 0;    // height of the first layer (or 0 when `thickness` is given)
  double thickness = 0;       // total height of a column, used when first_height is 0
  double growth = 1.2;        // ratio of consecutive layer heights (>= 1)
  int smoothing_passes = 5;   // Laplacian passes over the extrusion directions
  /// A column takes at most this share of the free distance ahead of it (a facing wall may grow its
  /// own layer toward it, and the core still needs room).
  double gap_share = 0.4;
  /// Shrinking stops here: a column is never lower than this share of the asked thickness; where
  /// that is not enough the job fails (Error(volume, meshing) naming the face).
  double min_scale = 0.02;
};

/// Heights of the layers of a full column (first_height x growth^k, or from the thickness).
std::vector<double> layer_heights(const BoundaryLayerOptions& options);

/// Error(volume, usage) unless layers is 1..1000, growth in [1, 10] and a height > 0 is given.
void check_layer_sizes(const BoundaryLayerOptions& options);

/// Where and why columns were lowered, per CAD face of their base vertex's triangles (a vertex on
/// several layered faces counts on the smallest id).
struct LayerShrink {
  int face = 0;
  int gap = 0, angle = 0, side = 0, flat = 0;  // columns lowered for each reason (a column may have several)
};

/// The layer region, before it is joined to the core.
struct BoundaryLayer {
  int layers = 0;
  std::vector<double> heights;       // per layer of a full column
  /// Nodes: the surface's vertices first (same order; moved_vertices moved), then for each column its nodes of layers
  /// 1..layers (column-major: column c, layer k at surface_vertices + c * layers + k - 1).
  Points nodes;
  std::vector<int> column_base;      // per column, its surface vertex (increasing)
  std::vector<int> column_of_vertex; // per surface vertex, its column or -1
  Eigen::MatrixXd direction;         // #C by 3, unit extrusion directions
  Eigen::VectorXd scale;             // #C, share of the asked thickness the column got (0, 1]
  /// Per column, where its nodes above the base lie: dim 3 (inside solid `entity`), 2 (on side face
  /// `entity`) or 1 (on the CAD edge `entity` shared by two side faces).
  Tags column_dim, column_entity;
  Tets tets;                         // the prisms' tets, positively oriented
  Tags tet_layer;                    // 1..layers
  Tags tet_region;                   // the solid of the layered face
  Tags tet_base_triangle;            // the surface triangle the tet's prism stands on
  /// The layer's boundary on the side faces (the split quadrilaterals), oriented out of the layer,
  /// tagged with their side face.
  Tris side_triangles;
  Tags side_face;
  /// Mesh edges of the columns lying on CAD edges (dim-1 columns), with their CAD edge.
  Segments column_segments;
  Tags column_curve;
  /// Surface vertices inside side faces moved ahead of the columns (their rows of `nodes` differ
  /// from the surface's; the caller puts them back onto their face), increasing.
  std::vector<int> moved_vertices;
  std::vector<LayerShrink> shrunk;   // faces where columns were lowered, increasing face id
  int side_columns = 0;              // columns on side faces (dim 1 or 2)
};

/// Extrudes the layers of `options` from `surface` (mesh_surface's output: closed, oriented out of
/// face_solids[f-1][0]). Throws Error(volume, usage) for bad options (a face id out of range, an
/// interface face, layers < 1, no height, growth < 1) and Error(volume, meshing) when a column meets
/// three side faces or a column cannot be made valid at min_scale. Deterministic.
BoundaryLayer extrude_boundary_layer(const SurfaceMesh& surface, const std::vector<std::vector<int>>& face_solids,
                                     const BoundaryLayerOptions& options, const Log& log);

/// The surface the core is meshed against: the top layer's triangles (tagged with their layered
/// face) and the other faces' triangles with each column's base replaced by its top node, on the
/// layer's nodes compacted to those it uses. `core_to_layer` maps its vertices to layer.nodes rows.
/// vertex_on is left for the caller (mesh_volume copies it).
SurfaceMesh core_surface(const SurfaceMesh& surface, const BoundaryLayer& layer, std::vector<int>* core_to_layer);

/// One tet mesh: the layer's tets and the core's (mesh_volume of core_surface), on the layer's nodes
/// then the core's interior vertices. Its boundary is the surface's layered triangles, the other
/// faces' moved triangles and the layer's side triangles, each with its CAD face; curve segments are
/// the surface's (their ends moved to the top node off the layered faces) and the columns'.
/// vertex_on: the surface's for its vertices; the columns' classification (column_dim/entity,
/// param 0: the caller projects them on the CAD) for the layer nodes; dim 3 for the core's.
/// `tet_layer` (optional) receives 1..layers for layer tets and 0 for core tets.
/// Throws Error(volume, meshing) when the result is not conforming (a face of three tets, or a
/// boundary face that is none of those above).
TetMesh join_layer_and_core(const SurfaceMesh& surface, const BoundaryLayer& layer, const TetMesh& core,
                            const std::vector<int>& core_to_layer, Tags* tet_layer);

}  // namespace curvemesh
