#include "volume/layer_geometry.h"

#include <algorithm>
#include <cmath>

namespace curvemesh::layer_detail {
namespace {

// Möller-Trumbore: the ray parameter of the hit, or -1 (a ray in the triangle's plane misses it).
double ray_triangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a, p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-12 * e1.norm() * e2.norm()) return -1;
  const Eigen::Vector3d s = o - a;
  const double u = s.dot(p) / det;
  if (u < 0 || u > 1) return -1;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) / det;
  if (v < 0 || u + v > 1) return -1;
  return e2.dot(q) / det;
}

}  // namespace

TriangleGrid::TriangleGrid(const Points& vertices, const Tris& triangles, double cell)
    : vertices_(vertices), triangles_(triangles) {
  const Eigen::Vector3d lo = vertices.colwise().minCoeff().transpose(), hi = vertices.colwise().maxCoeff().transpose();
  double mean = 0;
  for (Eigen::Index f = 0; f < triangles.rows(); ++f)
    mean += (vertices.row(triangles(f, 0)) - vertices.row(triangles(f, 1))).norm();
  mean /= std::max<Eigen::Index>(1, triangles.rows());
  cell_ = std::max({cell, mean, (hi - lo).maxCoeff() / 200, 1e-300});
  origin_ = lo;
  cells_ = ((hi - lo) / cell_).array().floor().cast<int>() + 1;
  for (Eigen::Index f = 0; f < triangles.rows(); ++f) {
    Eigen::Vector3d a = vertices.row(triangles(f, 0)).transpose(), b = a;
    for (int k = 1; k < 3; ++k) {
      a = a.cwiseMin(vertices.row(triangles(f, k)).transpose());
      b = b.cwiseMax(vertices.row(triangles(f, k)).transpose());
    }
    const Eigen::Vector3i from = cell_of(a), to = cell_of(b);
    for (int i = from.x(); i <= to.x(); ++i)
      for (int j = from.y(); j <= to.y(); ++j)
        for (int k = from.z(); k <= to.z(); ++k)
          binned_.emplace_back((static_cast<long long>(i) * cells_.y() + j) * cells_.z() + k, static_cast<int>(f));
  }
  std::sort(binned_.begin(), binned_.end());
}

Eigen::Vector3i TriangleGrid::cell_of(const Eigen::Vector3d& p) const {
  Eigen::Vector3i c = ((p - origin_) / cell_).array().floor().cast<int>();
  return c.cwiseMax(Eigen::Vector3i::Zero()).cwiseMin(cells_ - Eigen::Vector3i::Ones());
}

double TriangleGrid::first_hit(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double length,
                               const std::vector<int>& skip) const {
  const Eigen::Vector3d end = origin + length * direction;
  const Eigen::Vector3i from = cell_of(origin.cwiseMin(end)), to = cell_of(origin.cwiseMax(end));
  double nearest = length;
  for (int i = from.x(); i <= to.x(); ++i)
    for (int j = from.y(); j <= to.y(); ++j)
      for (int k = from.z(); k <= to.z(); ++k) {
        const long long key = (static_cast<long long>(i) * cells_.y() + j) * cells_.z() + k;
        auto it = std::lower_bound(binned_.begin(), binned_.end(), std::make_pair(key, -1));
        for (; it != binned_.end() && it->first == key; ++it) {
          const int f = it->second;
          if (std::find(skip.begin(), skip.end(), f) != skip.end()) continue;
          const double t = ray_triangle(origin, direction, vertices_.row(triangles_(f, 0)).transpose(),
                                        vertices_.row(triangles_(f, 1)).transpose(), vertices_.row(triangles_(f, 2)).transpose());
          if (t > 0 && t < nearest) nearest = t;
        }
      }
  return nearest;
}

}  // namespace curvemesh::layer_detail
