// core/tet_faces: the faces of a tet mesh matched between the tets that share them. The one face
// matcher of the project: boundary extraction, the classification of an input mesh and the
// partitioner's dual graph are all built on it.
#pragma once

#include <array>
#include <vector>

#include "curvemesh/core/mesh.h"

namespace curvemesh {

/// Local face j of a positively oriented tet is the one opposite corner j, listed so that its
/// normal (right-hand rule) points out of the tet.
inline constexpr int kTetFaceOut[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

/// One distinct face: its sorted corners and the (at most two) tets having it.
struct TetFace {
  std::array<int, 3> corners;  // sorted vertex ids
  int tet[2] = {-1, -1};       // tet[0] < tet[1]; tet[1] = -1: a face of one tet only
  int local[2] = {-1, -1};     // its local face in each tet (opposite that corner, kTetFaceOut)
};

struct TetFaces {
  std::vector<TetFace> faces;  // sorted by corners
  /// Faces shared by more than two tets (the mesh is not a manifold there): their sorted
  /// corners and how many tets share them. Such faces are not in `faces`.
  std::vector<std::pair<std::array<int, 3>, int>> overshared;
};

/// Matches the 4 #T faces of `tets` (#T by 4). Deterministic: O(#T log #T).
TetFaces match_tet_faces(const Tets& tets);

}  // namespace curvemesh
