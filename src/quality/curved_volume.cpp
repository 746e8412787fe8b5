#include "curvemesh/quality/curved_volume.h"

#include <numeric>

namespace curvemesh {

double tet_curved_volume(const Tet10Nodes& lagrange) {
  const TetJacobianCoefficients n = tet_jacobian_bezier(tet_lagrange_to_bezier(lagrange));
  return std::accumulate(n.begin(), n.end(), 0.0) / static_cast<double>(n.size()) / 6.0;
}

double mesh_curved_volume(const Points& nodes, const Tets10& tets) {
  double volume = 0;
  for (Eigen::Index t = 0; t < tets.rows(); ++t) volume += tet_curved_volume(gather_tet(nodes, tets, static_cast<int>(t)));
  return volume;
}

}  // namespace curvemesh
