#include "curvemesh/curving/theta.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <mutex>

#include "curvemesh/core/parallel.h"

namespace curvemesh {

Cubic moving_tet_volume(const Eigen::Matrix<double, 4, 3>& x, const Eigen::Matrix<double, 4, 3>& u) {
  Eigen::Vector3d e[3], f[3];
  for (int k = 0; k < 3; ++k) {
    e[k] = (x.row(k + 1) - x.row(0)).transpose();
    f[k] = (u.row(k + 1) - u.row(0)).transpose();
  }
  auto det = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    return a.cross(b).dot(c);
  };
  // det(e + θ f) expanded by multilinearity.
  Cubic c;
  c[0] = det(e[0], e[1], e[2]) / 6.0;
  c[1] = (det(f[0], e[1], e[2]) + det(e[0], f[1], e[2]) + det(e[0], e[1], f[2])) / 6.0;
  c[2] = (det(e[0], f[1], f[2]) + det(f[0], e[1], f[2]) + det(f[0], f[1], e[2])) / 6.0;
  c[3] = det(f[0], f[1], f[2]) / 6.0;
  return c;
}

double paper_theta(const Points& points, const Points& displacement, const Tets& tets, double level,
                   double theta_max, int threads, int* argmin) {
  const long long n = tets.rows();
  // (θ, tet index) is minimised lexicographically: a total order, so the result does not depend
  // on the thread count or on the order in which chunks finish.
  std::mutex mutex;
  double theta = theta_max;
  int arg = -1;
  parallel_for(n, threads, [&](long long b, long long e) {
    double local = theta_max;
    int local_arg = -1;
    Eigen::Matrix<double, 4, 3> x, u;
    for (long long t = b; t < e; ++t) {
      for (int k = 0; k < 4; ++k) {
        x.row(k) = points.row(tets(t, k));
        u.row(k) = displacement.row(tets(t, k));
      }
      if (u.cwiseAbs().maxCoeff() == 0) continue;
      const Cubic c = moving_tet_volume(x, u);
      double th;
      if (c[0] <= level) {
        th = 0;
      } else {
        // Cheap rejection: |p(θ) - c0| <= |c1| θ + |c2| θ² + |c3| θ³ < c0 - level on [0, local].
        const double bound = std::abs(c[1]) * local + std::abs(c[2]) * local * local +
                             std::abs(c[3]) * local * local * local;
        if (bound < c[0] - level) continue;
        const Crossing cr = bracket_first_crossing(c, level, local);
        if (!cr.found) continue;
        th = cr.before;
      }
      if (th < local || (th == local && local_arg < 0)) {
        local = th;
        local_arg = static_cast<int>(t);
      }
    }
    if (local_arg < 0) return;
    std::lock_guard<std::mutex> lock(mutex);
    if (local < theta || (local == theta && (arg < 0 || local_arg < arg))) {
      theta = local;
      arg = local_arg;
    }
  }, 4096);  // large chunks: the rejection test uses the chunk's running minimum
  if (argmin) *argmin = arg;
  return theta;
}

}  // namespace curvemesh
