#include "curvemesh/bezier/order_p.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <functional>

#include "curvemesh/bezier/bezier.h"
#include "curvemesh/core/error.h"

namespace curvemesh {
namespace {

MultiIndex unit(int i, int weight) {
  MultiIndex a{0, 0, 0, 0};
  a[i] = weight;
  return a;
}

MultiIndex plus(MultiIndex a, const MultiIndex& b) {
  for (int i = 0; i < 4; ++i) a[i] += b[i];
  return a;
}

// Gmsh's recursive ordering (see the header); q = 0 is the single point.
void gmsh_triangle(int q, const std::array<int, 3>& corner, const MultiIndex& shift, std::vector<MultiIndex>& out) {
  auto at = [&](int w0, int w1, int w2) {
    MultiIndex a = shift;
    a[corner[0]] += w0, a[corner[1]] += w1, a[corner[2]] += w2;
    out.push_back(a);
  };
  if (q == 0) return at(0, 0, 0);
  at(q, 0, 0), at(0, q, 0), at(0, 0, q);
  static constexpr int kEdge[3][2] = {{0, 1}, {1, 2}, {2, 0}};
  for (const auto& e : kEdge)
    for (int k = 1; k < q; ++k) {
      std::array<int, 3> w{0, 0, 0};
      w[e[0]] = q - k, w[e[1]] = k;
      at(w[0], w[1], w[2]);
    }
  if (q >= 3) {
    MultiIndex inner = shift;
    for (int c : corner) inner[c] += 1;
    gmsh_triangle(q - 3, corner, inner, out);
  }
}

// The sub-entity order of one format's tets: edges (each from its first to its second corner) and
// faces (interior nodes as a triangle in that corner order).
struct TetConvention {
  const int (*edge)[2];  // 6 edges
  std::array<std::array<int, 3>, 4> face;
};
constexpr TetConvention kGmshTet = {kTetEdge, {{{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {3, 1, 2}}}};
// vtkHigherOrderTetra: edges as vtkTetra's (01 12 20 03 13 23), faces 013 231 032 021 (read off
// vtkLagrangeTetra::ToBarycentricIndex; tests/test_io_orderp.cpp checks the whole order against
// python3-vtk9 up to order 8).
constexpr int kVtkTetEdge[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
constexpr TetConvention kVtkTet = {kVtkTetEdge, {{{0, 1, 3}, {2, 3, 1}, {0, 3, 2}, {0, 2, 1}}}};

void recursive_tet(const TetConvention& c, int q, const MultiIndex& shift, std::vector<MultiIndex>& out) {
  if (q == 0) return out.push_back(shift);
  for (int i = 0; i < 4; ++i) out.push_back(plus(shift, unit(i, q)));
  for (int j = 0; j < 6; ++j)
    for (int k = 1; k < q; ++k) out.push_back(plus(shift, plus(unit(c.edge[j][0], q - k), unit(c.edge[j][1], k))));
  if (q >= 3)
    for (const auto& f : c.face) {
      MultiIndex inner = shift;
      for (int corner : f) inner[corner] += 1;
      gmsh_triangle(q - 3, f, inner, out);
    }
  if (q >= 4) recursive_tet(c, q - 4, plus(shift, {1, 1, 1, 1}), out);
}

double factorial(int n) {
  double f = 1;
  for (int i = 2; i <= n; ++i) f *= i;
  return f;
}

double multinomial(const MultiIndex& a) {
  return factorial(a[0] + a[1] + a[2] + a[3]) / (factorial(a[0]) * factorial(a[1]) * factorial(a[2]) * factorial(a[3]));
}

SimplexConversion make_conversion(int p, std::vector<MultiIndex> nodes) {
  SimplexConversion c;
  c.order = p;
  const auto n = static_cast<Eigen::Index>(nodes.size());
  c.to_lagrange.resize(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector4d at = Eigen::Vector4d(nodes[i][0], nodes[i][1], nodes[i][2], nodes[i][3]) / p;
    for (Eigen::Index j = 0; j < n; ++j) c.to_lagrange(i, j) = bernstein(nodes[j], at);
  }
  c.to_bezier = c.to_lagrange.partialPivLu().inverse();
  c.nodes = std::move(nodes);
  return c;
}

// Row of the de Casteljau (blossom) functional: the weights w with Σ w_γ N_γ = blossom of the
// degree-d polynomial N at the points `u` (d of them, barycentric).
Eigen::RowVectorXd blossom_weights(const std::vector<Eigen::Vector4d>& u, const std::vector<std::vector<MultiIndex>>& lattice,
                                   const std::vector<LatticeRank>& rank) {
  std::vector<double> w{1.0};
  for (std::size_t r = 1; r < lattice.size(); ++r) {
    std::vector<double> next(lattice[r].size(), 0.0);
    for (std::size_t a = 0; a < lattice[r - 1].size(); ++a) {
      if (w[a] == 0) continue;
      for (int k = 0; k < 4; ++k) {
        MultiIndex b = lattice[r - 1][a];
        ++b[k];
        next[static_cast<std::size_t>(rank[r](b))] += u[r - 1](k) * w[a];
      }
    }
    w = std::move(next);
  }
  return Eigen::Map<const Eigen::RowVectorXd>(w.data(), static_cast<Eigen::Index>(w.size()));
}

// The derivative control points' lattice β (|β| = p-1), their weights C(p-1; β) and the rows of
// β + e_k (k < corners) among the element's control points.
void set_derivatives(int p, int corners, const LatticeRank& node_rank, std::vector<MultiIndex>& lattice,
                     std::vector<double>& weight, std::vector<std::array<int, 4>>& rows) {
  lattice = bernstein_lattice(p - 1, corners);
  for (const MultiIndex& beta : lattice) {
    weight.push_back(multinomial(beta));
    std::array<int, 4> r{-1, -1, -1, -1};
    for (int k = 0; k < corners; ++k) r[k] = node_rank(plus(beta, unit(k, 1)));
    rows.push_back(r);
  }
}

std::array<Eigen::SparseMatrix<double, Eigen::RowMajor>, 8> child_maps(int d) {
  std::vector<std::vector<MultiIndex>> lattice;
  std::vector<LatticeRank> rank;
  for (int r = 0; r <= d; ++r) {
    lattice.push_back(bernstein_lattice(r));
    rank.emplace_back(r, lattice.back());
  }
  const std::vector<MultiIndex>& top = lattice.back();
  const auto n = static_cast<Eigen::Index>(top.size());
  const std::array<SubTet, 8> children = subdivide(SubTet::Identity());
  std::array<Eigen::SparseMatrix<double, Eigen::RowMajor>, 8> maps;
  for (int c = 0; c < 8; ++c) {
    Eigen::MatrixXd dense(n, n);
    for (Eigen::Index g = 0; g < n; ++g) {
      std::vector<Eigen::Vector4d> u;
      for (int k = 0; k < 4; ++k)
        for (int m = 0; m < top[g][k]; ++m) u.push_back(children[c].row(k).transpose());
      dense.row(g) = blossom_weights(u, lattice, rank);
    }
    maps[c] = dense.sparseView();  // drops the exact zeros only
  }
  return maps;
}

}  // namespace

int gmsh_tet_type(int p) {
  static constexpr int kType[] = {0, 4, 11, 29, 30, 31, 71, 72, 73};
  return p >= 1 && p <= 8 ? kType[p] : 0;
}

int gmsh_tri_type(int p) {
  static constexpr int kType[] = {0, 2, 9, 21, 23, 25, 42, 43, 44};
  return p >= 1 && p <= 8 ? kType[p] : 0;
}

int gmsh_line_type(int p) {
  static constexpr int kType[] = {0, 1, 8, 26, 27, 28, 62, 63, 64};
  return p >= 1 && p <= 8 ? kType[p] : 0;
}

std::vector<MultiIndex> tet_lattice(int p) {
  std::vector<MultiIndex> out;
  recursive_tet(kGmshTet, p, {0, 0, 0, 0}, out);
  return out;
}

std::vector<MultiIndex> vtk_tet_lattice(int p) {
  std::vector<MultiIndex> out;
  recursive_tet(kVtkTet, p, {0, 0, 0, 0}, out);
  return out;
}

std::vector<MultiIndex> tri_lattice(int p) {
  std::vector<MultiIndex> out;
  gmsh_triangle(p, {0, 1, 2}, {0, 0, 0, 0}, out);
  return out;
}

std::vector<MultiIndex> bernstein_lattice(int d, int corners) {
  if (d == 0) return {MultiIndex{0, 0, 0, 0}};
  std::vector<MultiIndex> out;
  for (int i = 0; i < corners; ++i) out.push_back(unit(i, d));
  std::vector<int> seq(static_cast<std::size_t>(d));
  const std::function<void(int, int)> walk = [&](int pos, int low) {
    if (pos == d) {
      if (seq.front() == seq.back()) return;  // a corner, listed first
      MultiIndex a{0, 0, 0, 0};
      for (int s : seq) ++a[s];
      out.push_back(a);
      return;
    }
    for (int v = low; v < corners; ++v) {
      seq[static_cast<std::size_t>(pos)] = v;
      walk(pos + 1, v);
    }
  };
  walk(0, 0);
  return out;
}

LatticeRank::LatticeRank(int d, const std::vector<MultiIndex>& list) : d_(d), table_((d + 1) * (d + 1) * (d + 1), -1) {
  for (std::size_t i = 0; i < list.size(); ++i) {
    const MultiIndex& a = list[i];
    table_[(a[1] * (d + 1) + a[2]) * (d + 1) + a[3]] = static_cast<int>(i);
  }
}

double bernstein(const MultiIndex& alpha, const Eigen::Vector4d& lambda) {
  double v = multinomial(alpha);
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < alpha[i]; ++k) v *= lambda(i);
  return v;
}

SimplexConversion make_tri_conversion(int p) {
  CURVEMESH_VERIFY(p >= 1 && p <= kMaxOrder, Stage::quality, ExitCode::usage,
                   "order " << p << " is out of range 1.." << kMaxOrder);
  return make_conversion(p, tri_lattice(p));
}

TetBasis make_tet_basis(int p) {
  CURVEMESH_VERIFY(p >= 1 && p <= kMaxOrder, Stage::quality, ExitCode::usage,
                   "order " << p << " is out of range 1.." << kMaxOrder);
  TetBasis b;
  b.order = p;
  b.conversion = make_conversion(p, tet_lattice(p));
  const LatticeRank node_rank(p, b.conversion.nodes);
  b.degree = 3 * (p - 1);
  b.jacobian = bernstein_lattice(b.degree);
  b.jacobian_rank = LatticeRank(b.degree, b.jacobian);
  for (const MultiIndex& g : b.jacobian) b.jacobian_scale.push_back(p * p * p / multinomial(g));
  set_derivatives(p, 4, node_rank, b.derivative, b.derivative_weight, b.derivative_rows);
  b.child = child_maps(b.degree);
  return b;
}

TriBasis make_tri_basis(int p) {
  TriBasis b;
  b.conversion = make_tri_conversion(p);
  b.degree = 2 * (p - 1);
  b.jacobian = bernstein_lattice(b.degree, 3);
  b.jacobian_rank = LatticeRank(b.degree, b.jacobian);
  for (const MultiIndex& g : b.jacobian) b.jacobian_scale.push_back(p * p / multinomial(g));
  set_derivatives(p, 3, LatticeRank(p, b.conversion.nodes), b.derivative, b.derivative_weight, b.derivative_rows);
  return b;
}

Eigen::VectorXd tri_jacobian_coefficients(const TriBasis& b, const ElementPoints& control, const Eigen::Vector3d& normal) {
  const std::size_t nb = b.derivative.size();
  std::vector<Eigen::Vector3d> d1(nb), d2n(nb);  // d2n = D_2 × n, so det[D_1, D_2, n] = D_1 · d2n
  for (std::size_t i = 0; i < nb; ++i) {
    const std::array<int, 4>& r = b.derivative_rows[i];
    const Eigen::Vector3d base = control.row(r[0]).transpose();
    d1[i] = b.derivative_weight[i] * (control.row(r[1]).transpose() - base);
    d2n[i] = b.derivative_weight[i] * (control.row(r[2]).transpose() - base).cross(normal);
  }
  Eigen::VectorXd n = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(b.jacobian.size()));
  for (std::size_t i = 0; i < nb; ++i)
    for (std::size_t j = 0; j < nb; ++j) n(b.jacobian_rank(plus(b.derivative[i], b.derivative[j]))) += d1[i].dot(d2n[j]);
  for (Eigen::Index k = 0; k < n.size(); ++k) n(k) *= b.jacobian_scale[static_cast<std::size_t>(k)];
  return n;
}

ElementPoints to_bezier(const SimplexConversion& c, const ElementPoints& lagrange) { return c.to_bezier * lagrange; }
ElementPoints to_lagrange(const SimplexConversion& c, const ElementPoints& control) { return c.to_lagrange * control; }

namespace {

// Applies `matrix` (to_bezier or to_lagrange) element by element; a shared node from its first element.
Points convert_mesh(const Eigen::MatrixXd& matrix, const Points& nodes, const ElementIndices& elements,
                    const char* what) {
  CURVEMESH_VERIFY(elements.cols() == matrix.cols(), Stage::quality, ExitCode::usage,
                   what << ": " << elements.cols() << " nodes per element for " << matrix.cols());
  Points out = nodes;
  std::vector<char> done(static_cast<std::size_t>(nodes.rows()), 0);
  for (Eigen::Index t = 0; t < elements.rows(); ++t) {
    const ElementPoints converted = matrix * gather_element(nodes, elements, t);
    for (Eigen::Index i = 0; i < elements.cols(); ++i) {
      const int n = elements(t, i);
      if (done[static_cast<std::size_t>(n)]) continue;
      done[static_cast<std::size_t>(n)] = 1;
      out.row(n) = converted.row(i);
    }
  }
  return out;
}

}  // namespace

Points mesh_to_bezier(const SimplexConversion& c, const Points& nodes, const ElementIndices& elements) {
  return convert_mesh(c.to_bezier, nodes, elements, "mesh_to_bezier");
}

Points mesh_to_lagrange(const SimplexConversion& c, const Points& control, const ElementIndices& elements) {
  return convert_mesh(c.to_lagrange, control, elements, "mesh_to_lagrange");
}

ElementPoints gather_element(const Points& nodes, const ElementIndices& elements, Eigen::Index t) {
  ElementPoints x(elements.cols(), 3);
  for (Eigen::Index i = 0; i < elements.cols(); ++i) x.row(i) = nodes.row(elements(t, i));
  return x;
}

Eigen::VectorXd tet_jacobian_coefficients(const TetBasis& b, const ElementPoints& control) {
  const std::size_t nb = b.derivative.size();
  std::vector<Eigen::Vector3d> d1(nb), d2(nb), d3(nb);
  for (std::size_t i = 0; i < nb; ++i) {
    const std::array<int, 4>& r = b.derivative_rows[i];
    const Eigen::Vector3d base = control.row(r[0]).transpose();
    const double w = b.derivative_weight[i];
    d1[i] = w * (control.row(r[1]).transpose() - base);
    d2[i] = w * (control.row(r[2]).transpose() - base);
    d3[i] = w * (control.row(r[3]).transpose() - base);
  }
  std::vector<Eigen::Vector3d> cross(nb * nb);
  for (std::size_t i = 0; i < nb; ++i)
    for (std::size_t j = 0; j < nb; ++j) cross[i * nb + j] = d2[i].cross(d3[j]);
  Eigen::VectorXd n = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(b.jacobian.size()));
  for (std::size_t i = 0; i < nb; ++i)
    for (std::size_t j = 0; j < nb; ++j) {
      const MultiIndex ij = plus(b.derivative[i], b.derivative[j]);
      for (std::size_t k = 0; k < nb; ++k)
        n(b.jacobian_rank(plus(ij, b.derivative[k]))) += d1[i].dot(cross[j * nb + k]);
    }
  for (Eigen::Index k = 0; k < n.size(); ++k) n(k) *= b.jacobian_scale[static_cast<std::size_t>(k)];
  return n;
}

