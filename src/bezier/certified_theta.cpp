#include "curvemesh/bezier/certified_theta.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "curvemesh/core/error.h"
#include "curvemesh/core/parallel.h"

namespace curvemesh {

std::array<Cubic, 20> tet_coefficient_cubics(const Tet10Nodes& control0, const Tet10Nodes& displacement) {
  // G_j is linear in the control points, so G_j(θ) = G_j(P0) + θ G_j(U) (the "field" of U alone).
  // Each ordered term det[G_a(θ)_0, G_b(θ)_1, G_c(θ)_2] is a cubic in θ; f[0] = P0's field, f[1] = U's.
  const TetJacobianField f[2] = {tet_jacobian_field(control0), tet_jacobian_field(displacement)};
  Eigen::Vector3d cross[2][2][4][4];  // [x][y][b][c] = f[x][b]_1 × f[y][c]_2
  for (int x = 0; x < 2; ++x)
    for (int y = 0; y < 2; ++y)
      for (int b = 0; b < 4; ++b)
        for (int c = 0; c < 4; ++c) cross[x][y][b][c] = f[x][b].col(1).cross(f[y][c].col(2));
  Cubic term[4][4][4];  // every ordered term, shared by the permutations below
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      for (int c = 0; c < 4; ++c) {
        Cubic& q = term[a][b][c];
        q = {0, 0, 0, 0};
        for (int x = 0; x < 2; ++x)
          for (int y = 0; y < 2; ++y)
            for (int z = 0; z < 2; ++z) q[x + y + z] += f[z][a].col(0).dot(cross[x][y][b][c]);
      }
  std::array<Cubic, 20> out;
  for (int k = 0; k < 20; ++k) {
    out[k] = {0, 0, 0, 0};
    const int t[3] = {kTetCubicTriples[k][0], kTetCubicTriples[k][1], kTetCubicTriples[k][2]};
    // Blossom: mean over the 6 permutations (repeated corners give repeated terms, as they should).
    int p[3] = {0, 1, 2};
    do {
      const Cubic& q = term[t[p[0]]][t[p[1]]][t[p[2]]];
      for (int d = 0; d < 4; ++d) out[k][d] += q[d] / 6;
    } while (std::next_permutation(p, p + 3));
  }
  return out;
}

namespace {

template <class Cubics>
double certified_theta_of(const Cubics& cubics, double alpha, double t_max) {
  double m0 = std::numeric_limits<double>::infinity();
  for (const Cubic& c : cubics) m0 = std::min(m0, c[0]);
  if (!(m0 > 0)) return t_max;
  // The full step's own minimum: if the element is valid at θ = 1, a floor above that minimum
  // would forbid ever reaching the target shape (θ could only converge geometrically).
  double m1 = std::numeric_limits<double>::infinity();
  for (const Cubic& c : cubics) m1 = std::min(m1, c[0] + c[1] + c[2] + c[3]);
  const double floor = alpha * (m1 > 0 ? std::min(m0, m1) : m0);
  double theta = t_max;
  for (const Cubic& c : cubics) {
    // Cheap exclusion: |c1 θ + c2 θ² + c3 θ³| < c0 - floor on [0, θ] means no crossing.
    const double reach = theta * (std::abs(c[1]) + theta * (std::abs(c[2]) + theta * std::abs(c[3])));
    if (reach < 0.5 * (c[0] - floor)) continue;
    const Crossing cr = bracket_first_crossing(c, floor, theta);
    if (cr.found) theta = std::min(theta, cr.before);
  }
  return theta;
}

}  // namespace

double tet_certified_theta(const std::array<Cubic, 20>& cubics, double alpha, double t_max) {
  return certified_theta_of(cubics, alpha, t_max);
}

double tet_certified_theta(const std::vector<Cubic>& cubics, double alpha, double t_max) {
  return certified_theta_of(cubics, alpha, t_max);
}

std::vector<Cubic> tet_coefficient_cubics(const TetBasis& b, const ElementPoints& control0,
                                          const ElementPoints& displacement) {
  // As tet_jacobian_coefficients, with every derivative control point D(θ) = D(P0) + θ D(U):
  // d[0] from P0, d[1] from U; the product of three picks the power of θ.
  const std::size_t nb = b.derivative.size();
  const ElementPoints* source[2] = {&control0, &displacement};
  std::vector<Eigen::Vector3d> d[2][3];
  for (int x = 0; x < 2; ++x)
    for (int k = 0; k < 3; ++k) d[x][k].resize(nb);
  for (std::size_t i = 0; i < nb; ++i) {
    const std::array<int, 4>& r = b.derivative_rows[i];
    for (int x = 0; x < 2; ++x) {
      const ElementPoints& c = *source[x];
      for (int k = 0; k < 3; ++k)
        d[x][k][i] = b.derivative_weight[i] * (c.row(r[k + 1]) - c.row(r[0])).transpose();
    }
  }
  std::vector<Eigen::Vector3d> cross[2][2];
  for (int x = 0; x < 2; ++x)
    for (int y = 0; y < 2; ++y) {
      cross[x][y].resize(nb * nb);
      for (std::size_t j = 0; j < nb; ++j)
        for (std::size_t k = 0; k < nb; ++k) cross[x][y][j * nb + k] = d[x][1][j].cross(d[y][2][k]);
    }
  std::vector<Cubic> out(b.jacobian.size(), Cubic{0, 0, 0, 0});
  for (std::size_t i = 0; i < nb; ++i)
    for (std::size_t j = 0; j < nb; ++j)
      for (std::size_t k = 0; k < nb; ++k) {
        MultiIndex g = b.derivative[i];
        for (int c = 0; c < 4; ++c) g[c] += b.derivative[j][c] + b.derivative[k][c];
        Cubic& q = out[static_cast<std::size_t>(b.jacobian_rank(g))];
        for (int x = 0; x < 2; ++x)
          for (int y = 0; y < 2; ++y)
            for (int z = 0; z < 2; ++z) q[x + y + z] += d[z][0][i].dot(cross[x][y][j * nb + k]);
      }
  for (std::size_t g = 0; g < out.size(); ++g)
    for (double& v : out[g]) v *= b.jacobian_scale[g];
  return out;
}

namespace {

// The mesh-wide θ over `tets` (any column count), `cubics(t)` giving element t's coefficient cubics.
template <class Tets, class ElementCubics>
CertifiedTheta theta_each(const Points& control0, const Points& displacement, const Tets& tets, double alpha,
                          double t_max, int threads, bool with_element_theta, const ElementCubics& cubics_of) {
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
  parallel_for(nt, threads, [&](long long begin, long long end) {
    for (long long t = begin; t < end; ++t) {
      const auto cubics = cubics_of(static_cast<Eigen::Index>(t));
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
  if (with_element_theta) r.element_theta = std::move(theta);
  return r;
}

}  // namespace

CertifiedTheta certified_theta_detail(const Points& control0, const Points& displacement, const Tets10& tets,
                                      double alpha, double t_max, int threads, bool with_element_theta) {
  return theta_each(control0, displacement, tets, alpha, t_max, threads, with_element_theta, [&](Eigen::Index t) {
    return tet_coefficient_cubics(gather_tet(control0, tets, static_cast<int>(t)),
                                  gather_tet(displacement, tets, static_cast<int>(t)));
  });
}

CertifiedTheta certified_theta_detail(const Points& control0, const Points& displacement, const ElementIndices& tets,
                                      const TetBasis& basis, double alpha, double t_max, int threads,
                                      bool with_element_theta) {
  CURVEMESH_VERIFY(tets.cols() == tet_node_count(basis.order), Stage::quality, ExitCode::usage,
                   "certified_theta: " << tets.cols() << " nodes per tet for order " << basis.order);
  return theta_each(control0, displacement, tets, alpha, t_max, threads, with_element_theta, [&](Eigen::Index t) {
    return tet_coefficient_cubics(basis, gather_element(control0, tets, t), gather_element(displacement, tets, t));
  });
}

double certified_theta(const Points& control0, const Points& displacement, const Tets10& tets, double alpha,
                       double t_max) {
  return certified_theta_detail(control0, displacement, tets, alpha, t_max).theta;
}

}  // namespace curvemesh
