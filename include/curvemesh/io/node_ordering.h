// Local node orderings of P1/P2 simplices in every file format curvemesh writes or reads.
// This header is the ONE place where these orderings live.
//
// Internal order (core/mesh.h, identical to Gmsh's):
//   tet:      corners 0..3, then edge nodes 4=(0,1) 5=(1,2) 6=(2,0) 7=(3,0) 8=(3,2) 9=(3,1)
//   triangle: corners 0..2, then edge nodes 3=(0,1) 4=(1,2) 5=(2,0)
//   Tets are positively oriented: ((x1-x0) x (x2-x0)) . (x3-x0) > 0.
//   Order 3, 4 (Gmsh types 29, 30, 21, 23): Gmsh's order too, defined for every order
//   as multi-indices by bezier/order_p.h's tet_lattice() and tri_lattice(); VTK's Lagrange order
//   by its vtk_tet_lattice(). Medit's P3/P4 keywords are written in the internal order with the
//   TetrahedraP<p>Ordering / TrianglesP<p>Ordering tables that name it; Abaqus and UNV have no
//   element above order 2.
//
// Every table below is indexed by the INTERNAL local index i and gives the FORMAT local index:
//   format_row[kTable[i]] = internal_row[i].
// Use to_format() / from_format() instead of indexing by hand.
// All formats below keep the internal corner order (and therefore the positive orientation);
// only the placement of the nodes within an element differs.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "curvemesh/bezier/order_p.h"

