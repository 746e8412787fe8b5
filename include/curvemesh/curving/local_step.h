// curving/local_step: improves the elasticity's step direction where it limits θ0.
//
// The elasticity gives a smooth displacement u of the free control points, but it knows nothing of
// the validity constraint: near a strongly curved boundary the u it gives a free node can fold an
// element that some other u would keep valid (measured on rocket_nurbs: the element limiting θ0
// over 20 iterations was valid at the full targets with other free-node positions). This pass
// changes u only at the free nodes of the elements that limit the step, one node at a time
// (Gauss-Seidel, in increasing node order: deterministic), by a pattern search that maximises the
// smallest certified θ (bezier/certified_theta.h) over the node's elements, and once that is 1,
// the smallest share of its current det J margin an element keeps at the full step (up to 1/2).
// A node's u changes only when that minimum grows, so the step of no element around it gets
// shorter than the current θ0 bound. Measured on rocket_nurbs (default size): the retried
// attempt converges in 1 iteration instead of 34, and the held-back edges reach the CAD.
// Pure mesh math.
#pragma once

#include <vector>

#include "curvemesh/bezier/order_p.h"
#include "curvemesh/core/mesh.h"

namespace curvemesh {

/// Elements (rows of `tets`) using each of `num_nodes` nodes, in CSR form.
struct NodeElements {
  std::vector<int> start;     // num_nodes + 1
  std::vector<int> elements;  // increasing per node
};
NodeElements node_elements(const Tets10& tets, int num_nodes);
NodeElements node_elements(const NodeIndices& tets, int num_nodes);

/// The shortest corner-to-corner edge of the elements [first, last) (rows of `tets`), positions `x`.
double shortest_corner_edge(const Tets10& tets, const Points& x, const int* first, const int* last);
double shortest_corner_edge(const NodeIndices& tets, const Points& x, const int* first, const int* last);

struct LocalStepOptions {
  double alpha = 0.9;     // the θ criterion's margin (CurvingOptions::alpha)
  int sweeps = 2;         // Gauss-Seidel sweeps over the nodes
  int halvings = 10;      // pattern-search step: from `initial_step` down by 2^halvings
  double initial_step = 0.5;  // first pattern step, times the node's elements' shortest edge
};

struct LocalStepStats {
  int nodes = 0;          // free nodes looked at
  int changed = 0;        // of those, nodes whose displacement changed
  double theta_before = 0, theta_after = 0;  // smallest θ over the given elements
};

/// Changes `u` (#N by 3) at the free nodes (fixed[i] == 0) of `elements` (rows of `tets`) so
/// that the smallest certified θ of the elements around each such node grows (see above).
/// `x`: the current control points (#N by 3), every listed element certified valid at x.
LocalStepStats improve_step_locally(const Tets10& tets, const NodeElements& around, const std::vector<char>& fixed,
                                    const Points& x, const std::vector<int>& elements,
                                    const LocalStepOptions& options, Points* u);
/// The same for tets of order basis.order (`tets` in tet_lattice order; the score from the order-p
/// certified θ of bezier/certified_theta.h).
LocalStepStats improve_step_locally(const TetBasis& basis, const NodeIndices& tets, const NodeElements& around,
                                    const std::vector<char>& fixed, const Points& x, const std::vector<int>& elements,
                                    const LocalStepOptions& options, Points* u);

}  // namespace curvemesh
