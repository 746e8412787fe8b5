// Bézier simplices of any order p (p = 1, 2, 3, 4, ... as a runtime int): lattices, Lagrange <->
// Bézier conversion, the Bézier coefficients of det J and their subdivision.
//
// A node or control point of an order-p simplex is a multi-index α (|α| = p) of barycentric
// weights: on the straight element it sits at Σ_i α_i x_i / p. The map is
// x(λ) = Σ_α B^p_α(λ) P_α, B^p_α = p!/α! λ^α. Lagrange nodes are the values of x at the equispaced
// points α / p, so x_i = Σ_j V_ij P_j with the Bernstein–Vandermonde matrix V_ij = B^p_{α_j}(α_i / p);
// TetBasis holds V and V⁻¹ for one order (the caller owns it and builds it once per order).
//
// Node order: the internal order of an order-p element is Gmsh's (tet types 4, 11, 29, 30, ...,
// triangle types 2, 9, 21, 23, ...; for P2 it is core/mesh.h's order). tet_lattice() and
// tri_lattice() are the ONE place where that ordering is defined: corners, then the p-1 nodes of
// each edge from its first to its second corner (edges 01 12 20 30 32 31; triangle 01 12 20),
// then the interior nodes of each face (tet faces 021 013 032 312) as an order p-3 triangle in that
// face's corner order, then the interior as an order p-4 tet, both recursively in the same order.
// Source: Gmsh reference manual, "Node ordering"; checked against gmsh's getElementProperties in
// tests/test_bezier_order_p.cpp.
//
// det J on the reference tet (ξ_k = λ_k) has degree d = 3(p-1) and (d+1)(d+2)(d+3)/6 Bézier
// coefficients, listed in bernstein_lattice(d) order: the 4 corners (d e_i, exact values of det J)
// first, then the others by their sorted corner lists in lexicographic order (for d = 3 this is
// bezier.h's kTetCubicTriples). For p = 2 the coefficients equal tet_jacobian_bezier's.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <array>
#include <vector>

#include "curvemesh/core/mesh.h"

namespace curvemesh {

using MultiIndex = std::array<int, 4>;  // tet: α_0..α_3; triangle: α_0..α_2 and α_3 = 0
/// One element's nodes or control points, one row each (Lagrange or Bézier), in lattice order.
using ElementPoints = Eigen::Matrix<double, Eigen::Dynamic, 3>;
/// Elements of any order, one row of node indices each.
using ElementIndices = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// (p+1)(p+2)(p+3)/6 and (p+1)(p+2)/2.
constexpr int tet_node_count(int p) { return (p + 1) * (p + 2) * (p + 3) / 6; }
constexpr int tri_node_count(int p) { return (p + 1) * (p + 2) / 2; }

/// Gmsh's element type of the order-p tet / triangle (4 11 29 30 31 71 72 73 / 2 9 21 23 25 42 43 44),
/// 0 above order 8.
int gmsh_tet_type(int p);
int gmsh_tri_type(int p);
/// Gmsh's element type of the order-p line (1 8 26 27 28 62 63 64), 0 above order 8.
int gmsh_line_type(int p);

/// Multi-indices of the order-p tet's / triangle's nodes in the internal (Gmsh) order, p ≥ 1.
std::vector<MultiIndex> tet_lattice(int p);
std::vector<MultiIndex> tri_lattice(int p);
/// The same nodes in VTK's Lagrange order (VTK_LAGRANGE_TETRAHEDRON 71): corners, the edges
/// 01 12 20 03 13 23 each from its first corner, the faces 013 231 032 021 (interior as a triangle
/// in that corner order), then the interior, recursively. VTK_LAGRANGE_TRIANGLE (69) is
/// tri_lattice's order (checked against python3-vtk9 in tests/test_io_orderp.cpp).
std::vector<MultiIndex> vtk_tet_lattice(int p);

/// Degree-d tet multi-indices in the coefficient order above (corners first); corners = 3: the
/// triangle's, in the same order (α_3 = 0).
std::vector<MultiIndex> bernstein_lattice(int d, int corners = 4);

/// Position of each multi-index of one lattice (degree d, 4 components) in a list of them.
class LatticeRank {
 public:
  LatticeRank() = default;
  LatticeRank(int d, const std::vector<MultiIndex>& list);
  int operator()(const MultiIndex& a) const { return table_[(a[1] * (d_ + 1) + a[2]) * (d_ + 1) + a[3]]; }

