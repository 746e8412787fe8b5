// Private to optimize: a boundary move keeps the curved boundary triangles around it as close to
// the CAD as they were. Sliding a node along the CAD keeps the node on it, not the face between the
// nodes: measured on a sphere, the unguarded slides made the faces' deviation converge as ~h^3 at
// P2, P3 and P4 alike (P4 60-1070x farther from the CAD than unoptimised). So a move of a boundary
// node (a mid-node, an order-p edge or face node, a sliding corner with the nodes it carries) is
// accepted only if every boundary triangle through a moved node keeps its curved deviation, sampled
// as the quality stage samples it (quality/fidelity.h, boundary_triangle_deviation), within
// max(growth x the largest deviation of any boundary triangle before the optimiser,
// kOnCadTolerance x diagonal): the mesh's max deviation, the figure whose rate a high-order solver
// needs, does not grow (growth 1). That bound follows the curving's own deviation, so it keeps the
// order's rate, h^(p+1), at every order; one made of a share of the straight deviation (~h^2)
// would not. Tighter bounds froze the P2 optimiser where it counts (min S_J, default size, main
// 0.512 m6, 0.408 crankshaft): each triangle's own starting deviation 0.078 and 0.066; the largest
// of its CAD face's triangles 0.196 and 0.121 (crankshaft's small fillet faces).
#pragma once

#include <optional>
#include <vector>

#include "curvemesh/cad/cad.h"
#include "curvemesh/core/mesh.h"
#include "curvemesh/quality/fidelity.h"
#include "optimize/node_motion.h"

namespace curvemesh {
namespace detail {

struct FaceGuard {
  std::vector<int> start;      // #N + 1 (empty: no guard): the boundary triangles through each node,
  std::vector<int> triangles;  // triangles[start[n] .. start[n + 1])
  NodeIndices nodes;           // #F by the triangle's node count (the mesh's boundary_triangles)
  Tags face;                   // #F, CAD face
  Tags node_dim, node_entity;  // #N
  double bound = 0;            // the largest curved deviation allowed, model units
  TriangleShapeFunctions weights;
  Eigen::Matrix<double, Eigen::Dynamic, 3> samples;
};

/// A node at a trial position: its CAD motion there (its parameters), or null for an interior node.
struct TrialNode {
  int node = -1;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  const NodeMotion* motion = nullptr;
};

/// Where the other nodes are: positions, parameters (0 rows: none) and the sweeps' current motions
/// (a node with a motion has its parameters there).
struct GuardView {
  const Points& nodes;
  const Params& param;
  const std::vector<std::optional<NodeMotion>>& motion;
};

/// The guard of `mesh`'s boundary triangles as they are (growth <= 0, or no boundary triangles:
/// none); `motion`: #N, the sweeps' (none known yet). The result does not depend on `threads`.
template <typename Mesh>
FaceGuard make_face_guard(const CadModel& model, const Mesh& mesh, double growth,
                          const std::vector<std::optional<NodeMotion>>& motion, int threads);

/// Whether every boundary triangle through a trial node keeps its bound with the trial nodes there.
/// It reads only those triangles, all inside the moved node's elements (a carried boundary node's
/// triangles go through its corner): the nodes of one colour may call it in parallel.
bool keeps_faces(const CadModel& model, const GuardView& view, const std::vector<TrialNode>& trial,
                 const FaceGuard& guard);

}  // namespace detail
}  // namespace curvemesh
