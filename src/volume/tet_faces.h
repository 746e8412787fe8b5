// Private helpers of the volume module: local tet faces and orientation primitives.
#pragma once

#include <Eigen/Core>

#include "curvemesh/core/tet_faces.h"

namespace curvemesh {

// kTetFaceOut (the local faces of a tet) is in curvemesh/core/tet_faces.h.

/// True if (a,b,c) and (x,y,z) are the same vertex triple in the same cyclic order.
inline bool same_cyclic_order(int a, int b, int c, int x, int y, int z) {
  return (a == x && b == y && c == z) || (a == y && b == z && c == x) ||
         (a == z && b == x && c == y);
}

}  // namespace curvemesh
