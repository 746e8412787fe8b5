// Bézier form of quadratic (P2) simplices and of their Jacobian determinant.
//
// Reference tet: barycentric coordinates λ = (λ0..λ3), ξ_k = λ_k (k = 1..3), corner i at λ = e_i.
// P2 Lagrange nodes in the project's order (core/mesh.h): corners 0..3, edges
// 4=(0,1) 5=(1,2) 6=(2,0) 7=(3,0) 8=(3,2) 9=(3,1). Control points: corners P_i = x_i, edges
// P_ij = 2 m_ij - (x_i + x_j)/2.
//
// The Jacobian ∂x/∂ξ is linear in λ: J(λ) = Σ_j λ_j G_j, G_j's column k = 2 (P_{e_j+e_{k+1}} - P_{e_j+e_0}).
// det J is a cubic with 20 Bézier coefficients N_γ (|γ| = 3): det J(λ) = Σ_γ N_γ B³_γ(λ),
// B³_γ = 3!/γ! λ^γ. We get N_γ as the blossom of det J at the sub-simplex's corners (the symmetrised
// trilinear form det[J(a)_0, J(b)_1, J(c)_2]); on the reference tet this is exactly the
// George–Borouchaki formula, and on any sub-tet it is the de Casteljau subdivision of the cubic.
// The four corner coefficients (γ = 3 e_i) are the exact values of det J at the corners.
//
// Coefficient order (kTetCubicTriples): γ is listed as its sorted corner triple (a, b, c), γ = e_a+e_b+e_c:
// indices 0..3 are the corners (i,i,i), then the others in lexicographic order.
#pragma once

#include <Eigen/Core>
#include <array>

#include "curvemesh/core/mesh.h"

namespace curvemesh {

using Tet10Nodes = Eigen::Matrix<double, 10, 3>;  // one P2 tet's Lagrange nodes or control points
using Tri6Nodes = Eigen::Matrix<double, 6, 3>;    // one P2 triangle's nodes
using TetJacobianCoefficients = std::array<double, 20>;
using TriJacobianCoefficients = std::array<double, 6>;
/// The linear Jacobian field of one P2 tet: J(λ) = Σ_j λ_j G[j].
using TetJacobianField = std::array<Eigen::Matrix3d, 4>;
/// A sub-tet of the reference tet: its 4 corners in reference barycentric coordinates (one per row).
using SubTet = Eigen::Matrix4d;

/// γ of coefficient k as a sorted triple of corners: γ = e_a + e_b + e_c.
extern const std::array<std::array<int, 3>, 20> kTetCubicTriples;
/// γ of triangle coefficient k as a sorted pair: order (0,0) (1,1) (2,2) (0,1) (1,2) (0,2).
extern const std::array<std::array<int, 2>, 6> kTriQuadPairs;

/// Bézier control point of an edge from its Lagrange mid-node: P = 2 m - (xi + xj) / 2.
inline Eigen::RowVector3d bezier_from_lagrange(const Eigen::RowVector3d& xi, const Eigen::RowVector3d& xj,
                                               const Eigen::RowVector3d& m) {
  return 2.0 * m - 0.5 * (xi + xj);
}
/// Lagrange mid-node of an edge from its control point: m = (xi + xj) / 4 + P / 2.
inline Eigen::RowVector3d lagrange_from_bezier(const Eigen::RowVector3d& xi, const Eigen::RowVector3d& xj,
                                               const Eigen::RowVector3d& p) {
  return 0.25 * (xi + xj) + 0.5 * p;
}
/// Lagrange P2 tet nodes -> Bézier control points (same 10-row layout).
Tet10Nodes tet_lagrange_to_bezier(const Tet10Nodes& lagrange);
/// Bézier control points -> Lagrange nodes (m_ij = (x_i + x_j)/4 + P_ij/2).
Tet10Nodes tet_bezier_to_lagrange(const Tet10Nodes& control);
/// Same on a whole mesh: `nodes` #N by 3 Lagrange points -> #N by 3 control points (corner rows
/// unchanged, edge-node rows replaced). Edge nodes shared by tets get the same value from each.
Points mesh_lagrange_to_bezier(const Points& nodes, const Tets10& tets);
/// Gathers the 10 rows of tet `t` from a #N by 3 array.
Tet10Nodes gather_tet(const Points& nodes, const Tets10& tets, int t);

/// G_j of the Jacobian field from the 10 Bézier control points.
TetJacobianField tet_jacobian_field(const Tet10Nodes& control);
/// ∂x/∂ξ at reference barycentric point λ (λ sums to 1).
Eigen::Matrix3d tet_jacobian_at(const TetJacobianField& g, const Eigen::Vector4d& lambda);

/// The 20 Bézier coefficients of det J on the reference tet (from control points).
TetJacobianCoefficients tet_jacobian_bezier(const Tet10Nodes& control);
/// The 20 Bézier coefficients of det J restricted to a sub-tet (rows of `sub` = its corners).
TetJacobianCoefficients tet_jacobian_bezier_on(const TetJacobianField& g, const SubTet& sub);
/// Σ_γ N_γ B³_γ(λ).
double eval_tet_bezier(const TetJacobianCoefficients& n, const Eigen::Vector4d& lambda);
/// The 8 children of a sub-tet (edge-midpoint "red" refinement, octahedron cut along the
/// midpoint(0,2)-midpoint(1,3) diagonal).
std::array<SubTet, 8> subdivide(const SubTet& sub);

/// P2 triangle (nodes 0..2 corners, 3=(0,1) 4=(1,2) 5=(2,0)), Jacobian measured against a unit
/// normal n: det[∂x/∂ξ1, ∂x/∂ξ2, n], a quadratic with 6 Bézier coefficients (kTriQuadPairs order).
/// For a planar triangle in the z = 0 plane use n = (0,0,1) (the 2D Jacobian). For a 3D surface
/// triangle use tri_straight_normal(nodes). Input: Lagrange nodes.
TriJacobianCoefficients tri_jacobian_bezier(const Tri6Nodes& lagrange, const Eigen::Vector3d& n);
/// Unit normal of the straight triangle through the corners (right-hand rule 0,1,2).
Eigen::Vector3d tri_straight_normal(const Tri6Nodes& nodes);
/// Σ_γ N_γ B²_γ(λ) for a triangle.
double eval_tri_bezier(const TriJacobianCoefficients& n, const Eigen::Vector3d& lambda);

}  // namespace curvemesh
