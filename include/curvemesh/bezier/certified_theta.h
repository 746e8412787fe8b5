// Certified step length for moving Bézier control points: P(θ) = P0 + θ U.
//
// Every Bézier coefficient N_γ of det J is then a cubic in θ (det of three columns linear in θ), so
// the largest θ keeping all coefficients above a floor is found exactly with core/polynomial.h.
// All coefficients > 0 certify the element valid (see certify.h), so with alpha ≥ 0 the returned θ
// keeps every element that was certified at θ = 0 certified (by its first 20 coefficients alone).
//
// The floor is per element: N_γ(θ) ≥ alpha · m of THAT element, with m = min(min_γ N_γ(0),
// min_γ N_γ(1)) when min_γ N_γ(1) > 0 (the element after the full step θ = 1 is certified valid),
// else m = min_γ N_γ(0). Taking the full step's minimum into account lets an element whose target
// shape is legitimately thinner than alpha times its current one reach θ = 1 in one step instead
// of only geometrically; the floor stays > 0, so every θ returned keeps the element certified. det J scales with the
// element's volume, so a global floor (alpha · min over the mesh) would be meaningless for large
// elements (they could collapse to a tiny fraction of their size) and the smallest element would
// set it; the per-element floor is scale-invariant and bounds each element's own degradation.
// Elements whose min_γ N_γ(0) ≤ 0 (not certified at θ = 0) cannot be given a floor and are skipped
// (counted in `skipped`); certify the starting mesh first.
#pragma once

#include <array>
#include <vector>

#include "curvemesh/core/mesh.h"
#include "curvemesh/core/polynomial.h"
#include "curvemesh/bezier/bezier.h"
#include "curvemesh/bezier/order_p.h"

namespace curvemesh {

/// N_γ(θ) of one element as monomial cubics in θ (kTetCubicTriples order).
/// `control0`, `displacement`: 10 by 3, Bézier control points and their displacement.
std::array<Cubic, 20> tet_coefficient_cubics(const Tet10Nodes& control0, const Tet10Nodes& displacement);

/// The same for an order-p element (basis.jacobian order): `control0`, `displacement` one row per
/// control point. For order 2 the values equal the function above up to rounding.
std::vector<Cubic> tet_coefficient_cubics(const TetBasis& basis, const ElementPoints& control0,
                                          const ElementPoints& displacement);

/// Largest θ in [0, t_max] for one element with every N_γ(θ) ≥ the floor above (computed
/// values strictly above the floor up to θ); t_max when the floor is never reached; t_max too
/// when min_γ N_γ(0) ≤ 0 (skipped, see above).
double tet_certified_theta(const std::array<Cubic, 20>& cubics, double alpha, double t_max);
/// The same for any number of coefficients (an order-p element).
double tet_certified_theta(const std::vector<Cubic>& cubics, double alpha, double t_max);

struct CertifiedTheta {
  double theta = 0;          // min over elements
  int limiting_element = -1; // first element attaining the min (-1 if theta = t_max)
  int skipped = 0;           // elements with min_γ N_γ(0) ≤ 0
  std::vector<double> element_theta;  // θ of each element (only when asked for, else empty)
};

/// The mesh-wide certified θ. `control0`, `displacement`: #N by 3 (Bézier control points, not
/// Lagrange nodes: see mesh_lagrange_to_bezier), `tets` #T by 10, 0 ≤ alpha < 1, t_max > 0.
/// Threads over elements (threads = 0: hardware concurrency); the result does not depend on it.
/// with_element_theta: also return every element's own θ (element_theta).
/// Throws Error(Stage::quality, ExitCode::usage) on bad alpha / t_max / sizes.
CertifiedTheta certified_theta_detail(const Points& control0, const Points& displacement, const Tets10& tets,
                                      double alpha, double t_max = 1, int threads = 0,
                                      bool with_element_theta = false);

/// The same for tets of order basis.order (`tets` #T by tet_node_count(order), lattice order;
/// `control0` and `displacement` Bézier control points, one row per mesh node).
CertifiedTheta certified_theta_detail(const Points& control0, const Points& displacement, const ElementIndices& tets,
                                      const TetBasis& basis, double alpha, double t_max = 1, int threads = 0,
                                      bool with_element_theta = false);

/// certified_theta_detail(...).theta.
double certified_theta(const Points& control0, const Points& displacement, const Tets10& tets, double alpha,
                       double t_max = 1);

}  // namespace curvemesh
