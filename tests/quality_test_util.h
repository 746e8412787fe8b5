// Shared helpers of the quality tests: the P2 Lagrange map evaluated directly from shape functions
// (independent of the Bézier code under test), random curved tets, dense sampling of det J.
#pragma once

#include <Eigen/Dense>
#include <random>

#include "curvemesh/core/mesh.h"
#include "curvemesh/bezier/bezier.h"

namespace qtest {

using curvemesh::kTetEdge;
using curvemesh::Tet10Nodes;

// x(λ) of a P2 tet from its Lagrange nodes.
inline Eigen::Vector3d p2_map(const Tet10Nodes& x, const Eigen::Vector4d& l) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) p += l(i) * (2 * l(i) - 1) * x.row(i).transpose();
  for (int k = 0; k < 6; ++k) p += 4 * l(kTetEdge[k][0]) * l(kTetEdge[k][1]) * x.row(4 + k).transpose();
  return p;
}

// ∂x/∂ξ from shape-function gradients (ξ_k = λ_k, λ_0 = 1 - ξ1 - ξ2 - ξ3).
inline Eigen::Matrix3d p2_jacobian(const Tet10Nodes& x, const Eigen::Vector4d& l) {
  Eigen::Matrix<double, 3, 4> dl = Eigen::Matrix<double, 3, 4>::Zero();  // ∂x/∂λ_i
  for (int i = 0; i < 4; ++i) dl.col(i) += (4 * l(i) - 1) * x.row(i).transpose();
  for (int k = 0; k < 6; ++k) {
    const int a = kTetEdge[k][0], b = kTetEdge[k][1];
    dl.col(a) += 4 * l(b) * x.row(4 + k).transpose();
    dl.col(b) += 4 * l(a) * x.row(4 + k).transpose();
  }
  Eigen::Matrix3d j;
  for (int k = 0; k < 3; ++k) j.col(k) = dl.col(k + 1) - dl.col(0);
  return j;
}

inline Eigen::Vector4d random_lambda(std::mt19937& rng) {
  std::exponential_distribution<double> e(1.0);
  Eigen::Vector4d l(e(rng), e(rng), e(rng), e(rng));
  return l / l.sum();
}

// A positive tet (jittered reference tet) with straight mid-nodes, then every mid-node moved by a
// random vector of length <= amplitude (relative to edge lengths ~1).
inline Tet10Nodes random_curved_tet(std::mt19937& rng, double amplitude) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Tet10Nodes x;
  x.row(0) << 0, 0, 0;
  x.row(1) << 1, 0, 0;
  x.row(2) << 0.3, 0.9, 0;
  x.row(3) << 0.3, 0.3, 0.8;
  for (int i = 0; i < 4; ++i)
    for (int d = 0; d < 3; ++d) x(i, d) += 0.1 * u(rng);
  for (int k = 0; k < 6; ++k) {
    x.row(4 + k) = 0.5 * (x.row(kTetEdge[k][0]) + x.row(kTetEdge[k][1]));
    for (int d = 0; d < 3; ++d) x(4 + k, d) += amplitude * u(rng) / std::sqrt(3.0);
  }
  return x;
}

// min and max of det J over random points plus the 35 points of the degree-4 lattice.
inline std::pair<double, double> sampled_det_range(const Tet10Nodes& x, std::mt19937& rng, int samples) {
  double lo = 1e300, hi = -1e300;
  auto take = [&](const Eigen::Vector4d& l) {
    const double d = p2_jacobian(x, l).determinant();
    lo = std::min(lo, d), hi = std::max(hi, d);
  };
  for (int a = 0; a <= 4; ++a)
    for (int b = 0; a + b <= 4; ++b)
      for (int c = 0; a + b + c <= 4; ++c) take(Eigen::Vector4d(a, b, c, 4 - a - b - c) / 4.0);
  for (int s = 0; s < samples; ++s) take(random_lambda(rng));
  return {lo, hi};
}

}  // namespace qtest
