#include "curvemesh/curving/band.h"

#include "curvemesh/core/error.h"

namespace curvemesh {
namespace {

template <typename Elements>
std::vector<char> band_elements_of(const Elements& tet_nodes, int num_nodes, const std::vector<char>& moving, int layers) {
  const Eigen::Index nt = tet_nodes.rows();
  CURVEMESH_VERIFY(static_cast<int>(moving.size()) == num_nodes, Stage::curving, ExitCode::curving,
                   "band: moving has " << moving.size() << " entries for " << num_nodes << " nodes");
  if (layers <= 0) return std::vector<char>(nt, 1);
  std::vector<char> in_band(nt, 0);
  std::vector<char> marked(moving);
  for (int layer = 0; layer < layers; ++layer) {
    bool grew = false;
    for (Eigen::Index t = 0; t < nt; ++t) {
      if (in_band[t]) continue;
      for (Eigen::Index k = 0; k < tet_nodes.cols(); ++k)
        if (marked[tet_nodes(t, k)] == 1) {
          in_band[t] = 1;
          grew = true;
          break;
        }
    }
    if (!grew) break;
    // The nodes of the band so far seed the next layer (marked after the pass, so one pass adds
    // exactly one layer).
    for (Eigen::Index t = 0; t < nt; ++t)
      if (in_band[t])
        for (Eigen::Index k = 0; k < tet_nodes.cols(); ++k)
          if (!marked[tet_nodes(t, k)]) marked[tet_nodes(t, k)] = 1;
  }
  return in_band;
}

template <typename Elements>
std::vector<char> band_fixed_nodes_of(const Elements& tet_nodes, const std::vector<char>& in_band,
                                      const std::vector<char>& fixed) {
  CURVEMESH_VERIFY(static_cast<Eigen::Index>(in_band.size()) == tet_nodes.rows(), Stage::curving, ExitCode::curving,
                   "band: " << in_band.size() << " flags for " << tet_nodes.rows() << " elements");
  std::vector<char> out(fixed.size(), 1);
  for (Eigen::Index t = 0; t < tet_nodes.rows(); ++t)
    if (in_band[t])
      for (Eigen::Index k = 0; k < tet_nodes.cols(); ++k) out[tet_nodes(t, k)] = fixed[tet_nodes(t, k)];
  for (Eigen::Index t = 0; t < tet_nodes.rows(); ++t)
    if (!in_band[t])
      for (Eigen::Index k = 0; k < tet_nodes.cols(); ++k) out[tet_nodes(t, k)] = 1;
  return out;
}

}  // namespace

std::vector<char> band_elements(const Tets10& tet_nodes, int num_nodes, const std::vector<char>& moving, int layers) {
  return band_elements_of(tet_nodes, num_nodes, moving, layers);
}
std::vector<char> band_elements(const NodeIndices& tet_nodes, int num_nodes, const std::vector<char>& moving,
                                int layers) {
  return band_elements_of(tet_nodes, num_nodes, moving, layers);
}
std::vector<char> band_fixed_nodes(const Tets10& tet_nodes, const std::vector<char>& in_band,
                                   const std::vector<char>& fixed) {
  return band_fixed_nodes_of(tet_nodes, in_band, fixed);
}
std::vector<char> band_fixed_nodes(const NodeIndices& tet_nodes, const std::vector<char>& in_band,
                                   const std::vector<char>& fixed) {
  return band_fixed_nodes_of(tet_nodes, in_band, fixed);
}

}  // namespace curvemesh
