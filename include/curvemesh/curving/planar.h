// curving/planar: the elasticity loop of curving.h for a 2D domain (P2 triangles in one plane).
// Same stages as the tet loop: the Bézier control net of the P2 mesh, split into the 4
// sub-triangles of each element (control_net.h's local_sub_tris), linear elasticity on it (plane
// strain, Lamé coefficients of elasticity.h, Young modulus per sub-triangle inversely proportional
// to its area as Stiffness::inverse_volume), and the certified step θ of bezier/certified_theta.h
// (each of the 6 Bézier coefficients of det J, a quadratic in θ, stays above α times the
// element's own floor). Pure mesh math: the targets come from the CAD (curving/targets.h).
#pragma once

#include <vector>

#include "curvemesh/core/mesh.h"
#include "curvemesh/curving/curving.h"

namespace curvemesh {

struct PlanarCurvingReport {
  int iterations = 0;
  std::vector<double> theta;  // θ0 of each iteration
  bool converged = false;     // every prescribed node on its target
  double gap_max = 0;         // largest distance of a prescribed node to its target at the end
  StopReason stop_reason = StopReason::none;
};

/// Moves the nodes of a P2 triangle mesh in the plane of unit normal `normal` so that the nodes
/// with fixed[i] != 0 reach targets.row(i) (the other nodes follow by elasticity), keeping every
/// element certified (all 6 coefficients > 0 against `normal`; the start, `nodes` with straight
/// edges, must be). `nodes` #N by 3 Lagrange points, updated in place; the fixed nodes end exactly
/// on their targets when converged. Uses options.alpha, max_iterations, min_theta,
/// gap_tolerance_rel, elasticity.young/poisson and deadline.
PlanarCurvingReport curve_planar(const Tris6& triangles, const std::vector<char>& fixed, const Points& targets,
                                 const Eigen::Vector3d& normal, const CurvingOptions& options, Points* nodes);

/// The 6 Bézier coefficients of det J of triangle f (against `normal`), as bezier.h's
/// tri_jacobian_bezier, over the straight triangle's value (twice its area): the smallest of them
/// per triangle. > 0 certifies the element valid.
std::vector<double> triangle_jacobian_ratios(const Points& nodes, const Tris6& triangles,
                                             const std::vector<Eigen::Vector3d>& normals);

}  // namespace curvemesh
