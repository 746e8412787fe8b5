// curving/control_net: the quadratic Bézier control net of a linear tet mesh (pure mesh math, no CAD).
//
// A P2 element has one node per mesh edge. The control net's nodes are the linear vertices
// (indices 0..#V-1) followed by one control point per unique mesh edge (index #V + edge id).
// Each P2 tet is split into the 8 linear sub-tets of its control net and each boundary triangle
// into its 4 sub-triangles (paper, section 3: the curved element lies in the convex hull of its
// control points, so a valid control sub-mesh gives non-overlapping curved elements).
#pragma once

#include <Eigen/Core>

#include "curvemesh/bezier/bezier.h"
#include "curvemesh/core/geometry.h"
#include "curvemesh/core/mesh.h"

namespace curvemesh {

/// Unique edges of a tet mesh, numbered deterministically: sorted lexicographically by
/// (min vertex, max vertex).
struct MeshEdges {
  Segments edges;                                          // #E by 2, edges(e,0) < edges(e,1)
  Eigen::Matrix<int, Eigen::Dynamic, 6, Eigen::RowMajor> tet_edges;  // #T by 6, local order kTetEdge
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> tri_edges;  // #F by 3, local order kTriEdge
};

/// Unique edges of `tets`; `tris` (boundary triangles) must use edges of `tets`
/// (throws Error(Stage::curving) otherwise). O(#T log #T). Without tets: the edges of `tris` (a
/// surface or 2D triangle mesh), numbered the same way.
MeshEdges mesh_edges(const Tets& tets, const Tris& tris);

/// Index of edge (a, b) (any order) in `edges` (sorted as produced by mesh_edges), or -1.
int find_edge(const Segments& edges, int a, int b);


/// Whole-array versions. `nodes` is #V+#E by 3 (vertices, then one node per edge); the vertex
/// rows are copied, the edge rows converted. Inputs and outputs use the same layout.
Points bezier_from_lagrange(const Points& lagrange_nodes, const Segments& edges);
Points lagrange_from_bezier(const Points& control_points, const Segments& edges);

/// The control sub-mesh of a P2 mesh.
struct ControlNet {
  int num_vertices = 0;        // #V; node #V + e is the control point of edge e
  MeshEdges edges;
  Tets10 tet_nodes;            // #T by 10, control-net node ids in the internal (Gmsh) P2 order
  Tris6 tri_nodes;             // #F by 6, same for the boundary triangles
  Tets sub_tets;               // 8#T by 4, rows 8t..8t+7 belong to tet t, all positively oriented
  Tris sub_tris;               // 4#F by 3, rows 4f..4f+3 belong to triangle f, same orientation
  int num_nodes() const { return num_vertices + static_cast<int>(edges.edges.rows()); }
};

/// Straight control points of a linear mesh: the vertices, then the edge midpoints (#V+#E by 3).
Points straight_control_points(const Points& vertices, const Segments& edges);

/// Builds the control net of `mesh`. The inner octahedron of each tet is cut along its shortest
/// diagonal, measured on `control_points` (#V+#E by 3; pass straight_control_points for a linear
/// mesh). The connectivity is then fixed for the whole curving process. Threads as in
/// core/parallel.h (0: all cores); the net does not depend on them.
ControlNet build_control_net(const TetMesh& mesh, const Points& control_points, int threads = 0);
ControlNet build_control_net(const TetMesh& mesh, int threads = 0);  // straight control points

/// Local sub-tets of a 10-node element (node order as in mesh.h): 4 corner tets, then the
/// octahedron cut along diagonal `diagonal` (0: nodes 4-8, 1: nodes 5-7, 2: nodes 6-9).
/// Every sub-tet is positively oriented for a positively oriented straight tet.
Eigen::Matrix<int, 8, 4, Eigen::RowMajor> local_sub_tets(int diagonal);
/// Local sub-triangles of a 6-node triangle: 3 corner triangles then the middle one.
Eigen::Matrix<int, 4, 3, Eigen::RowMajor> local_sub_tris();

}  // namespace curvemesh
