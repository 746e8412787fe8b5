#include "optimize/relative_quality.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace curvemesh {
namespace detail {
namespace {

// Singular values σ_min, σ_max of F and their gradients u v^T (from the eigen pairs of F^T F).
void extreme_singular(const Eigen::Matrix3d& f, double* lo, Eigen::Matrix3d* lo_grad, double* hi,
                      Eigen::Matrix3d* hi_grad) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
  eigen.computeDirect(f.transpose() * f);
  const Eigen::Vector3d values = eigen.eigenvalues().cwiseMax(0.0);  // increasing
  *lo = std::sqrt(values(0));
  *hi = std::sqrt(values(2));
  if (lo_grad) {
    const Eigen::Vector3d v0 = eigen.eigenvectors().col(0), v2 = eigen.eigenvectors().col(2);
    const Eigen::Vector3d u0 = *lo > 0 ? Eigen::Vector3d(f * v0 / *lo) : Eigen::Vector3d::Zero();
    const Eigen::Vector3d u2 = *hi > 0 ? Eigen::Vector3d(f * v2 / *hi) : Eigen::Vector3d::Zero();
    *lo_grad = u0 * v0.transpose();
    *hi_grad = u2 * v2.transpose();
  }
}

}  // namespace

Eigen::Matrix3d straight_jacobian_inverse(const Tet10Nodes& lagrange) {
  Tet10Nodes straight = lagrange;
  for (int k = 0; k < 6; ++k) straight.row(4 + k) = 0.5 * (lagrange.row(kTetEdge[k][0]) + lagrange.row(kTetEdge[k][1]));
  const Eigen::Matrix3d w = tet_jacobian_field(straight)[0];
  Eigen::Matrix3d inverse;
  bool invertible = false;
  double determinant = 0;
  w.computeInverseAndDetWithCheck(inverse, determinant, invertible);
  return invertible ? inverse : Eigen::Matrix3d::Zero();
}

CornerStretches corner_stretches(const Tet10Nodes& lagrange, const Eigen::Matrix3d& reference_inverse) {
  const TetJacobianField g = tet_jacobian_field(tet_lagrange_to_bezier(lagrange));
  CornerStretches f;
  for (int i = 0; i < 4; ++i) f[i] = g[i] * reference_inverse;
  return f;
}

double stretch_quality(const CornerStretches& f) {
  double q = 1;
  for (const Eigen::Matrix3d& fi : f) {
    double lo = 0, hi = 0;
    extreme_singular(fi, &lo, nullptr, &hi, nullptr);
    q = std::min({q, lo, hi > 0 ? 1 / hi : 0.0});
  }
  return q;
}

std::array<StretchTerm, 8> stretch_terms(const CornerStretches& f) {
  std::array<StretchTerm, 8> terms;
  for (int i = 0; i < 4; ++i) {
    double lo = 0, hi = 0;
    Eigen::Matrix3d lo_grad, hi_grad;
    extreme_singular(f[i], &lo, &lo_grad, &hi, &hi_grad);
    terms[2 * i] = {i, lo, lo_grad};
    terms[2 * i + 1] = {i, hi > 0 ? 1 / hi : 0.0, hi > 0 ? Eigen::Matrix3d(-hi_grad / (hi * hi)) : Eigen::Matrix3d::Zero()};
  }
  return terms;
}

}  // namespace detail
}  // namespace curvemesh
