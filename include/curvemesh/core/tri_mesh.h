// A curved P2 triangle mesh: the output of --surface-only (a surface in 3D) and of 2D planar
// domains. Plain data shared by both modes and by its writers (io/tri_mesh_write.h).
#pragma once

#include <Eigen/Core>

#include "curvemesh/core/mesh.h"

namespace curvemesh {

using Lines3 = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;  // #S by 3: ends 0, 1, then the mid-node

/// Node order per triangle as in core/mesh.h (Gmsh's): corners 0..2, then 3=(0,1) 4=(1,2) 5=(2,0).
/// Triangles are oriented along their CAD face's normal (face_normal); a 2D domain's along +n of
/// its plane. The corner nodes are the first nodes.
struct QuadraticTriMesh {
  Points nodes;          // #N by 3, Lagrange points
  Tris6 triangles;       // #F by 6
  Tags triangle_face;    // #F, CAD face id
  Lines3 lines;          // #S by 3, the P2 mesh edges on CAD edges (boundary curves)
  Tags line_curve;       // #S, CAD edge id
  Tags node_dim;         // #N: 0 CAD vertex, 1 CAD edge, 2 CAD face
  Tags node_entity;      // #N, 1-based CAD id of that dimension
  Params node_param;     // #N by 2: t (dim 1) or (u, v) (dim 2); unused for dim 0
  /// 2D domain: every node lies in one plane (written as plane elements: CPE6 / CPS6 in .inp).
  bool planar = false;
  /// A 2D boundary layer: per triangle 1..layers in the layer, 0 elsewhere (empty: no layer). The
  /// layer's triangles are written in the group `layer_group` named "boundary_layer", not their face's.
  Tags triangle_layer;
  int layer_group = 0;
};

/// The group triangle f is written in: layer_group for a boundary-layer triangle, else its CAD face.
inline int written_group(const QuadraticTriMesh& m, Eigen::Index f) {
  return m.triangle_layer.size() == m.triangles.rows() && m.triangle_layer(f) > 0 ? m.layer_group : m.triangle_face(f);
}

}  // namespace curvemesh
