// Small geometric measures on plain mesh data, shared by every stage.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "curvemesh/core/mesh.h"

namespace curvemesh {

/// Signed volume of tet (a, b, c, d): ((b-a) x (c-a)) . (d-a) / 6; > 0 for positive orientation.
inline double tet_volume(const Eigen::RowVector3d& a, const Eigen::RowVector3d& b, const Eigen::RowVector3d& c,
                         const Eigen::RowVector3d& d) {
  return (b - a).cross(c - a).dot(d - a) / 6.0;
}

/// Signed volumes of all rows of `tets` (#T by 4) over `points` (#V by 3). Returns #T.
Eigen::VectorXd tet_volumes(const Points& points, const Tets& tets);

/// Length of the diagonal of the axis-aligned bounding box of `points` (0 when there are none).
double bbox_diagonal(const Points& points);

}  // namespace curvemesh
