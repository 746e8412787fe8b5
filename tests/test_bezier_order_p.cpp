// Order-p Bézier simplices: Gmsh's node ordering (against gmsh itself), the Lagrange <-> Bézier
// round trip, det J's coefficients against the P2 code, finite differences and the subdivision.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <sstream>

#include "cli_support.h"
#include "curvemesh/bezier/bezier.h"
#include "curvemesh/bezier/certified_theta.h"
#include "curvemesh/bezier/order_p.h"
#include "quality_test_util.h"

using namespace curvemesh;

namespace {

const std::string kPython = "/usr/bin/python3";

// Gmsh's lattice of one element type, as multi-indices (λ_0 = order - Σ ξ-weights).
std::vector<MultiIndex> gmsh_lattice(int type) {
  const auto r = curvemesh::testing::run_command(kPython + " " + CURVEMESH_SOURCE_DIR +
                                                 "/tests/gmsh_reference_nodes.py " + std::to_string(type));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::istringstream in(r.output);
  int order = 0, dim = 0, count = 0;
  in >> order >> dim >> count;
  std::vector<MultiIndex> out;
  for (int i = 0; i < count; ++i) {
    MultiIndex a{0, 0, 0, 0};
    for (int k = 0; k < dim; ++k) in >> a[k + 1];
    a[0] = order - a[1] - a[2] - a[3];
    out.push_back(a);
  }
  EXPECT_TRUE(in) << r.output;
  return out;
}

bool have_gmsh_python() {
  return curvemesh::testing::run_command(kPython + " -c 'import gmsh'").exit_code == 0;
}

// A random order-p tet: the jittered reference tet's straight lattice, every node moved by up to
// `amplitude` (edge lengths ~1), given as Lagrange nodes.
ElementPoints random_tet(std::mt19937& rng, int p, double amplitude) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix<double, 4, 3> corner;
  corner << 0, 0, 0, 1, 0, 0, 0.3, 0.9, 0, 0.3, 0.3, 0.8;
  for (int i = 0; i < 4; ++i)
    for (int d = 0; d < 3; ++d) corner(i, d) += 0.1 * u(rng);
  const std::vector<MultiIndex> lattice = tet_lattice(p);
  ElementPoints x(static_cast<Eigen::Index>(lattice.size()), 3);
  for (std::size_t k = 0; k < lattice.size(); ++k) {
    const auto row = static_cast<Eigen::Index>(k);
    x.row(row).setZero();
    for (int i = 0; i < 4; ++i) x.row(row) += lattice[k][i] * corner.row(i) / p;
    if (lattice[k][0] != p && lattice[k][1] != p && lattice[k][2] != p && lattice[k][3] != p)
      for (int d = 0; d < 3; ++d) x(row, d) += amplitude * u(rng) / std::sqrt(3.0);
  }
  return x;
}

// det J at λ by central differences of the Bézier map.
double det_fd(const TetBasis& b, const ElementPoints& control, const Eigen::Vector4d& l) {
  const double h = 1e-6;
  Eigen::Matrix3d j;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector4d dl = Eigen::Vector4d::Zero();
    dl(k + 1) = h, dl(0) = -h;
    j.col(k) = (eval_map(b.conversion.nodes, control, l + dl) - eval_map(b.conversion.nodes, control, l - dl)) / (2 * h);
  }
  return j.determinant();
}

}  // namespace

TEST(BezierOrderP, LatticeSizesAndCoefficientCounts) {
  for (int p = 1; p <= 6; ++p) {
    EXPECT_EQ(static_cast<int>(tet_lattice(p).size()), tet_node_count(p));
    EXPECT_EQ(static_cast<int>(tri_lattice(p).size()), tri_node_count(p));
  }
  EXPECT_EQ(make_tet_basis(3).jacobian.size(), 84u);
  EXPECT_EQ(make_tet_basis(4).jacobian.size(), 220u);
  // d = 3 lists the coefficients as bezier.h's kTetCubicTriples.
  const std::vector<MultiIndex> cubic = bernstein_lattice(3);
  for (int k = 0; k < 20; ++k) {
    MultiIndex a{0, 0, 0, 0};
    for (int c : kTetCubicTriples[k]) ++a[c];
    EXPECT_EQ(cubic[k], a) << k;
  }
}

