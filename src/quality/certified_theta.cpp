#include "curvemesh/quality/certified_theta.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <vector>

#include "curvemesh/core/error.h"
#include "quality/parallel.h"

namespace curvemesh {
namespace {

double det3(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) { return a.dot(b.cross(c)); }

// det[a0 + θ v0, a1 + θ v1, a2 + θ v2] as a cubic in θ, added to `out` with weight w.
void add_det_cubic(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, const Eigen::Vector3d& a2,
                   const Eigen::Vector3d& v0, const Eigen::Vector3d& v1, const Eigen::Vector3d& v2, double w,
                   Cubic& out) {
  out[0] += w * det3(a0, a1, a2);
  out[1] += w * (det3(v0, a1, a2) + det3(a0, v1, a2) + det3(a0, a1, v2));
  out[2] += w * (det3(a0, v1, v2) + det3(v0, a1, v2) + det3(v0, v1, a2));
  out[3] += w * det3(v0, v1, v2);
}

}  // namespace

std::array<Cubic, 20> tet_coefficient_cubics(const Tet10Nodes& control0, const Tet10Nodes& displacement) {
  // G_j is linear in the control points, so G_j(θ) = G_j(P0) + θ G_j(U) (the "field" of U alone).
  const TetJacobianField g = tet_jacobian_field(control0), u = tet_jacobian_field(displacement);
  std::array<Cubic, 20> out;
  for (int k = 0; k < 20; ++k) {
    out[k] = {0, 0, 0, 0};
    const int t[3] = {kTetCubicTriples[k][0], kTetCubicTriples[k][1], kTetCubicTriples[k][2]};
    // Blossom: mean over the 6 permutations of det[G_{p0}.col0, G_{p1}.col1, G_{p2}.col2].
    int p[3] = {0, 1, 2};
    do {
      const int a = t[p[0]], b = t[p[1]], c = t[p[2]];
      add_det_cubic(g[a].col(0), g[b].col(1), g[c].col(2), u[a].col(0), u[b].col(1), u[c].col(2), 1.0 / 6, out[k]);
    } while (std::next_permutation(p, p + 3));
  }
  return out;
}

double tet_certified_theta(const std::array<Cubic, 20>& cubics, double alpha, double t_max) {
  double m0 = std::numeric_limits<double>::infinity();
  for (const Cubic& c : cubics) m0 = std::min(m0, c[0]);
  if (!(m0 > 0)) return t_max;
  const double floor = alpha * m0;
  double theta = t_max;
  for (const Cubic& c : cubics) {
    const Crossing cr = bracket_first_crossing(c, floor, theta);
    if (cr.found) theta = std::min(theta, cr.before);
  }
  return theta;
}

CertifiedTheta certified_theta_detail(const Points& control0, const Points& displacement, const Tets10& tets,
                                      double alpha, double t_max, int threads) {
  CURVEMESH_VERIFY(alpha >= 0 && alpha < 1, Stage::quality, ExitCode::usage, "certified_theta: alpha=" << alpha << " not in [0,1)");
  CURVEMESH_VERIFY(t_max > 0, Stage::quality, ExitCode::usage, "certified_theta: t_max=" << t_max << " must be > 0");
  CURVEMESH_VERIFY(control0.rows() == displacement.rows(), Stage::quality, ExitCode::usage,
                   "certified_theta: " << control0.rows() << " control points but " << displacement.rows()
                                       << " displacements");
  const Eigen::Index nt = tets.rows();
  if (nt > 0) {
    CURVEMESH_VERIFY(tets.minCoeff() >= 0 && tets.maxCoeff() < control0.rows(), Stage::quality, ExitCode::usage,
                     "certified_theta: node index out of range");
  }
  std::vector<double> theta(nt, t_max);
  std::vector<char> skipped(nt, 0);
  detail::parallel_for(nt, threads, [&](long begin, long end, int) {
    for (long t = begin; t < end; ++t) {
      const auto cubics = tet_coefficient_cubics(gather_tet(control0, tets, static_cast<int>(t)),
                                                 gather_tet(displacement, tets, static_cast<int>(t)));
      double m0 = std::numeric_limits<double>::infinity();
      for (const Cubic& c : cubics) m0 = std::min(m0, c[0]);
      skipped[t] = !(m0 > 0);
      theta[t] = tet_certified_theta(cubics, alpha, t_max);
    }
  });
  CertifiedTheta r;
  r.theta = t_max;
  for (Eigen::Index t = 0; t < nt; ++t) {
    r.skipped += skipped[t];
    if (theta[t] < r.theta) r.theta = theta[t], r.limiting_element = static_cast<int>(t);
  }
  return r;
}

double certified_theta(const Points& control0, const Points& displacement, const Tets10& tets, double alpha,
                       double t_max) {
  return certified_theta_detail(control0, displacement, tets, alpha, t_max).theta;
}

}  // namespace curvemesh
