#include "curvemesh/core/geometry.h"

#include <Eigen/Geometry>

namespace curvemesh {

Eigen::VectorXd tet_volumes(const Points& points, const Tets& tets) {
  Eigen::VectorXd volumes(tets.rows());
  for (Eigen::Index t = 0; t < tets.rows(); ++t)
    volumes(t) = tet_volume(points.row(tets(t, 0)), points.row(tets(t, 1)), points.row(tets(t, 2)),
                            points.row(tets(t, 3)));
  return volumes;
}

double bbox_diagonal(const Points& points) {
  if (points.rows() == 0) return 0;
  return (points.colwise().maxCoeff() - points.colwise().minCoeff()).norm();
}

}  // namespace curvemesh