TEST(BezierOrderP, NodeOrderingIsGmshs) {
  if (!have_gmsh_python()) GTEST_SKIP() << "python3-gmsh not installed";
  for (int p = 1; p <= 6; ++p) {
    EXPECT_EQ(gmsh_lattice(gmsh_tet_type(p)), tet_lattice(p)) << "tet order " << p;
    EXPECT_EQ(gmsh_lattice(gmsh_tri_type(p)), tri_lattice(p)) << "triangle order " << p;
  }
  // P2 is core/mesh.h's order: edge node 4 + k on kTetEdge[k].
  const std::vector<MultiIndex> p2 = tet_lattice(2);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(p2[4 + k][kTetEdge[k][0]], 1);
    EXPECT_EQ(p2[4 + k][kTetEdge[k][1]], 1);
  }
}

TEST(BezierOrderP, LagrangeBezierRoundTrip) {
  std::mt19937 rng(11);
  for (int p = 1; p <= 4; ++p) {
    const TetBasis b = make_tet_basis(p);
    const SimplexConversion tri = make_tri_conversion(p);
    for (int trial = 0; trial < 20; ++trial) {
      const ElementPoints x = random_tet(rng, p, 0.3);
      const ElementPoints control = to_bezier(b.conversion, x);
      EXPECT_LT((to_lagrange(b.conversion, control) - x).norm(), 1e-12 * x.norm()) << p;
      // The Bézier map passes through the Lagrange nodes at their lattice points.
      for (std::size_t k = 0; k < b.conversion.nodes.size(); ++k) {
        const MultiIndex& a = b.conversion.nodes[k];
        const Eigen::Vector4d l = Eigen::Vector4d(a[0], a[1], a[2], a[3]) / p;
        ASSERT_LT((eval_map(b.conversion.nodes, control, l) - x.row(static_cast<Eigen::Index>(k)).transpose()).norm(),
                  1e-12) << p << " " << k;
      }
      // Triangle: random nodes in space.
      const ElementPoints face = ElementPoints::Random(static_cast<Eigen::Index>(tri.nodes.size()), 3);
      const ElementPoints tc = to_bezier(tri, face);
      EXPECT_LT((to_lagrange(tri, tc) - face).norm(), 1e-12 * face.norm()) << p;
      for (std::size_t k = 0; k < tri.nodes.size(); ++k) {
        const MultiIndex& a = tri.nodes[k];
        const Eigen::Vector4d l = Eigen::Vector4d(a[0], a[1], a[2], 0) / p;
        ASSERT_LT((eval_map(tri.nodes, tc, l) - face.row(static_cast<Eigen::Index>(k)).transpose()).norm(), 1e-12);
      }
    }
  }
  // P2: the closed form of bezier.h.
  const TetBasis b2 = make_tet_basis(2);
  for (int trial = 0; trial < 50; ++trial) {
    const Tet10Nodes x = qtest::random_curved_tet(rng, 0.4);
    const Tet10Nodes closed = tet_lagrange_to_bezier(x);
    EXPECT_LT((to_bezier(b2.conversion, x) - ElementPoints(closed)).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(BezierOrderP, P2CoefficientsEqualTheP2Code) {
  std::mt19937 rng(12);
  const TetBasis b = make_tet_basis(2);
  for (int trial = 0; trial < 300; ++trial) {
    const Tet10Nodes control = tet_lagrange_to_bezier(qtest::random_curved_tet(rng, 0.6));
    const TetJacobianCoefficients ref = tet_jacobian_bezier(control);
    const Eigen::VectorXd n = tet_jacobian_coefficients(b, control);
    ASSERT_EQ(n.size(), 20);
    for (int k = 0; k < 20; ++k) ASSERT_NEAR(n(k), ref[k], 1e-13 * (1 + std::abs(ref[k]))) << trial << " " << k;
  }
}

TEST(BezierOrderP, CoefficientsAgainstFiniteDifferences) {
  std::mt19937 rng(13);
  for (int p = 1; p <= 4; ++p) {
    const TetBasis b = make_tet_basis(p);
    for (int trial = 0; trial < 30; ++trial) {
      const ElementPoints control = to_bezier(b.conversion, random_tet(rng, p, 0.4));
      const Eigen::VectorXd n = tet_jacobian_coefficients(b, control);
      ASSERT_EQ(n.size(), (b.degree + 1) * (b.degree + 2) * (b.degree + 3) / 6);
      for (int i = 0; i < 4 && p > 1; ++i)  // corner coefficients are det J at the corners
        EXPECT_NEAR(n(i), det_fd(b, control, Eigen::Vector4d::Unit(i)), 1e-7);
      for (int s = 0; s < 10; ++s) {
        const Eigen::Vector4d l = qtest::random_lambda(rng);
        ASSERT_NEAR(eval_bernstein(b.jacobian, n, l), det_fd(b, control, l), 1e-7) << p << " " << trial;
      }
    }
  }
}

TEST(BezierOrderP, ChildCoefficientsRepresentDetJOnTheChild) {
  std::mt19937 rng(14);
  const std::array<SubTet, 8> children = subdivide(SubTet::Identity());
  for (int p = 2; p <= 4; ++p) {
    const TetBasis b = make_tet_basis(p);
    for (const auto& sparse : b.child) {  // convex combinations
      const Eigen::MatrixXd m(sparse);
      EXPECT_GE(m.minCoeff(), 0.0);
      EXPECT_LT((m.rowwise().sum().array() - 1).abs().maxCoeff(), 1e-14);
    }
    const ElementPoints control = to_bezier(b.conversion, random_tet(rng, p, 0.4));
    const Eigen::VectorXd n = tet_jacobian_coefficients(b, control);
    for (int c = 0; c < 8; ++c) {
      const Eigen::VectorXd nc = b.child[c] * n;
      for (int s = 0; s < 10; ++s) {
        const Eigen::Vector4d mu = qtest::random_lambda(rng);            // in the child
        const Eigen::Vector4d l = children[c].transpose() * mu;          // in the parent
        ASSERT_NEAR(eval_bernstein(b.jacobian, nc, mu), eval_bernstein(b.jacobian, n, l), 1e-12) << p << " " << c;
      }
    }
  }
}

TEST(BezierOrderP, CoefficientCubicsInTheta) {
  std::mt19937 rng(15);
  // P2: the P2 code's cubics.
  const TetBasis b2 = make_tet_basis(2);
  for (int trial = 0; trial < 100; ++trial) {
    const Tet10Nodes c0 = tet_lagrange_to_bezier(qtest::random_curved_tet(rng, 0.3));
    const Tet10Nodes u = tet_lagrange_to_bezier(qtest::random_curved_tet(rng, 0.3)) - c0;
    const std::array<Cubic, 20> ref = tet_coefficient_cubics(c0, u);
    const std::vector<Cubic> q = tet_coefficient_cubics(b2, c0, u);
    ASSERT_EQ(q.size(), 20u);
    for (int k = 0; k < 20; ++k)
      for (int d = 0; d < 4; ++d) ASSERT_NEAR(q[k][d], ref[k][d], 1e-12 * (1 + std::abs(ref[k][d])));
  }
  // P3, P4: the cubic at θ is the coefficient of the element moved by θ U.
  for (int p = 3; p <= 4; ++p) {
    const TetBasis b = make_tet_basis(p);
    for (int trial = 0; trial < 10; ++trial) {
      const ElementPoints c0 = to_bezier(b.conversion, random_tet(rng, p, 0.2));
      const ElementPoints u = to_bezier(b.conversion, random_tet(rng, p, 0.4)) - c0;
      const std::vector<Cubic> q = tet_coefficient_cubics(b, c0, u);
      for (double theta : {0.0, 0.3, 0.7, 1.0}) {
        const Eigen::VectorXd n = tet_jacobian_coefficients(b, c0 + theta * u);
        for (std::size_t k = 0; k < q.size(); ++k)
          ASSERT_NEAR(q[k][0] + theta * (q[k][1] + theta * (q[k][2] + theta * q[k][3])), n(static_cast<Eigen::Index>(k)),
                      1e-12 * (1 + n.cwiseAbs().maxCoeff())) << p << " " << theta;
      }
    }
  }
}

TEST(BezierOrderP, CertifiedThetaKeepsEveryCoefficientAboveTheFloor) {
  std::mt19937 rng(16);
  for (int p = 2; p <= 4; ++p) {
    const TetBasis b = make_tet_basis(p);
    const int nt = 20, n = tet_node_count(p);
    Points c0(nt * n, 3), u(nt * n, 3);
    ElementIndices tets(nt, n);
    for (int t = 0; t < nt; ++t) {
      const ElementPoints x0 = to_bezier(b.conversion, random_tet(rng, p, 0.02));
      const ElementPoints x1 = to_bezier(b.conversion, random_tet(rng, p, 0.9));  // often inverted
      for (int i = 0; i < n; ++i) c0.row(t * n + i) = x0.row(i), u.row(t * n + i) = x1.row(i) - x0.row(i), tets(t, i) = t * n + i;
    }
    const double alpha = 0.1;
    const CertifiedTheta r = certified_theta_detail(c0, u, tets, b, alpha, 1.0, 2, true);
    EXPECT_EQ(r.skipped, 0);
    EXPECT_LT(r.theta, 1.0) << "no element limited the step";
    ASSERT_EQ(r.element_theta.size(), static_cast<std::size_t>(nt));
    for (int t = 0; t < nt; ++t) {
      const ElementPoints e0 = gather_element(c0, tets, t), eu = gather_element(u, tets, t);
      const Eigen::VectorXd n0 = tet_jacobian_coefficients(b, e0), n1 = tet_jacobian_coefficients(b, e0 + eu);
      const double m1 = n1.minCoeff(), floor = alpha * (m1 > 0 ? std::min(n0.minCoeff(), m1) : n0.minCoeff());
      const double th = r.element_theta[t];
      for (int s = 0; s <= 50; ++s)  // above the floor up to θ
        ASSERT_GT(tet_jacobian_coefficients(b, e0 + (th * s / 50) * eu).minCoeff(), floor * (1 - 1e-9)) << p << " " << t;
      if (th < 1)  // and θ is the first crossing: a little further some coefficient is below it
        EXPECT_LT(tet_jacobian_coefficients(b, e0 + std::min(1.0, th * (1 + 1e-3) + 1e-6) * eu).minCoeff(), floor * (1 + 1e-6))
            << p << " " << t;
    }
  }
}

// Two curved P3 tets sharing a face (and P4, and P2 against mesh_lagrange_to_bezier): the shared
// nodes' control points computed from either tet agree, and each tet's control points are the
// mesh's.
TEST(BezierOrderP, MeshConversionIsConsistentAcrossSharedFaces) {
  std::mt19937 rng(17);
  for (int p = 2; p <= 4; ++p) {
    const TetBasis b = make_tet_basis(p);
    const std::vector<MultiIndex>& lattice = b.conversion.nodes;
    // Tet A = corners (0,1,2,3), tet B = (0,2,1,4): they share face {0,1,2}. Nodes are keyed by
    // their barycentric position over the 5 corners, so shared ones get one index.
    const Eigen::Matrix<double, 5, 3> corner =
        (Eigen::Matrix<double, 5, 3>() << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.3, 0.3, -0.9).finished();
    const int tet_corner[2][4] = {{0, 1, 2, 3}, {0, 2, 1, 4}};
    std::map<std::array<int, 5>, int> index;
    std::vector<Eigen::RowVector3d> xyz;
    ElementIndices tets(2, static_cast<Eigen::Index>(lattice.size()));
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    for (int t = 0; t < 2; ++t)
      for (std::size_t k = 0; k < lattice.size(); ++k) {
        std::array<int, 5> key{0, 0, 0, 0, 0};
        for (int i = 0; i < 4; ++i) key[tet_corner[t][i]] += lattice[k][i];
        auto [it, fresh] = index.emplace(key, static_cast<int>(xyz.size()));
        if (fresh) {
          Eigen::RowVector3d x = Eigen::RowVector3d::Zero();
          for (int i = 0; i < 5; ++i) x += key[i] * corner.row(i) / p;
          xyz.push_back(x + Eigen::RowVector3d(u(rng), u(rng), u(rng)));
        }
        tets(t, static_cast<Eigen::Index>(k)) = it->second;
      }
    Points nodes(static_cast<Eigen::Index>(xyz.size()), 3);
    for (std::size_t i = 0; i < xyz.size(); ++i) nodes.row(static_cast<Eigen::Index>(i)) = xyz[i];
    EXPECT_EQ(nodes.rows(), 2 * tet_node_count(p) - tri_node_count(p));
    const Points control = mesh_to_bezier(b.conversion, nodes, tets);
    for (int t = 0; t < 2; ++t) {
      const ElementPoints own = to_bezier(b.conversion, gather_element(nodes, tets, t));
      EXPECT_LT((own - gather_element(control, tets, t)).cwiseAbs().maxCoeff(), 1e-14) << p << " " << t;
    }
    if (p == 2) {
      const Points ref = mesh_lagrange_to_bezier(nodes, Tets10(tets));
      EXPECT_LT((ref - control).cwiseAbs().maxCoeff(), 1e-14);
    }
  }
}

TEST(BezierOrderP, TriangleJacobianCoefficients) {
  std::mt19937 rng(18);
  // P2: bezier.h's tri_jacobian_bezier (its own coefficient order, matched by multi-index).
  const TriBasis b2 = make_tri_basis(2);
  for (int trial = 0; trial < 50; ++trial) {
    const Tet10Nodes x = qtest::random_curved_tet(rng, 0.5);
    Tri6Nodes tri;
    for (int k = 0; k < 3; ++k) tri.row(k) = x.row(k), tri.row(3 + k) = x.row(4 + k);  // face 0 1 2
    const Eigen::Vector3d n = tri_straight_normal(tri);
    const TriJacobianCoefficients ref = tri_jacobian_bezier(tri, n);
    const Eigen::VectorXd c = tri_jacobian_coefficients(b2, to_bezier(b2.conversion, tri), n);
    for (int k = 0; k < 6; ++k) {
      MultiIndex a{0, 0, 0, 0};
      ++a[kTriQuadPairs[k][0]], ++a[kTriQuadPairs[k][1]];
      const auto at = std::find(b2.jacobian.begin(), b2.jacobian.end(), a) - b2.jacobian.begin();
      ASSERT_NEAR(c(at), ref[k], 1e-13 * (1 + std::abs(ref[k]))) << trial << " " << k;
    }
  }
  // P1..P4: against finite differences of the map, for a curved triangle in space.
  for (int p = 1; p <= 4; ++p) {
    const TriBasis b = make_tri_basis(p);
    ASSERT_EQ(static_cast<int>(b.jacobian.size()), tri_node_count(2 * (p - 1)));
    for (int trial = 0; trial < 20; ++trial) {
      ElementPoints x(static_cast<Eigen::Index>(b.conversion.nodes.size()), 3);
      std::uniform_real_distribution<double> u(-0.1, 0.1);
      for (std::size_t k = 0; k < b.conversion.nodes.size(); ++k) {
        const MultiIndex& a = b.conversion.nodes[k];
        x.row(static_cast<Eigen::Index>(k)) << double(a[1]) / p + u(rng), double(a[2]) / p + u(rng), u(rng);
      }
      const ElementPoints control = to_bezier(b.conversion, x);
      const Eigen::Vector3d n(0.1, -0.2, 1.0);
      const Eigen::VectorXd c = tri_jacobian_coefficients(b, control, n);
      for (int s = 0; s < 10; ++s) {
        Eigen::Vector4d l = qtest::random_lambda(rng);
        l(3) = 0, l /= l.sum();
        const double h = 1e-6;
        Eigen::Vector3d col[2];
        for (int k = 0; k < 2; ++k) {
          Eigen::Vector4d dl = Eigen::Vector4d::Zero();
          dl(k + 1) = h, dl(0) = -h;
          col[k] = (eval_map(b.conversion.nodes, control, l + dl) - eval_map(b.conversion.nodes, control, l - dl)) / (2 * h);
        }
        ASSERT_NEAR(eval_bernstein(b.jacobian, c, l), col[0].cross(col[1]).dot(n), 1e-7) << p << " " << trial;
      }
    }
  }
}
