// Private helpers of the volume module: local tet faces and orientation primitives.
#pragma once

#include <Eigen/Core>

namespace curvemesh {

/// Local face j of a positively oriented tet is the one opposite corner j, listed so that its
/// normal (right-hand rule) points out of the tet.
inline constexpr int kTetFaceOut[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

/// True if (a,b,c) and (x,y,z) are the same vertex triple in the same cyclic order.
inline bool same_cyclic_order(int a, int b, int c, int x, int y, int z) {
  return (a == x && b == y && c == z) || (a == y && b == z && c == x) ||
         (a == z && b == x && c == y);
}

}  // namespace curvemesh
