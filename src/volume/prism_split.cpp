// Conforming splits of prisms and pyramids into tets (volume.h): the input meshes' boundary layers
// (pipeline/input_mesh.cpp) and curvemesh's own (boundary_layer.cpp) share them.
#include <algorithm>

#include "curvemesh/volume/volume.h"

namespace curvemesh {

Tets split_prism(const int* v) {
  // The prism's symmetries (3 rotations, times the swap of its two triangles) bring its smallest
  // vertex to position 0; then the quad not through it, (1, 2, 5, 4), is cut through its smallest.
  static constexpr int kSymmetry[6][6] = {{0, 1, 2, 3, 4, 5}, {1, 2, 0, 4, 5, 3}, {2, 0, 1, 5, 3, 4},
                                          {3, 5, 4, 0, 2, 1}, {4, 3, 5, 1, 0, 2}, {5, 4, 3, 2, 1, 0}};
  const int smallest = static_cast<int>(std::min_element(v, v + 6) - v);
  int p[6];
  for (int k = 0; k < 6; ++k) p[k] = v[kSymmetry[smallest][k]];
  Tets out(3, 4);
  if (std::min(p[1], p[5]) < std::min(p[2], p[4]))
    out << p[0], p[1], p[2], p[5], p[0], p[1], p[5], p[4], p[0], p[4], p[5], p[3];
  else
    out << p[0], p[1], p[2], p[4], p[0], p[4], p[2], p[5], p[0], p[4], p[5], p[3];
  return out;
}

Tris split_quad(const int* v) {
  Tris out(2, 3);
  if (std::min(v[0], v[2]) < std::min(v[1], v[3]))
    out << v[0], v[1], v[2], v[0], v[2], v[3];
  else
    out << v[0], v[1], v[3], v[1], v[2], v[3];
  return out;
}

Tets split_pyramid(const int* v) {
  Tets out(2, 4);
  if (std::min(v[0], v[2]) < std::min(v[1], v[3]))
    out << v[0], v[1], v[2], v[4], v[0], v[2], v[3], v[4];
  else
    out << v[1], v[2], v[3], v[4], v[1], v[3], v[0], v[4];
  return out;
}

}  // namespace curvemesh
