// Linear elasticity on the control sub-mesh: patch test, solver agreement, thread independence.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "curvemesh/core/error.h"
#include "curvemesh/curving/control_net.h"
#include "curvemesh/curving/elasticity.h"
#include "curving_test_meshes.h"

namespace curvemesh {
namespace {

struct Problem {
  ControlNet net;
  Points nodes;
  std::vector<char> fixed;
};

Problem cube_problem(int n) {
  Problem p;
  const TetMesh mesh = test::cube_mesh(n);
  p.net = build_control_net(mesh);
  p.nodes = straight_control_points(mesh.vertices, p.net.edges.edges);
  p.fixed.assign(p.net.num_nodes(), 0);
  for (Eigen::Index i = 0; i < p.net.sub_tris.size(); ++i) p.fixed[p.net.sub_tris.data()[i]] = 1;
  return p;
}

TEST(CurvingElasticity, LameCoefficients) {
  double lambda, mu;
  lame_coefficients(2.0, 0.25, &lambda, &mu);
  EXPECT_DOUBLE_EQ(mu, 0.8);
  EXPECT_DOUBLE_EQ(lambda, 0.8);
}

TEST(CurvingElasticity, PatchTestReproducesLinearFields) {
  const Problem p = cube_problem(4);
  Eigen::Matrix3d A;
  A << 0.1, -0.3, 0.05, 0.2, 0.07, -0.11, -0.04, 0.13, 0.09;
  const Eigen::RowVector3d b(0.3, -0.2, 0.5);
  Points prescribed(p.nodes.rows(), 3);
  for (Eigen::Index i = 0; i < p.nodes.rows(); ++i) prescribed.row(i) = p.nodes.row(i) * A.transpose() + b;
  int interior = 0;
  for (char f : p.fixed) interior += f ? 0 : 1;
  ASSERT_GT(interior, 50);
  for (double nu : {0.0, 0.3, 0.45}) {
    for (LinearSolver solver : {LinearSolver::cholmod, LinearSolver::conjugate_gradient}) {
      ElasticityOptions options;
      options.poisson = nu;
      options.stiffness = Stiffness::uniform;  // a linear field is an exact solution only for uniform E
      options.solver = solver;
      options.cg_tolerance = 1e-14;
      ElasticitySolver elastic(p.net.sub_tets, p.net.num_nodes(), p.fixed, options);
      Points noisy = prescribed;  // free rows of the prescribed array must be ignored
      for (Eigen::Index i = 0; i < noisy.rows(); ++i)
        if (!p.fixed[i]) noisy.row(i).setConstant(1e3);
      ElasticitySolveStats stats;
      const Points u = elastic.solve(p.nodes, noisy, &stats);
      EXPECT_EQ(stats.used_cholmod, solver == LinearSolver::cholmod);
      EXPECT_EQ(stats.free_dofs, 3 * interior);
      EXPECT_LT((u - prescribed).cwiseAbs().maxCoeff(), 1e-10) << "nu=" << nu;
    }
  }
}

TEST(CurvingElasticity, SolversAgreeAndThreadCountDoesNotMatter) {
  const Problem p = cube_problem(5);  // enough free nodes (> 512) for two assembly threads
  ASSERT_GT(std::count(p.fixed.begin(), p.fixed.end(), 0), 512);
  Points prescribed = Points::Zero(p.nodes.rows(), 3);
  for (Eigen::Index i = 0; i < p.nodes.rows(); ++i) {
    const Eigen::RowVector3d x = p.nodes.row(i);
    prescribed.row(i) << 0.05 * std::sin(3 * x.y()), 0.04 * x.x() * x.z(), -0.03 * std::cos(2 * x.x() + x.y());
  }
  for (Stiffness stiffness : {Stiffness::uniform, Stiffness::inverse_volume, Stiffness::inverse_sqrt_volume}) {
    ElasticityOptions options;
    options.stiffness = stiffness;
    options.solver = LinearSolver::cholmod;
    options.threads = 1;
    ElasticitySolver one(p.net.sub_tets, p.net.num_nodes(), p.fixed, options);
    const Points u1 = one.solve(p.nodes, prescribed);
    const Points u1again = one.solve(p.nodes, prescribed);  // reuses the symbolic factorisation
    options.threads = 2;
    ElasticitySolver two(p.net.sub_tets, p.net.num_nodes(), p.fixed, options);
    const Points u2 = two.solve(p.nodes, prescribed);
    EXPECT_EQ((u1 - u2).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((u1 - u1again).cwiseAbs().maxCoeff(), 0.0);
    options.solver = LinearSolver::conjugate_gradient;
    options.cg_tolerance = 1e-12;
    for (CgPreconditioner pre :
         {CgPreconditioner::block_jacobi, CgPreconditioner::incomplete_cholesky, CgPreconditioner::diagonal}) {
      options.cg_preconditioner = pre;
      ElasticitySolver cg(p.net.sub_tets, p.net.num_nodes(), p.fixed, options);
      ElasticitySolveStats stats;
      const Points ucg = cg.solve(p.nodes, prescribed, &stats);
      EXPECT_GT(stats.cg_iterations, 0);
      EXPECT_LT((ucg - u1).cwiseAbs().maxCoeff(), 1e-8);
      // A loose solve continued by refine reaches the same solution, in fewer added iterations.
      ElasticitySolveStats loose_stats, more_stats;
      const Points loose = cg.solve(p.nodes, prescribed, &loose_stats, nullptr, 1e-2);
      EXPECT_LE(loose_stats.cg_error, 1e-2);
      EXPECT_GT((loose - u1).cwiseAbs().maxCoeff(), 1e-8);
      const Points refined = cg.refine(loose, 1e-12, &more_stats);
      EXPECT_LE(more_stats.cg_error, 1e-12);
      EXPECT_LT((refined - u1).cwiseAbs().maxCoeff(), 1e-8);
      EXPECT_GT(more_stats.cg_iterations, 0);
      EXPECT_LT(more_stats.cg_iterations, stats.cg_iterations + 5);
      if (pre == CgPreconditioner::block_jacobi) {  // ucg: 2 threads
        for (int threads : {1, 3}) {
          ElasticityOptions other = options;
          other.threads = threads;
          ElasticitySolver cgn(p.net.sub_tets, p.net.num_nodes(), p.fixed, other);
          EXPECT_EQ((cgn.solve(p.nodes, prescribed) - ucg).cwiseAbs().maxCoeff(), 0.0) << threads << " threads";
        }
      }
    }
    // The interior moves (non-trivial solution) but stays within the range of the data (maximum principle
    // does not hold exactly for elasticity, so only a loose bound).
    double interior_max = 0;
    for (Eigen::Index i = 0; i < u1.rows(); ++i)
      if (!p.fixed[i]) interior_max = std::max(interior_max, u1.row(i).norm());
    EXPECT_GT(interior_max, 1e-3);
    EXPECT_LT(interior_max, 2 * prescribed.rowwise().norm().maxCoeff());
  }
}

TEST(CurvingElasticity, InvertedElementIsRejected) {
  Problem p = cube_problem(2);
  Points prescribed = Points::Zero(p.nodes.rows(), 3);
  ElasticitySolver elastic(p.net.sub_tets, p.net.num_nodes(), p.fixed, ElasticityOptions{});  // inverse_volume
  Points nodes = p.nodes;
  for (Eigen::Index i = 0; i < nodes.rows(); ++i)
    if (!p.fixed[i]) nodes(i, 0) += 5.0;  // push an interior node far out: tets invert
  prescribed(0, 0) = 1e-3;
  EXPECT_THROW(elastic.solve(nodes, prescribed), Error);
}

// With a reference shape, the tets that flattened or inverted are assembled on it: the solve goes
// through, and the prescribed data still reaches the free nodes.
TEST(CurvingElasticity, InvertedTetsUseTheirReferenceShape) {
  Problem p = cube_problem(2);
  Points prescribed = Points::Zero(p.nodes.rows(), 3);
  ElasticitySolver elastic(p.net.sub_tets, p.net.num_nodes(), p.fixed, ElasticityOptions{});
  elastic.set_reference_shape(p.nodes, 0.01);
  Points nodes = p.nodes;
  for (Eigen::Index i = 0; i < nodes.rows(); ++i)
    if (!p.fixed[i]) nodes(i, 0) += 5.0;
  prescribed(0, 0) = 1e-3;
  Points u;
  ASSERT_NO_THROW(u = elastic.solve(nodes, prescribed));
  EXPECT_TRUE(u.allFinite());
  double interior_max = 0;
  for (Eigen::Index i = 0; i < u.rows(); ++i)
    if (!p.fixed[i]) interior_max = std::max(interior_max, u.row(i).norm());
  EXPECT_GT(interior_max, 0.0);
  EXPECT_LT(interior_max, 1e-2);
}

// Symmetric displacement gradient (strain) norm of sub-tet t.
double strain_norm(const Points& nodes, const Points& u, const Tets& tets, Eigen::Index t) {
  Eigen::Matrix3d dx, du;
  for (int k = 0; k < 3; ++k) {
    dx.col(k) = (nodes.row(tets(t, k + 1)) - nodes.row(tets(t, 0))).transpose();
    du.col(k) = (u.row(tets(t, k + 1)) - u.row(tets(t, 0))).transpose();
  }
  const Eigen::Matrix3d grad = du * dx.inverse();
  return (0.5 * (grad + grad.transpose())).norm();
}

// Per-tet stiffness factors: a common factor changes nothing (pure Dirichlet data); a large one on
// a few interior sub-tets makes them move almost rigidly.
TEST(CurvingElasticity, StiffnessFactorsStiffenTheirTets) {
  const Problem p = cube_problem(4);
  Points prescribed = Points::Zero(p.nodes.rows(), 3);
  for (Eigen::Index i = 0; i < p.nodes.rows(); ++i)
    if (p.fixed[i] && p.nodes(i, 2) > 1 - 1e-12)
      prescribed(i, 2) = 0.2 * std::sin(M_PI * p.nodes(i, 0)) * std::sin(M_PI * p.nodes(i, 1));
  ElasticityOptions options;
  options.solver = LinearSolver::cholmod;
  ElasticitySolver elastic(p.net.sub_tets, p.net.num_nodes(), p.fixed, options);
  const Points u = elastic.solve(p.nodes, prescribed);
  const Eigen::Index nt = p.net.sub_tets.rows();
  elastic.set_stiffness_factors(std::vector<double>(nt, 2.5));
  const Points same = elastic.solve(p.nodes, prescribed);
  EXPECT_LT((same - u).cwiseAbs().maxCoeff(), 1e-12);
  // The most strained sub-tets with only free nodes.
  std::vector<std::pair<double, Eigen::Index>> strained;
  for (Eigen::Index t = 0; t < nt; ++t) {
    bool free = true;
    for (int k = 0; k < 4; ++k) free = free && !p.fixed[p.net.sub_tets(t, k)];
    if (free) strained.emplace_back(strain_norm(p.nodes, u, p.net.sub_tets, t), t);
  }
  ASSERT_GE(strained.size(), 8u);
  std::sort(strained.rbegin(), strained.rend());
  std::vector<double> factors(nt, 1.0);
  for (int k = 0; k < 8; ++k) factors[strained[k].second] = 1e4;
  elastic.set_stiffness_factors(factors);
  const Points stiff = elastic.solve(p.nodes, prescribed);
  for (int k = 0; k < 8; ++k) {
    EXPECT_GT(strained[k].first, 1e-3);
    EXPECT_LT(strain_norm(p.nodes, stiff, p.net.sub_tets, strained[k].second), 0.05 * strained[k].first);
  }
  EXPECT_THROW(elastic.set_stiffness_factors(std::vector<double>(3, 1.0)), Error);
  EXPECT_THROW(elastic.set_stiffness_factors(std::vector<double>(nt, 0.0)), Error);
}

}  // namespace
}  // namespace curvemesh