Eigen::VectorXd tet_jacobian_coefficients(const TetBasis& b, const ElementPoints& control, const Eigen::VectorXd& shares,
                                          Eigen::Matrix<double, Eigen::Dynamic, 3>* slope) {
  const std::size_t nb = b.derivative.size();
  std::vector<Eigen::Vector3d> d1(nb), d2(nb), d3(nb);
  std::vector<std::array<double, 3>> rate(nb);  // the scalar variation of d1, d2, d3 per unit d
  for (std::size_t i = 0; i < nb; ++i) {
    const std::array<int, 4>& r = b.derivative_rows[i];
    const Eigen::Vector3d base = control.row(r[0]).transpose();
    const double w = b.derivative_weight[i];
    for (int k = 0; k < 3; ++k) rate[i][k] = w * (shares(r[k + 1]) - shares(r[0]));
    d1[i] = w * (control.row(r[1]).transpose() - base);
    d2[i] = w * (control.row(r[2]).transpose() - base);
    d3[i] = w * (control.row(r[3]).transpose() - base);
  }
  // d/dd of d1·(d2 × d3) with d1 -> d1 + s1 d (and so on): s1 (d2 × d3) + s2 (d3 × d1) + s3 (d1 × d2).
  std::vector<Eigen::Vector3d> c23(nb * nb), c31(nb * nb), c12(nb * nb);
  for (std::size_t i = 0; i < nb; ++i)
    for (std::size_t j = 0; j < nb; ++j) {
      c23[i * nb + j] = d2[i].cross(d3[j]);
      c31[i * nb + j] = d3[i].cross(d1[j]);
      c12[i * nb + j] = d1[i].cross(d2[j]);
    }
  const auto m = static_cast<Eigen::Index>(b.jacobian.size());
  Eigen::VectorXd n = Eigen::VectorXd::Zero(m);
  slope->setZero(m, 3);
  for (std::size_t i = 0; i < nb; ++i)
    for (std::size_t j = 0; j < nb; ++j) {
      const MultiIndex ij = plus(b.derivative[i], b.derivative[j]);
      for (std::size_t k = 0; k < nb; ++k) {
        const int g = b.jacobian_rank(plus(ij, b.derivative[k]));
        n(g) += d1[i].dot(c23[j * nb + k]);
        slope->row(g) += (rate[i][0] * c23[j * nb + k] + rate[j][1] * c31[k * nb + i] + rate[k][2] * c12[i * nb + j]).transpose();
      }
    }
  for (Eigen::Index k = 0; k < m; ++k) {
    n(k) *= b.jacobian_scale[static_cast<std::size_t>(k)];
    slope->row(k) *= b.jacobian_scale[static_cast<std::size_t>(k)];
  }
  return n;
}