namespace curvemesh::io {

template <std::size_t N>
using NodeMap = std::array<int, N>;

/// Gmsh MSH 2.2 / 4.1, element types 4, 11 (tets) and 2, 9 (triangles): the internal order itself.
/// Source: Gmsh reference manual, "Node ordering" (10-node tet: edges 01 12 20 30 32 31).
inline constexpr NodeMap<10> kGmshTet10 = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
inline constexpr NodeMap<6> kGmshTri6 = {0, 1, 2, 3, 4, 5};
/// Gmsh type 8 (3-node line, the P2 triangle meshes' edges on CAD curves, core/tri_mesh.h's Lines3):
/// the two ends, then the mid-node.
inline constexpr NodeMap<3> kGmshLine3 = {0, 1, 2};

/// VTK_QUADRATIC_TETRA (24): corners 0..3, then edges (0,1),(1,2),(2,0),(0,3),(1,3),(2,3).
/// Source: vtkQuadraticTetra class documentation. Differs from Gmsh in the last two edge nodes.
inline constexpr NodeMap<10> kVtkTet10 = {0, 1, 2, 3, 4, 5, 6, 7, 9, 8};
/// VTK_QUADRATIC_TRIANGLE (22): corners, then edges (0,1),(1,2),(2,0) (vtkQuadraticTriangle).
inline constexpr NodeMap<6> kVtkTri6 = {0, 1, 2, 3, 4, 5};

/// VTK_LAGRANGE_TETRAHEDRON (71) of order p, the VTU writer's cell from order 3 on: internal index
/// i -> VTK index, matching multi-indices of tet_lattice(p) and vtk_tet_lattice(p) (bezier/order_p.h,
/// where both orders are defined). At p = 2 it equals kVtkTet10.
inline std::vector<int> vtk_lagrange_tet_map(int p) {
  const LatticeRank vtk_rank(p, vtk_tet_lattice(p));
  std::vector<int> map;
  for (const MultiIndex& a : tet_lattice(p)) map.push_back(vtk_rank(a));
  return map;
}
/// VTK_LAGRANGE_TRIANGLE (69) keeps the internal (Gmsh) triangle order at every order.

/// Abaqus / CalculiX C3D10 (1-based in the manual): corners 1..4 with a positive triple product,
/// then 5=(1-2) 6=(2-3) 7=(3-1) 8=(1-4) 9=(2-4) 10=(3-4).
/// Source: Abaqus Analysis User's Manual, "Three-dimensional solid element library"; CalculiX
/// ccx manual, "Three-dimensional elements" (C3D10).
inline constexpr NodeMap<10> kAbaqusTet10 = {0, 1, 2, 3, 4, 5, 6, 7, 9, 8};
/// Abaqus STRI65 / S6 6-node triangle, and the plane elements CPE6 / CPS6 (CalculiX: counter-clockwise
/// seen from +z): corners 1..3, then 4=(1-2) 5=(2-3) 6=(3-1).
inline constexpr NodeMap<6> kAbaqusTri6 = {0, 1, 2, 3, 4, 5};
/// Abaqus C3D4/C3D10 face labels S1..S4 as internal corner triples (0-based). Source: Abaqus
/// manual, tetrahedral element faces: S1 = 1-2-3, S2 = 1-4-2, S3 = 2-4-3, S4 = 3-4-1.
/// Only the corner SET of a label matters for matching; Abaqus orients element-based surfaces
/// outwards itself (for a positive tet the right-hand normal of 1-2-3 points towards node 4).
inline constexpr int kAbaqusTetFace[4][3] = {{0, 1, 2}, {0, 3, 1}, {1, 3, 2}, {2, 3, 0}};

/// I-DEAS universal file (UNV) dataset 2412, FE descriptor 118 (parabolic tetrahedron):
/// c1, m12, c2, m23, c3, m31, m14, m24, m34, c4 (corner and mid nodes interleaved).
/// Source: I-DEAS universal file format, dataset 2412; SALOME SMESH UNV driver.
inline constexpr NodeMap<10> kUnvTet10 = {0, 2, 4, 9, 1, 3, 5, 6, 8, 7};
/// UNV descriptor 111 (linear tetrahedron): c1 c2 c3 c4.
inline constexpr NodeMap<4> kUnvTet4 = {0, 1, 2, 3};
/// UNV descriptor 92 (thin shell parabolic triangle): c1, m12, c2, m23, c3, m31.
inline constexpr NodeMap<6> kUnvTri6 = {0, 2, 4, 1, 3, 5};
/// UNV descriptor 91 (thin shell linear triangle): c1 c2 c3.
inline constexpr NodeMap<3> kUnvTri3 = {0, 1, 2};

/// Medit / libMeshb (Gamma Mesh Format) TetrahedraP2: corners, then edges
/// (0,1),(1,2),(2,0),(0,3),(1,3),(2,3). This is the default ("ViZiR", Bezier index) ordering,
/// which libMeshb readers assume when no TetrahedraP2Ordering keyword is present; our writer also
/// writes that keyword explicitly (see kMeditTet10Bezier). Source: libMeshb7 documentation,
/// "List of High Order elements keywords", and ViZiR 4's default P2 ordering.
inline constexpr NodeMap<10> kMeditTet10 = {0, 1, 2, 3, 4, 5, 6, 7, 9, 8};
/// Medit TrianglesP2: corners, then edges (0,1),(1,2),(2,0).
inline constexpr NodeMap<6> kMeditTri6 = {0, 1, 2, 3, 4, 5};
/// Bezier (barycentric, degree 2) index of each MEDIT slot, as written in TetrahedraP2Ordering
/// and TrianglesP2Ordering: slot k has barycentric weights kMedit...Bezier[k] / 2.
inline constexpr int kMeditTet10Bezier[10][4] = {{2, 0, 0, 0}, {0, 2, 0, 0}, {0, 0, 2, 0},
                                                 {0, 0, 0, 2}, {1, 1, 0, 0}, {0, 1, 1, 0},
                                                 {1, 0, 1, 0}, {1, 0, 0, 1}, {0, 1, 0, 1},
                                                 {0, 0, 1, 1}};
inline constexpr int kMeditTri6Bezier[6][3] = {{2, 0, 0}, {0, 2, 0}, {0, 0, 2},
                                               {1, 1, 0}, {0, 1, 1}, {1, 0, 1}};

/// Reorders one element's nodes from internal order to a format's order:
/// out[map[i]] = in[i] for i < N. `in` and `out` must not alias.
template <std::size_t N, typename T>
inline void to_format(const NodeMap<N>& map, const T* in, T* out) {
  for (std::size_t i = 0; i < N; ++i) out[map[i]] = in[i];
}

/// Inverse of to_format: out[i] = in[map[i]] (format order -> internal order).
template <std::size_t N, typename T>
inline void from_format(const NodeMap<N>& map, const T* in, T* out) {
  for (std::size_t i = 0; i < N; ++i) out[i] = in[map[i]];
}

}  // namespace curvemesh::io
