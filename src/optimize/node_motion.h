// Private to optimize: where one node may go. Free nodes move in 3D; nodes on a CAD face slide
// in its (u, v), nodes on a CAD edge along t, so that their position is always the CAD point.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "curvemesh/cad/cad.h"

namespace curvemesh {
namespace detail {

struct NodeMotion {
  int dim = 3;                                     // 1: on CAD edge, 2: on CAD face, 3: free
  int entity = 0;                                  // CAD id for dim 1 and 2
  Eigen::Vector2d param = Eigen::Vector2d::Zero(); // t (first entry) or (u, v)
  Eigen::Vector2d range = Eigen::Vector2d::Zero(); // the edge's parameter range (dim 1)
};

/// The motion of a node at `x` on entity (dim, entity): its CAD parameters by projection, seeded
/// at `guess` when given (t first, or (u, v)). Empty when the node is farther than `tolerance`
/// from that entity (it was held back off the CAD) or the projection fails.
std::optional<NodeMotion> node_motion_at(const CadModel& model, int dim, int entity, const Eigen::Vector3d& x,
                                         double tolerance, const Eigen::Vector2d* guess);

/// The node's local frame at its current parameters: `derivatives`, the 3D images of unit parameter
/// changes (dC/dt, or dS/du and dS/dv; identity for a free node), and `tangent`, an orthonormal
/// basis (3 by k) of the directions it can move in. Empty tangent (3 by 0) at a singular point.
struct MotionFrame {
  Eigen::MatrixXd derivatives;
  Eigen::MatrixXd tangent;
};
MotionFrame motion_frame(const CadModel& model, const NodeMotion& motion);

/// Moves the node from x by `step` (a tangent vector): free nodes exactly; on the CAD the first-order
/// parameter change (from `frame`), then the exact CAD point there. Empty when that leaves the
/// edge's range or the surface's evaluation fails. On success, `motion`'s parameters are updated.
/// Whether a face point is inside the trimmed face is left to inside_trimmed_face (it costs more
/// than everything else here: ask it only for a move that is otherwise accepted).
std::optional<Eigen::Vector3d> moved_position(const CadModel& model, const MotionFrame& frame, NodeMotion* motion,
                                              const Eigen::Vector3d& x, const Eigen::Vector3d& step);

/// False when a node on a CAD face has parameters outside the trimmed face (true otherwise).
bool inside_trimmed_face(const CadModel& model, const NodeMotion& motion);

}  // namespace detail
}  // namespace curvemesh