 private:
  int d_ = 0;
  std::vector<int> table_;
};

/// B^d_α(λ) = d!/α! λ^α (λ: 4 barycentric coordinates; for triangles λ_3 = 0 and α_3 = 0).
double bernstein(const MultiIndex& alpha, const Eigen::Vector4d& lambda);

/// Lagrange <-> Bézier conversion of one simplex kind and order (3 corners: triangle, 4: tet).
struct SimplexConversion {
  int order = 0;
  std::vector<MultiIndex> nodes;   // lattice, internal order
  Eigen::MatrixXd to_lagrange;     // V: Lagrange rows = V · control rows
  Eigen::MatrixXd to_bezier;       // V⁻¹ (from an LU factorisation of V)
};

/// Everything an order-p tet needs, built once per order.
struct TetBasis {
  int order = 0;
  SimplexConversion conversion;
  int degree = 0;                          // d = 3(p-1)
  std::vector<MultiIndex> jacobian;        // bernstein_lattice(d)
  std::vector<double> jacobian_scale;      // p³ / C(d; γ), per coefficient
  std::vector<MultiIndex> derivative;      // the degree p-1 lattice β of the derivative control points
  std::vector<double> derivative_weight;   // C(p-1; β)
  std::vector<std::array<int, 4>> derivative_rows;  // control rows of β + e_0 .. β + e_3
  LatticeRank jacobian_rank;
  /// Coefficients of det J on the 8 children of `subdivide(SubTet::Identity())` (bezier.h) as
  /// linear maps of the parent's: exact de Casteljau (blossom) weights, each row ≥ 0 summing to 1.
  /// Sparse: 15% of the entries are non-zero at P4, 22% at P3.
  std::array<Eigen::SparseMatrix<double, Eigen::RowMajor>, 8> child;
};

/// The triangle conversion of order p, 1 ≤ p ≤ kMaxOrder.
SimplexConversion make_tri_conversion(int p);
inline constexpr int kMaxOrder = 8;
/// The tet basis of order p, 1 ≤ p ≤ kMaxOrder (else Error(quality, usage)).
TetBasis make_tet_basis(int p);

/// An order-p triangle: its conversion and the data of its Jacobian against a normal,
/// det[∂x/∂ξ1, ∂x/∂ξ2, n], a polynomial of degree d = 2(p-1) (bezier.h's tri_jacobian_bezier at p = 2).
struct TriBasis {
  SimplexConversion conversion;
  int degree = 0;
  std::vector<MultiIndex> jacobian;        // bernstein_lattice(d, 3)
  std::vector<double> jacobian_scale;      // p² / C(d; γ)
  std::vector<MultiIndex> derivative;      // degree p-1
  std::vector<double> derivative_weight;
  std::vector<std::array<int, 4>> derivative_rows;  // rows of β + e_0, e_1, e_2 (last unused)
  LatticeRank jacobian_rank;
};
TriBasis make_tri_basis(int p);
/// The Bézier coefficients of det[∂x/∂ξ1, ∂x/∂ξ2, n] (corners first: the values at the corners).
Eigen::VectorXd tri_jacobian_coefficients(const TriBasis& b, const ElementPoints& control, const Eigen::Vector3d& n);

/// Lagrange nodes -> Bézier control points and back (rows in lattice order).
ElementPoints to_bezier(const SimplexConversion& c, const ElementPoints& lagrange);
ElementPoints to_lagrange(const SimplexConversion& c, const ElementPoints& control);

/// Same on a whole mesh: `nodes` #N by 3 Lagrange nodes -> control points (rows no element uses are
/// copied). A node shared by elements gets its value from the first of them: the control points of
/// an edge or face depend only on its own Lagrange nodes, so the others agree up to rounding.
Points mesh_to_bezier(const SimplexConversion& c, const Points& nodes, const ElementIndices& elements);
/// Back: control points -> Lagrange nodes, the same way.
Points mesh_to_lagrange(const SimplexConversion& c, const Points& control, const ElementIndices& elements);

/// Gathers the rows of element t.
ElementPoints gather_element(const Points& nodes, const ElementIndices& elements, Eigen::Index t);

/// The Bézier coefficients of det J (order `jacobian`) from the control points, exactly (products
/// of the derivative polynomials by Bernstein multiplication).
Eigen::VectorXd tet_jacobian_coefficients(const TetBasis& b, const ElementPoints& control);
/// The same with their rate under a move of the control points by c_k d (`shares` c, one per
/// control point, d any vector): det J is affine in d (J changes by a rank-one d g^T), so
/// N(d) = N + slope d exactly; `slope` (#coefficients by 3) gets the rates along x, y, z.
/// One pass over the derivative triples (the trilinear form's three variations).
Eigen::VectorXd tet_jacobian_coefficients(const TetBasis& b, const ElementPoints& control, const Eigen::VectorXd& shares,
                                          Eigen::Matrix<double, Eigen::Dynamic, 3>* slope);
/// Σ_γ N_γ B^d_γ(λ) over any lattice list.
double eval_bernstein(const std::vector<MultiIndex>& lattice, const Eigen::VectorXd& n, const Eigen::Vector4d& lambda);
/// x(λ) = Σ_α B_α(λ) P_α.
Eigen::Vector3d eval_map(const std::vector<MultiIndex>& lattice, const ElementPoints& control,
                         const Eigen::Vector4d& lambda);

/// The p³ linear sub-tets of the order-p control net, as rows of 4 local node indices (lattice
/// order): the upright lattice tets, then each inner octahedron cut into 4 along the diagonal
/// `diagonal` (0, 1, 2: for p = 2 the diagonals of curving/control_net.h's local_sub_tets, joining
/// the nodes at ξ-offsets e1 and e2+e3, e3 and e1+e2, e2 and e1+e3), then the inverted tets
/// (p ≥ 3). All positively oriented on a positively oriented straight tet, where each has 1/p³ of
/// its volume.
ElementIndices tet_sub_tets(int p, int diagonal);
/// The p² sub-triangles of the order-p triangle's control net (upright, then inverted), oriented
/// as the triangle.
ElementIndices tri_sub_tris(int p);

}  // namespace curvemesh
