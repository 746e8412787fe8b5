// Private helpers of the volume module: local tet faces and orientation primitives.
#pragma once

#include <Eigen/Core>

namespace curvemesh {

/// Local face j of a positively oriented tet is the one opposite corner j, listed so that its
/// normal (right-hand rule) points out of the tet.
inline constexpr int kTetFaceOut[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

/// ((b-a) x (c-a)) . (d-a) / 6.
template <class A, class B, class C, class D>
double signed_tet_volume(const A& a, const B& b, const C& c, const D& d) {
  const double u0 = b(0) - a(0), u1 = b(1) - a(1), u2 = b(2) - a(2);
  const double v0 = c(0) - a(0), v1 = c(1) - a(1), v2 = c(2) - a(2);
  const double w0 = d(0) - a(0), w1 = d(1) - a(1), w2 = d(2) - a(2);
  return ((u1 * v2 - u2 * v1) * w0 + (u2 * v0 - u0 * v2) * w1 + (u0 * v1 - u1 * v0) * w2) / 6.0;
}

/// True if (a,b,c) and (x,y,z) are the same vertex triple in the same cyclic order.
inline bool same_cyclic_order(int a, int b, int c, int x, int y, int z) {
  return (a == x && b == y && c == z) || (a == y && b == z && c == x) ||
         (a == z && b == x && c == y);
}

}  // namespace curvemesh
