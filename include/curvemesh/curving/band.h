// curving/band: the elements near the moving boundary nodes (pure mesh math).
//
// Far from the curved boundary the elasticity displacement is negligible, so it is solved only
// on a band of element layers around the control nodes that move; every node of the band's outer
// layer that is shared with an element outside it is held at zero displacement.
#pragma once

#include <vector>

#include "curvemesh/core/mesh.h"

namespace curvemesh {

/// Band membership of each element (rows of `tet_nodes`, #T by 10 control-net node ids < num_nodes).
/// Layer 1: the elements using a node with moving[node] != 0; layer k+1 adds every element sharing
/// a node (hence a vertex) with layer k. Returns #T flags (1 = in the band). `layers` <= 0: every
/// element. O(layers · #T).
std::vector<char> band_elements(const Tets10& tet_nodes, int num_nodes, const std::vector<char>& moving, int layers);
/// The same for elements of any order (rows of node ids).
std::vector<char> band_elements(const NodeIndices& tet_nodes, int num_nodes, const std::vector<char>& moving,
                                int layers);

/// Nodes to hold fixed when solving on the band: fixed[node], or used by an element outside the
/// band, or used by no band element (#N flags).
std::vector<char> band_fixed_nodes(const Tets10& tet_nodes, const std::vector<char>& in_band,
                                   const std::vector<char>& fixed);
std::vector<char> band_fixed_nodes(const NodeIndices& tet_nodes, const std::vector<char>& in_band,
                                   const std::vector<char>& fixed);

}  // namespace curvemesh
