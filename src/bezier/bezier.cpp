#include "curvemesh/bezier/bezier.h"

#include <Eigen/Geometry>

namespace curvemesh {

const std::array<std::array<int, 3>, 20> kTetCubicTriples = {{
    {0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3},
    {0, 0, 1}, {0, 0, 2}, {0, 0, 3}, {0, 1, 1}, {0, 1, 2}, {0, 1, 3}, {0, 2, 2}, {0, 2, 3},
    {0, 3, 3}, {1, 1, 2}, {1, 1, 3}, {1, 2, 2}, {1, 2, 3}, {1, 3, 3}, {2, 2, 3}, {2, 3, 3},
}};

const std::array<std::array<int, 2>, 6> kTriQuadPairs = {{{0, 0}, {1, 1}, {2, 2}, {0, 1}, {1, 2}, {0, 2}}};

namespace {

// Row of control point P_{e_i + e_j} (i == j: corner).
int tet_control_row(int i, int j) { return i == j ? i : tet_edge_node(i, j); }
int tri_control_row(int i, int j) { return i == j ? i : tri_edge_node(i, j); }

double det3(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return a.dot(b.cross(c));
}

}  // namespace

Tet10Nodes tet_lagrange_to_bezier(const Tet10Nodes& lagrange) {
  Tet10Nodes p = lagrange;
  for (int k = 0; k < 6; ++k)
    p.row(4 + k) = bezier_from_lagrange(lagrange.row(kTetEdge[k][0]), lagrange.row(kTetEdge[k][1]), lagrange.row(4 + k));
  return p;
}

Tet10Nodes tet_bezier_to_lagrange(const Tet10Nodes& control) {
  Tet10Nodes m = control;
  for (int k = 0; k < 6; ++k)
    m.row(4 + k) = lagrange_from_bezier(control.row(kTetEdge[k][0]), control.row(kTetEdge[k][1]), control.row(4 + k));
  return m;
}

Points mesh_lagrange_to_bezier(const Points& nodes, const Tets10& tets) {
  Points out = nodes;
  for (Eigen::Index t = 0; t < tets.rows(); ++t)
    for (int k = 0; k < 6; ++k) {
      const int m = tets(t, 4 + k), a = tets(t, kTetEdge[k][0]), b = tets(t, kTetEdge[k][1]);
      out.row(m) = bezier_from_lagrange(nodes.row(a), nodes.row(b), nodes.row(m));
    }
  return out;
}

Tet10Nodes gather_tet(const Points& nodes, const Tets10& tets, int t) {
  Tet10Nodes x;
  for (int i = 0; i < 10; ++i) x.row(i) = nodes.row(tets(t, i));
  return x;
}

TetJacobianField tet_jacobian_field(const Tet10Nodes& control) {
  TetJacobianField g;
  for (int j = 0; j < 4; ++j) {
    const Eigen::Vector3d base = control.row(tet_control_row(j, 0)).transpose();
    for (int k = 0; k < 3; ++k)
      g[j].col(k) = 2 * (control.row(tet_control_row(j, k + 1)).transpose() - base);
  }
  return g;
}

Eigen::Matrix3d tet_jacobian_at(const TetJacobianField& g, const Eigen::Vector4d& lambda) {
  return lambda(0) * g[0] + lambda(1) * g[1] + lambda(2) * g[2] + lambda(3) * g[3];
}

TetJacobianCoefficients tet_jacobian_bezier_on(const TetJacobianField& g, const SubTet& sub) {
  std::array<Eigen::Matrix3d, 4> j;  // Jacobian at the sub-tet's corners
  for (int a = 0; a < 4; ++a) j[a] = tet_jacobian_at(g, sub.row(a).transpose());
  // Blossom b(a, b, c) = mean over permutations of det[J(a)_0, J(b)_1, J(c)_2]
  // (the 16 cross products J(b)_1 x J(c)_2 are shared by all terms).
  Eigen::Vector3d cross[4][4];
  for (int b = 0; b < 4; ++b)
    for (int c = 0; c < 4; ++c) cross[b][c] = j[b].col(1).cross(j[c].col(2));
  auto t = [&](int a, int b, int c) { return j[a].col(0).dot(cross[b][c]); };
  TetJacobianCoefficients n;
  for (int k = 0; k < 20; ++k) {
    const int a = kTetCubicTriples[k][0], b = kTetCubicTriples[k][1], c = kTetCubicTriples[k][2];
    if (a == c) {
      n[k] = t(a, a, a);
    } else if (a == b) {  // (a, a, c)
      n[k] = (t(a, a, c) + t(a, c, a) + t(c, a, a)) / 3;
    } else if (b == c) {  // (a, b, b)
      n[k] = (t(a, b, b) + t(b, a, b) + t(b, b, a)) / 3;
    } else {
      n[k] = (t(a, b, c) + t(a, c, b) + t(b, a, c) + t(b, c, a) + t(c, a, b) + t(c, b, a)) / 6;
    }
  }
  return n;
}

TetJacobianCoefficients tet_jacobian_bezier(const Tet10Nodes& control) {
  return tet_jacobian_bezier_on(tet_jacobian_field(control), SubTet::Identity());
}

double eval_tet_bezier(const TetJacobianCoefficients& n, const Eigen::Vector4d& lambda) {
  double sum = 0;
  for (int k = 0; k < 20; ++k) {
    const int a = kTetCubicTriples[k][0], b = kTetCubicTriples[k][1], c = kTetCubicTriples[k][2];
    // 3!/γ!: 1 for (i,i,i), 3 for (i,i,j), 6 for distinct.
    const double mult = (a == c) ? 1.0 : (a == b || b == c) ? 3.0 : 6.0;
    sum += n[k] * mult * lambda(a) * lambda(b) * lambda(c);
  }
  return sum;
}

std::array<SubTet, 8> subdivide(const SubTet& s) {
  auto mid = [&](int a, int b) -> Eigen::RowVector4d { return 0.5 * (s.row(a) + s.row(b)); };
  const Eigen::RowVector4d m01 = mid(0, 1), m02 = mid(0, 2), m03 = mid(0, 3), m12 = mid(1, 2),
                           m13 = mid(1, 3), m23 = mid(2, 3);
  auto make = [](const Eigen::RowVector4d& a, const Eigen::RowVector4d& b, const Eigen::RowVector4d& c,
                 const Eigen::RowVector4d& d) {
    SubTet t;
    t << a, b, c, d;
    return t;
  };
  return {make(s.row(0), m01, m02, m03), make(m01, s.row(1), m12, m13), make(m02, m12, s.row(2), m23),
          make(m03, m13, m23, s.row(3)), make(m02, m13, m01, m03),      make(m02, m13, m03, m23),
          make(m02, m13, m23, m12),      make(m02, m13, m12, m01)};
}

Eigen::Vector3d tri_straight_normal(const Tri6Nodes& x) {
  const Eigen::Vector3d e1 = (x.row(1) - x.row(0)).transpose(), e2 = (x.row(2) - x.row(0)).transpose();
  return e1.cross(e2).normalized();
}

TriJacobianCoefficients tri_jacobian_bezier(const Tri6Nodes& lagrange, const Eigen::Vector3d& n) {
  Tri6Nodes p = lagrange;
  for (int k = 0; k < 3; ++k)
    p.row(3 + k) = bezier_from_lagrange(lagrange.row(kTriEdge[k][0]), lagrange.row(kTriEdge[k][1]), lagrange.row(3 + k));
  std::array<Eigen::Matrix<double, 3, 2>, 3> g;  // J(λ) = Σ_j λ_j g[j], 3 by 2
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 2; ++k)
      g[j].col(k) = 2 * (p.row(tri_control_row(j, k + 1)) - p.row(tri_control_row(j, 0))).transpose();
  TriJacobianCoefficients out;
  for (int k = 0; k < 6; ++k) {
    const int a = kTriQuadPairs[k][0], b = kTriQuadPairs[k][1];
    out[k] = 0.5 * (det3(g[a].col(0), g[b].col(1), n) + det3(g[b].col(0), g[a].col(1), n));
  }
  return out;
}

double eval_tri_bezier(const TriJacobianCoefficients& n, const Eigen::Vector3d& lambda) {
  double sum = 0;
  for (int k = 0; k < 6; ++k) {
    const int a = kTriQuadPairs[k][0], b = kTriQuadPairs[k][1];
    sum += n[k] * (a == b ? 1.0 : 2.0) * lambda(a) * lambda(b);
  }
  return sum;
}

}  // namespace curvemesh
