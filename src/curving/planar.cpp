#include "curvemesh/curving/planar.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "curvemesh/bezier/bezier.h"
#include "curvemesh/bezier/certified_theta.h"
#include "curvemesh/core/error.h"
#include "curvemesh/curving/control_net.h"
#include "curvemesh/curving/elasticity.h"

namespace curvemesh {
namespace {

using Points2 = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

Tri6Nodes gather(const Points& nodes, const Tris6& t, Eigen::Index f) {
  Tri6Nodes x;
  for (int k = 0; k < 6; ++k) x.row(k) = nodes.row(t(f, k));
  return x;
}

// In-plane coordinates (e1, e2) of the nodes, e1 x e2 = normal.
struct PlaneFrame {
  Eigen::Vector3d e1, e2, n;
  explicit PlaneFrame(const Eigen::Vector3d& normal) : n(normal.normalized()) {
    const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    e1 = (a - a.dot(n) * n).normalized();
    e2 = n.cross(e1);
  }
  Points2 to2d(const Points& p) const {
    Points2 q(p.rows(), 2);
    for (Eigen::Index i = 0; i < p.rows(); ++i) q.row(i) << p.row(i).dot(e1.transpose()), p.row(i).dot(e2.transpose());
    return q;
  }
};

// Lagrange <-> Bézier on the mid-node rows of a P2 triangle mesh (corners are shared).
Points2 control_from_lagrange(const Points2& x, const Tris6& t) {
  Points2 p = x;
  for (Eigen::Index f = 0; f < t.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      p.row(t(f, 3 + k)) = 2 * x.row(t(f, 3 + k)) - 0.5 * (x.row(t(f, kTriEdge[k][0])) + x.row(t(f, kTriEdge[k][1])));
  return p;
}
Points2 lagrange_from_control(const Points2& p, const Tris6& t) {
  Points2 x = p;
  for (Eigen::Index f = 0; f < t.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      x.row(t(f, 3 + k)) = 0.5 * p.row(t(f, 3 + k)) + 0.25 * (p.row(t(f, kTriEdge[k][0])) + p.row(t(f, kTriEdge[k][1])));
  return x;
}

// det J coefficients of triangle f of the 2D control net p (2D Jacobian: normal +z).
TriJacobianCoefficients coefficients(const Points2& p, const Tris6& t, Eigen::Index f) {
  Tri6Nodes x = Tri6Nodes::Zero();
  for (int k = 0; k < 6; ++k) x.block<1, 2>(k, 0) = p.row(t(f, k));
  for (int k = 0; k < 3; ++k)
    x.row(3 + k) = lagrange_from_bezier(x.row(kTriEdge[k][0]), x.row(kTriEdge[k][1]), x.row(3 + k));
  return tri_jacobian_bezier(x, Eigen::Vector3d::UnitZ());
}

// The 4 sub-triangles of each element's control net (#F*4 by 3 node ids).
Tris sub_triangles(const Tris6& t) {
  const auto local = local_sub_tris();
  Tris s(4 * t.rows(), 3);
  for (Eigen::Index f = 0; f < t.rows(); ++f)
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 3; ++k) s(4 * f + i, k) = t(f, local(i, k));
  return s;
}

double signed_area(const Points2& p, int a, int b, int c) {
  const Eigen::RowVector2d u = p.row(b) - p.row(a), v = p.row(c) - p.row(a);
  return 0.5 * (u.x() * v.y() - u.y() * v.x());
}

// Plane-strain P1 elasticity on the sub-triangles at positions p (a sub-triangle flattened below
// a tenth of its area in `reference` is assembled on its reference shape), solved for the free
// nodes with the fixed ones displaced by g.
Points2 solve_elasticity(const Tris& sub, const Points2& p, const Points2& reference, const std::vector<char>& fixed,
                         const Points2& g, const ElasticityOptions& e) {
  double lambda = 0, mu = 0;
  lame_coefficients(e.young, e.poisson, &lambda, &mu);
  Eigen::Matrix3d D;
  D << lambda + 2 * mu, lambda, 0, lambda, lambda + 2 * mu, 0, 0, 0, mu;
  const Eigen::Index n = p.rows();
  std::vector<int> dof(n, -1);
  int free = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    if (!fixed[i]) dof[i] = free++;
  double mean_area = 0;
  for (Eigen::Index s = 0; s < sub.rows(); ++s) mean_area += std::abs(signed_area(reference, sub(s, 0), sub(s, 1), sub(s, 2)));
  mean_area /= std::max<Eigen::Index>(sub.rows(), 1);
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * free);
  for (Eigen::Index s = 0; s < sub.rows(); ++s) {
    const int v[3] = {sub(s, 0), sub(s, 1), sub(s, 2)};
    const double a_ref = signed_area(reference, v[0], v[1], v[2]);
    const Points2& at = signed_area(p, v[0], v[1], v[2]) > 0.1 * a_ref ? p : reference;
    const double area = signed_area(at, v[0], v[1], v[2]);
    if (!(area > 0)) continue;
    Eigen::Matrix<double, 3, 6> B = Eigen::Matrix<double, 3, 6>::Zero();
    for (int i = 0; i < 3; ++i) {
      const int j = v[(i + 1) % 3], k = v[(i + 2) % 3];
      const double bi = (at(j, 1) - at(k, 1)) / (2 * area), ci = (at(k, 0) - at(j, 0)) / (2 * area);
      B(0, 2 * i) = bi, B(1, 2 * i + 1) = ci, B(2, 2 * i) = ci, B(2, 2 * i + 1) = bi;
    }
    const Eigen::Matrix<double, 6, 6> K = (mean_area / area) * area * B.transpose() * D * B;
    for (int i = 0; i < 6; ++i) {
      const int ni = v[i / 2];
      if (fixed[ni]) continue;
      const int row = 2 * dof[ni] + i % 2;
      for (int j = 0; j < 6; ++j) {
        const int nj = v[j / 2];
        if (fixed[nj]) rhs(row) -= K(i, j) * g(nj, j % 2);
        else triplets.emplace_back(row, 2 * dof[nj] + j % 2, K(i, j));
      }
    }
  }
  Points2 u = g;
  if (free == 0) return u;
  Eigen::SparseMatrix<double> A(2 * free, 2 * free);
  A.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  CURVEMESH_VERIFY(solver.info() == Eigen::Success, Stage::curving, ExitCode::curving,
                   "curving: the 2D elasticity matrix cannot be factorised");
  const Eigen::VectorXd x = solver.solve(rhs);
  for (Eigen::Index i = 0; i < n; ++i)
    if (!fixed[i]) u.row(i) << x(2 * dof[i]), x(2 * dof[i] + 1);
  return u;
}

// The largest θ in (0, 1] keeping every element's coefficients above its floor (certified_theta.h).
double certified_step(const Points2& p, const Points2& u, const Tris6& t, double alpha) {
  double theta = 1;
  const Points2 half = p + 0.5 * u, full = p + u;
  for (Eigen::Index f = 0; f < t.rows(); ++f) {
    const TriJacobianCoefficients c0 = coefficients(p, t, f), ch = coefficients(half, t, f), c1 = coefficients(full, t, f);
    std::vector<Cubic> q(6);
    for (int k = 0; k < 6; ++k) {  // exact: each coefficient is quadratic in θ
      const double c2 = 2 * (c1[k] - 2 * ch[k] + c0[k]);
      q[k] = {c0[k], c1[k] - c0[k] - c2, c2, 0.0};
    }
    theta = std::min(theta, tet_certified_theta(q, alpha, theta));
  }
  return theta;
}

}  // namespace

std::vector<double> triangle_jacobian_ratios(const Points& nodes, const Tris6& triangles,
                                             const std::vector<Eigen::Vector3d>& normals) {
  std::vector<double> ratio(triangles.rows());
  for (Eigen::Index f = 0; f < triangles.rows(); ++f) {
    const Tri6Nodes x = gather(nodes, triangles, f);
    const TriJacobianCoefficients c = tri_jacobian_bezier(x, normals[f]);
    const double straight = (x.row(1) - x.row(0)).cross(x.row(2) - x.row(0)).norm();
    ratio[f] = straight > 0 ? *std::min_element(c.begin(), c.end()) / straight : -1;
  }
  return ratio;
}

PlanarCurvingReport curve_planar(const Tris6& triangles, const std::vector<char>& fixed, const Points& targets,
                                 const Eigen::Vector3d& normal, const CurvingOptions& options, Points* nodes) {
  const PlaneFrame frame(normal);
  const Tris sub = sub_triangles(triangles);
  Points2 p = control_from_lagrange(frame.to2d(*nodes), triangles);
  const Points2 goal = control_from_lagrange(frame.to2d(targets), triangles);
  const Points2 reference = p;
  const double diagonal = (p.colwise().maxCoeff() - p.colwise().minCoeff()).norm();
  PlanarCurvingReport report;
  auto gap = [&] {
    double g = 0;
    for (Eigen::Index i = 0; i < p.rows(); ++i)
      if (fixed[i]) g = std::max(g, (goal.row(i) - p.row(i)).norm());
    return g;
  };
  while (true) {
    report.gap_max = gap();
    if (report.gap_max <= options.gap_tolerance_rel * diagonal) {
      report.converged = true;
      report.stop_reason = StopReason::converged;
      break;
    }
    if (report.iterations >= options.max_iterations) {
      report.stop_reason = StopReason::max_iterations;
      break;
    }
    check_deadline(options.deadline, Stage::curving, "2D elasticity loop");
    Points2 g = Points2::Zero(p.rows(), 2);
    for (Eigen::Index i = 0; i < p.rows(); ++i)
      if (fixed[i]) g.row(i) = goal.row(i) - p.row(i);
    const Points2 u = solve_elasticity(sub, p, reference, fixed, g, options.elasticity);
    const double theta = certified_step(p, u, triangles, options.alpha);
    ++report.iterations;
    report.theta.push_back(theta);
    if (theta < options.min_theta) {
      report.stop_reason = StopReason::stalled;
      break;
    }
    p += theta * u;
    if (theta == 1)
      for (Eigen::Index i = 0; i < p.rows(); ++i)
        if (fixed[i]) p.row(i) = goal.row(i);
  }
  const Points2 x = lagrange_from_control(p, triangles);
  const Eigen::RowVector3d offset = nodes->row(0).dot(frame.n.transpose()) * frame.n.transpose();
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    if (fixed[i] && report.converged) {
      nodes->row(i) = targets.row(i);  // exactly on the CAD
    } else {
      nodes->row(i) = offset + x(i, 0) * frame.e1.transpose() + x(i, 1) * frame.e2.transpose();
    }
  }
  return report;
}

}  // namespace curvemesh
