// Certified validity and Jacobian bounds of P2 (and order-p) tets by adaptive Bézier subdivision.
//
// Per element: the 20 Bézier coefficients N_γ of det J bound it (min N ≤ min det J), and the
// corner coefficients of every (sub-)tet are exact values of det J. Status:
//   valid     all coefficients of all leaves > 0 (det J > 0 everywhere, proven);
//   invalid   some exact value ≤ 0 (a point where det J ≤ 0 exists, proven);
//   undecided neither after `max_subdivisions` best-first subdivisions (always the leaf with the
//             smallest coefficient is split into 8 children by de Casteljau / blossoming).
// With `converge_bounds`, the search continues after the sign is decided until
//   min_upper - min_lower ≤ tolerance · scale   (scale = max(|min|, |max|) of det J, Gmsh's rule),
// and the same for the maximum, so min/max det J are known to that relative tolerance.
// det J is measured on the reference tet (corners e_0 = 0, e_k: unit vectors), so a straight tet
// has det J = 6 · volume everywhere.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "curvemesh/core/deadline.h"
#include "curvemesh/core/mesh.h"
#include "curvemesh/bezier/bezier.h"
#include "curvemesh/bezier/order_p.h"

namespace curvemesh {

enum class ElementStatus : std::int8_t { valid = 0, invalid = 1, undecided = 2 };

struct CertifyOptions {
  int max_subdivisions = 1000;  // per element and per bound search (min, max); Gmsh uses ~1000
  double tolerance = 1e-3;      // relative gap of converged bounds (see above); Gmsh's 1e-3
  bool converge_bounds = true;  // false: stop once the sign is decided (faster, looser bounds)
  int threads = 0;              // worker threads; 0 = hardware concurrency. Results do not depend on it.
  Deadline deadline;            // checked per element: Error(quality, curving) once passed
};

/// Bounds of det J over one element: min_lower ≤ min det J ≤ min_upper, max_lower ≤ max det J ≤ max_upper.
struct JacobianBounds {
  ElementStatus status = ElementStatus::undecided;
  double min_lower = 0, min_upper = 0, max_lower = 0, max_upper = 0;
  int subdivisions = 0;  // total over both searches
};

/// Bounds for one element given its 10 Bézier control points.
JacobianBounds tet_jacobian_bounds(const Tet10Nodes& control, const CertifyOptions& options = {});
/// Bounds for one order-p element given its Bézier control points (lattice order of `basis`); the
/// same search, on det J's (p-1)·3-degree coefficients, subdivided by the basis's child maps.
JacobianBounds tet_jacobian_bounds(const TetBasis& basis, const ElementPoints& control,
                                   const CertifyOptions& options = {});

struct CertificationResult {
  std::vector<ElementStatus> status;  // #T
  Eigen::VectorXd min_lower, min_upper, max_lower, max_upper;  // #T, det J bounds (reference tet)
  Eigen::VectorXd straight_det;       // #T, det J of the straight tet through the corners (6 · volume)
  int valid = 0, invalid = 0, undecided = 0;
  long subdivisions = 0;              // total over all elements
};

/// Certifies every tet. `nodes` #N by 3 Lagrange nodes, `tets` #T by 10 (internal node order).
/// Throws Error(Stage::quality) on out-of-range node indices.
CertificationResult certify(const Points& nodes, const Tets10& tets, const CertifyOptions& options = {});
/// Same for tets of order basis.order: `tets` #T by tet_node_count(order) in the internal (Gmsh)
/// order of order_p.h, `nodes` their Lagrange nodes. Order 2 runs the P2 certify above (the same
/// results bit for bit). Throws Error(quality, usage) when the column count does not fit the order.
CertificationResult certify(const Points& nodes, const ElementIndices& tets, const TetBasis& basis,
                            const CertifyOptions& options = {});

/// Scaled Jacobian (paper eq. 10) of element t: min det J / max det J, from the conservative bounds
/// min_lower / max_upper. In [0, 1] for valid elements (exactly 1 for straight ones), < 0 when det J
/// changes sign, and -1 when det J ≤ 0 everywhere.
double scaled_jacobian(const CertificationResult& result, Eigen::Index t);
/// min det J / det J_straight (Gmsh's relative Jacobian) from min_lower; -inf if the straight tet
/// is degenerate or inverted.
double det_ratio(const CertificationResult& result, Eigen::Index t);

}  // namespace curvemesh
