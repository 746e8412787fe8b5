// Private to optimize: the max-min problem of one Lagrange node, with its neighbours fixed.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "curvemesh/bezier/bezier.h"
#include "curvemesh/core/mesh.h"
#include "optimize/element_order.h"
#include "optimize/relative_quality.h"

namespace curvemesh {
namespace detail {

/// Coefficient ratios within this relative gap of the smallest are ascended together.
inline constexpr double kActiveGap = 0.02;

/// Moves Lagrange node `local` of one element by `step`. A corner carries the other nodes by
/// order.carry (P2: the mid-nodes of its three edges by step / 4, which keeps their Bézier control
/// points P_ij = 2 m_ij - (x_i + x_j) / 2 where they are): the move changes one control point only.
/// Either way the det J coefficients are affine in the step (element_order.h).
void move_node(const ElementOrder& order, int local, const Eigen::RowVector3d& step, ElementPoints* lagrange);

/// The det J Bézier coefficients of one element as affine functions of the move_node position
/// of one of its Lagrange nodes: N(x) = base + slope (x - origin). Exact (see optimize.h). With a
/// reference straight element, its corner stretches F_i too (linear in the control points, so
/// affine in the node as well): F_i(x) = stretch[i] + Σ_d stretch_slope[d][i] (x - origin)_d, and
/// the floor its stretch_quality must keep.
struct AffineCoefficients {
  Eigen::VectorXd base;
  Eigen::Matrix<double, Eigen::Dynamic, 3> slope;
  bool relative = false;  // the stretches are set
  CornerStretches stretch;
  std::array<CornerStretches, 3> stretch_slope;
  double stretch_floor = 0;
};

/// The affine form of the coefficients of the element with Lagrange nodes `lagrange` in its node
/// row `local`, around origin = lagrange.row(local); with the stretches (order 2 only) when
/// `reference_inverse` (W^-1 of its straight element) is given. Order p: the slope in one pass
/// (order_p.h's tet_jacobian_coefficients with the move's control-point shares); order 2 keeps one
/// finite step per axis (exact up to rounding, and its meshes stay as they were).
AffineCoefficients affine_coefficients(const ElementOrder& order, const ElementPoints& lagrange, int local,
                                       const Eigen::Matrix3d* reference_inverse = nullptr);

/// min / max of the coefficients (<= 0 when min <= 0 or max <= 0).
double coefficient_quality(const Eigen::VectorXd& n);

/// Whether every element with stretches keeps stretch_quality >= its floor at node position x.
bool keeps_stretch(const std::vector<AffineCoefficients>& elements, const Eigen::Vector3d& origin,
                   const Eigen::Vector3d& x);

/// The smallest q over `elements` at node position x.
double worst_quality(const std::vector<AffineCoefficients>& elements, const Eigen::Vector3d& origin,
                     const Eigen::Vector3d& x);

/// Steepest ascent direction of the smallest q at x, restricted to the span of the orthonormal
/// columns of `tangent` (3 by k, k = 1..3): the min-norm point of the convex hull of the gradients
/// of the coefficient ratios within a relative `active_gap` of the smallest and of the stretch terms
/// within `active_gap` of their floor, projected. Returns it in 3D, and
/// in `predicted` the largest step length (along the returned vector) before an inactive ratio
/// reaches the active ones in the linear model (+inf if none).
Eigen::Vector3d ascent_direction(const std::vector<AffineCoefficients>& elements, const Eigen::Vector3d& origin,
                                 const Eigen::Vector3d& x, const Eigen::MatrixXd& tangent, double active_gap,
                                 double* predicted);

}  // namespace detail
}  // namespace curvemesh
