// curving/curving_order_p: the curving loop of curving.h at order p >= 3 (pure mesh math).
//
// The same loop as curve_mesh (P2): the Bézier control net of the order-p mesh, split into p³
// linear sub-tets per tet (order_p.h's tet_sub_tets, each tet's octahedra cut along its shortest
// diagonal), is moved by linear elasticity toward the boundary targets, in steps θ given by the
// certified θ of order p (certified_theta.h: every Bézier coefficient of det J, degree 3(p-1),
// stays above alpha x the element's minimum) or, with criterion paper, by the sub-tet volumes;
// after a partial step the step of the free nodes of the limiting elements is improved by the
// local search (local_step.h, order-p scores) and those elements are stiffened; the elasticity is
// solved on a band of elements around the moving nodes, widened when the loop slows down; the
// nodes of a boundary triangle that folds at its targets are pulled back (face_corner_floor, as
// P2's folded corners). A node left short of its target is listed in relaxed_nodes; the pipeline
// then runs the optimiser's repair and optimiser on the order-p mesh (optimize.h), as at P2.
#pragma once

#include "curvemesh/core/log.h"
#include "curvemesh/core/mesh.h"
#include "curvemesh/curving/curving.h"
#include "curvemesh/curving/order_p_nodes.h"

namespace curvemesh {

struct HighOrderCurvingResult {
  HighOrderTetMesh mesh;  // Lagrange nodes in layout's numbering, classified, with CAD parameters
  Points control_points;  // #N by 3, the final Bézier control net
  CurvingReport report;   // as curve_mesh's (relaxed_edges: boundary nodes left off their targets)
};

/// Curves the order-p mesh of `mesh` (layout.order >= 2) so that its boundary nodes reach
/// targets.position. Throws Error(curving, curving) when the loop does not converge, unless
/// options.allow_partial.
HighOrderCurvingResult curve_mesh_order_p(const TetMesh& mesh, const OrderPLayout& layout,
                                          const OrderPTargets& targets, const CurvingOptions& options,
                                          const Log& log);

}  // namespace curvemesh