double eval_bernstein(const std::vector<MultiIndex>& lattice, const Eigen::VectorXd& n, const Eigen::Vector4d& lambda) {
  double sum = 0;
  for (std::size_t k = 0; k < lattice.size(); ++k) sum += n(static_cast<Eigen::Index>(k)) * bernstein(lattice[k], lambda);
  return sum;
}

Eigen::Vector3d eval_map(const std::vector<MultiIndex>& lattice, const ElementPoints& control,
                         const Eigen::Vector4d& lambda) {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < lattice.size(); ++k)
    x += bernstein(lattice[k], lambda) * control.row(static_cast<Eigen::Index>(k)).transpose();
  return x;
}

ElementIndices tet_sub_tets(int p, int diagonal) {
  CURVEMESH_VERIFY(p >= 1 && p <= kMaxOrder && diagonal >= 0 && diagonal <= 2, Stage::quality, ExitCode::usage,
                   "tet_sub_tets: order " << p << ", diagonal " << diagonal);
  const LatticeRank rank(p, tet_lattice(p));
  using Xi = Eigen::Vector3i;  // ξ-lattice offsets (α_1, α_2, α_3)
  std::vector<std::array<Xi, 4>> cells;
  auto add = [&](std::array<Xi, 4> c) {
    const Eigen::Matrix3i m = (Eigen::Matrix3i() << c[1] - c[0], c[2] - c[0], c[3] - c[0]).finished();
    if (m.cast<double>().determinant() < 0) std::swap(c[2], c[3]);
    cells.push_back(c);
  };
  const Xi e1 = Xi::UnitX(), e2 = Xi::UnitY(), e3 = Xi::UnitZ(), all = Xi::Ones();
  static constexpr int kAxis[3] = {0, 2, 1};  // diagonal -> the unit offset it starts at
  const Xi ex = Xi::Unit(kAxis[diagonal]), ey = Xi::Unit((kAxis[diagonal] + 1) % 3), ez = Xi::Unit((kAxis[diagonal] + 2) % 3);
  for (int layer = 0; layer < 3; ++layer)  // upright, octahedra, inverted
    for (int a = 0; a < p; ++a)
      for (int b = 0; a + b < p; ++b)
        for (int c = 0; a + b + c < p; ++c) {
          const Xi v(a, b, c);
          if (layer == 0) add({v, v + e1, v + e2, v + e3});
          if (layer == 1 && a + b + c <= p - 2) {
            const std::array<Xi, 4> ring = {v + ey, v + ez, v + ex + ez, v + ex + ey};
            for (int i = 0; i < 4; ++i) add({v + ex, v + all - ex, ring[i], ring[(i + 1) % 4]});
          }
          if (layer == 2 && a + b + c <= p - 3) add({v + e1 + e2, v + e1 + e3, v + e2 + e3, v + all});
        }
  ElementIndices out(static_cast<Eigen::Index>(cells.size()), 4);
  for (std::size_t t = 0; t < cells.size(); ++t)
    for (int k = 0; k < 4; ++k) {
      const Xi& x = cells[t][k];
      out(static_cast<Eigen::Index>(t), k) = rank({p - x.sum(), x(0), x(1), x(2)});
    }
  return out;
}

ElementIndices tri_sub_tris(int p) {
  CURVEMESH_VERIFY(p >= 1 && p <= kMaxOrder, Stage::quality, ExitCode::usage, "tri_sub_tris: order " << p);
  const LatticeRank rank(p, tri_lattice(p));
  auto node = [&](int a, int b) { return rank({p - a - b, a, b, 0}); };
  std::vector<std::array<int, 3>> cells;
  for (int a = 0; a < p; ++a)
    for (int b = 0; a + b < p; ++b) cells.push_back({node(a, b), node(a + 1, b), node(a, b + 1)});
  for (int a = 0; a < p; ++a)
    for (int b = 0; a + b < p - 1; ++b) cells.push_back({node(a + 1, b), node(a + 1, b + 1), node(a, b + 1)});
  ElementIndices out(static_cast<Eigen::Index>(cells.size()), 3);
  for (std::size_t t = 0; t < cells.size(); ++t)
    for (int k = 0; k < 3; ++k) out(static_cast<Eigen::Index>(t), k) = cells[t][k];
  return out;
}

}  // namespace curvemesh
