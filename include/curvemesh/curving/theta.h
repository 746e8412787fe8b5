// curving/theta: the step length θ of one curving iteration (paper, section 3). Pure mesh math.
//
// The control points move linearly, x(θ) = x + θ u, so the volume of every sub-tet of the control
// net is a cubic in θ, and so is every Bézier coefficient of det J of every P2 element.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "curvemesh/core/mesh.h"
#include "curvemesh/core/polynomial.h"

namespace curvemesh {

/// Volume of tet (x0..x3) moved by (u0..u3)·θ as monomial coefficients in θ (c0 = current volume).
Cubic moving_tet_volume(const Eigen::Matrix<double, 4, 3>& x, const Eigen::Matrix<double, 4, 3>& u);

/// The paper's criterion: the largest θ in (0, theta_max] such that every tet of `tets` (#T by 4
/// over `points`, #N by 3) keeps volume > `level` for all θ' in [0, θ] under displacement θ'·u
/// (`displacement` #N by 3). Returns theta_max when no volume reaches `level`, 0 when one is
/// already at or below it. `argmin` (optional) receives the limiting tet (-1 if none).
/// Deterministic for any `threads` (0 = hardware concurrency).
double paper_theta(const Points& points, const Points& displacement, const Tets& tets, double level,
                   double theta_max, int threads, int* argmin = nullptr);

}  // namespace curvemesh
