// Private to optimize: how far a curved element has moved from its reference straight element (the
// straight tet through its corners when the optimiser starts: the linear mesh's, with the interior
// corners where the elastic curving put them), as a target-matrix measure (MFEM TMOP's T = A W^-1
// with the target W the straight element's Jacobian).
#pragma once

#include <Eigen/Core>
#include <array>

#include "curvemesh/bezier/bezier.h"

namespace curvemesh {
namespace detail {

/// F_i = G_i W^-1 at the four corners i: G the element's linear Jacobian field (tet_jacobian_field,
/// so J(λ) = Σ λ_i G_i), W the straight element's constant Jacobian. F = ∂x/∂X maps the straight
/// element onto the curved one: F_i = I for the straight element itself, and F(λ) = Σ λ_i F_i.
using CornerStretches = std::array<Eigen::Matrix3d, 4>;

/// W^-1 of the straight tet through the corners of `lagrange` (zero when it is flat).
Eigen::Matrix3d straight_jacobian_inverse(const Tet10Nodes& lagrange);

CornerStretches corner_stretches(const Tet10Nodes& lagrange, const Eigen::Matrix3d& reference_inverse);

/// min over the corners of min(σ_min(F_i), 1 / σ_max(F_i)): 1 when every F_i is a rotation, and
/// s when the element is stretched or squeezed s times (its size or its shape: a layer element
/// made 10% thicker scores 0.91, one whose column tilts by a shear γ about 1 - γ/2), whatever the
/// straight element's own shape. By convexity of the norm, 1 / σ_max over the corners bounds it on
/// the whole element.
double stretch_quality(const CornerStretches& f);

/// One term of stretch_quality: its value at corner `corner` and d value / dF there.
struct StretchTerm {
  int corner = 0;
  double value = 1;
  Eigen::Matrix3d gradient = Eigen::Matrix3d::Zero();
};
/// The two terms (σ_min, 1 / σ_max) of each corner.
std::array<StretchTerm, 8> stretch_terms(const CornerStretches& f);

}  // namespace detail
}  // namespace curvemesh
