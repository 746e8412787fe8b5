// volume, private: the spatial search of the boundary layer's rays (boundary_layer.cpp).
#pragma once

#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "curvemesh/core/mesh.h"

namespace curvemesh::layer_detail {

/// Triangles binned on a uniform grid of cubes of side `cell` (at least the mean edge length, at
/// most 200 cells a side), for short rays.
class TriangleGrid {
 public:
  TriangleGrid(const Points& vertices, const Tris& triangles, double cell);
  /// Distance along unit `direction` from `origin` to the nearest triangle hit within `length`,
  /// skipping the triangles in `skip` (the ray's own); `length` when none.
  double first_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double length,
                   const std::vector<int>& skip) const;

 private:
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const;
  const Points& vertices_;
  const Tris& triangles_;
  Eigen::Vector3d origin_;
  double cell_ = 1;
  Eigen::Vector3i cells_;
  std::vector<std::pair<long long, int>> binned_;  // (cell key, triangle), sorted
};

}  // namespace curvemesh::layer_detail
