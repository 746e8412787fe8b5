// Plain mesh data shared by every stage: Eigen arrays plus CAD tags.
//
// Conventions (all stages):
//  - Indices are 0-based into the arrays below; CAD ids are 1-based (TopExp::MapShapes order), 0 = none.
//  - Arrays are row-major, one row per entity, e.g. `#T by 4`.
//  - Tetrahedra are positively oriented: ((x1-x0) x (x2-x0)) . (x3-x0) > 0.
//  - Boundary triangles are oriented with their normal pointing out of the region they bound
//    (for an interface between two regions: out of the region with the smaller id).
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace curvemesh {

using Points = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;      // #V by 3
using Tris = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;           // #F by 3
using Tets = Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>;           // #T by 4
using Segments = Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>;       // #E by 2
using Tris6 = Eigen::Matrix<int, Eigen::Dynamic, 6, Eigen::RowMajor>;          // #F by 6
using Tets10 = Eigen::Matrix<int, Eigen::Dynamic, 10, Eigen::RowMajor>;        // #T by 10
using Params = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;      // #V by 2
using Tags = Eigen::VectorXi;                                                  // one int per row

/// Where a mesh vertex lives on the CAD model.
/// dim 0: on CAD vertex `entity`; dim 1: on CAD edge `entity` at curve parameter param(0);
/// dim 2: inside CAD face `entity` at surface parameters (param(0), param(1));
/// dim 3: inside solid (region) `entity`; param unused.
struct VertexClassification {
  Tags dim;        // #V
  Tags entity;     // #V, 1-based CAD id of that dimension
  Params param;    // #V by 2
};

/// A conforming triangulation of all CAD faces.
struct SurfaceMesh {
  Points vertices;                 // #V by 3, each exactly on its CAD entity
  Tris triangles;                  // #F by 3, oriented along the CAD face's outward normal
  Tags triangle_face;              // #F, CAD face id
  Segments curve_segments;         // #S by 2, mesh edges lying on CAD edges
  Tags segment_curve;              // #S, CAD edge id
  VertexClassification vertex_on;  // per vertex
};

/// A linear tetrahedral mesh whose boundary is a SurfaceMesh.
/// The first #V_surface vertices are the surface vertices, in the same order.
struct TetMesh {
  Points vertices;                 // #V by 3
  Tets tets;                       // #T by 4, positive orientation
  Tags tet_region;                 // #T, 1-based solid id
  Tris boundary_triangles;         // #F by 3 (all CAD faces, including interfaces between solids)
  Tags boundary_face;              // #F, CAD face id
  Segments curve_segments;         // #S by 2
  Tags segment_curve;              // #S, CAD edge id
  VertexClassification vertex_on;  // per vertex; interior vertices have dim 3
};

/// A quadratic (P2) tetrahedral mesh with Lagrange nodes.
/// Node order per element (the project's one internal convention, identical to Gmsh's, see
/// io/node_ordering.h for every file format): corners 0..3, then edge nodes
///   4=(0,1) 5=(1,2) 6=(2,0) 7=(3,0) 8=(3,2) 9=(3,1);
/// triangles: corners 0..2, then 3=(0,1) 4=(1,2) 5=(2,0).
/// The corner nodes are the first #V_linear nodes, in the linear mesh's order.
struct QuadraticTetMesh {
  Points nodes;                    // #N by 3, Lagrange points (on the curved element)
  Tets10 tets;                     // #T by 10
  Tags tet_region;                 // #T
  Tris6 boundary_triangles;        // #F by 6
  Tags boundary_face;              // #F
  Tags node_dim;                   // #N, classification dimension (0..3) of each node
  Tags node_entity;                // #N, 1-based CAD id of that dimension
  /// #N by 2, or empty: CAD parameters of the nodes on a CAD edge (t, first column) or face (u, v),
  /// a starting point for projections onto their entity; rows of other nodes are unused.
  Params node_param;
};

/// Row-major node indices of elements of any order (one row per element).
using NodeIndices = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A tet mesh of order p >= 3 with Lagrange nodes (order 2: QuadraticTetMesh). Node order per
/// element: bezier/order_p.h's tet_lattice(p) / tri_lattice(p) (Gmsh's). Node numbering
/// (curving/order_p_nodes.h): the #V_linear corners, then p-1 nodes per mesh edge, then the
/// interior nodes of each mesh face, then those of each tet.
struct HighOrderTetMesh {
  int order = 3;
  Points nodes;                    // #N by 3, Lagrange points
  NodeIndices tets;                // #T by (p+1)(p+2)(p+3)/6
  Tags tet_region;                 // #T
  NodeIndices boundary_triangles;  // #F by (p+1)(p+2)/2
  Tags boundary_face;              // #F
  Tags node_dim;                   // #N, as QuadraticTetMesh
  Tags node_entity;                // #N
  Params node_param;               // #N by 2 (t or (u, v) of the nodes on a CAD edge or face)
};

/// Local edges of a tet in the internal (Gmsh) order: edge k joins corners kTetEdge[k][0], [1].
inline constexpr int kTetEdge[6][2] = {{0, 1}, {1, 2}, {2, 0}, {3, 0}, {3, 2}, {3, 1}};
/// Local edges of a triangle: edge k joins corners kTriEdge[k][0], [1].
inline constexpr int kTriEdge[3][2] = {{0, 1}, {1, 2}, {2, 0}};
/// Local P2 node (4..9) on the tet edge joining corners i and j (either order); -1 if none.
constexpr int tet_edge_node(int i, int j) {
  for (int k = 0; k < 6; ++k)
    if ((kTetEdge[k][0] == i && kTetEdge[k][1] == j) || (kTetEdge[k][0] == j && kTetEdge[k][1] == i)) return 4 + k;
  return -1;
}
/// Local P2 node (3..5) on the triangle edge joining corners i and j (either order); -1 if none.
constexpr int tri_edge_node(int i, int j) {
  for (int k = 0; k < 3; ++k)
    if ((kTriEdge[k][0] == i && kTriEdge[k][1] == j) || (kTriEdge[k][0] == j && kTriEdge[k][1] == i)) return 3 + k;
  return -1;
}

}  // namespace curvemesh
