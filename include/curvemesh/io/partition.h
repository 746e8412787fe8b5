// Partitions of a tet mesh for solvers that run on many processes (the CLI's --partitions N), by
// METIS over the element dual graph: two tets are neighbours when they share a face.
#pragma once

#include <vector>

#include "curvemesh/core/mesh.h"

namespace curvemesh::io {

/// Which partition each tet is in, and the partition's facts.
struct TetPartition {
  int count = 0;                      // the number of partitions asked for
  Tags tet_partition;                 // #T, 1..count (Gmsh numbers partitions from 1)
  std::vector<long long> elements;    // count values: the tets of partition p + 1
  long long interface_faces = 0;      // faces between tets of different partitions (the edge cut)
  bool contiguous = false;            // METIS was asked for connected partitions (connected mesh)
};

/// Partitions the tets (only their corner columns 0..3 are read) into `parts` with
/// METIS_PartGraphKway, fixed seed: the result depends on the tets only. Contiguous partitions
/// are asked for when the dual graph is connected. Throws Error(Stage::io, ExitCode::usage) for
/// parts < 1 or more parts than tets, Error(Stage::io, ExitCode::meshing) when METIS fails.
/// parts == 1: every tet in partition 1, METIS is not called.
template <typename TetMatrix>
TetPartition partition_tets(const TetMatrix& tets, int parts);

/// The corners of the tets as one plain array (#T by 4, row-major), what partition_tets reads.
TetPartition partition_tet_corners(const std::vector<int>& corners, int parts);

template <typename TetMatrix>
TetPartition partition_tets(const TetMatrix& tets, int parts) {
  std::vector<int> corners(static_cast<std::size_t>(tets.rows()) * 4);
  for (Eigen::Index t = 0; t < tets.rows(); ++t)
    for (int k = 0; k < 4; ++k) corners[static_cast<std::size_t>(t) * 4 + k] = tets(t, k);
  return partition_tet_corners(corners, parts);
}

}  // namespace curvemesh::io
