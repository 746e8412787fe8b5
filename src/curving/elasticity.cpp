#include "curvemesh/curving/elasticity.h"

#include <Eigen/CholmodSupport>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/Sparse>
#include <algorithm>
#include <functional>
#include <cmath>

#include "curvemesh/core/error.h"
#include "curvemesh/core/log.h"
#include "curvemesh/core/parallel.h"

namespace curvemesh {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

void lame_coefficients(double young, double poisson, double* lambda, double* mu) {
  *lambda = young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
  *mu = young / (2.0 * (1.0 + poisson));
}

struct ElasticitySolver::Impl {
  ElasticityOptions options;
  Tets tets;
  int num_nodes = 0;
  std::vector<int> free_index;   // node -> free index, -1 when fixed
  std::vector<int> free_nodes;   // free index -> node
  std::vector<long long> inc_start;  // free index -> range in inc_tet
  std::vector<int> inc_tet;          // incident tets of each free node, increasing
  std::vector<int> nb_start;         // free index -> range in nb (free neighbours incl. itself)
  std::vector<int> nb;               // sorted free indices
  SparseMatrix matrix;               // full symmetric, fixed pattern
  bool use_cholmod = false;
  std::unique_ptr<Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower>> cholmod;
  bool analyzed = false;
  Eigen::VectorXd rhs;     // of the last solve (kept for refine)
  bool assembled = false;
  Points reference;        // set_reference_shape (empty: none)
  Eigen::VectorXd reference_det;  // #tets, det of each tet's edge matrix at `reference`
  double reference_fraction = 0;
  std::vector<double> stiffness_factor;  // #tets or empty (all 1)

  void build_pattern();
  // Iterative solve of matrix x = rhs from x (in/out) down to `tolerance`.
  void iterate(Eigen::VectorXd& x, double tolerance, ElasticitySolveStats& stats);
  void assemble(const Points& nodes, const Points& prescribed, Eigen::VectorXd* rhs);
};

void ElasticitySolver::Impl::build_pattern() {
  const int nfree = static_cast<int>(free_nodes.size());
  // Node -> tet incidence for the free nodes (counting sort keeps tets in increasing order).
  inc_start.assign(nfree + 1, 0);
  for (Eigen::Index t = 0; t < tets.rows(); ++t)
    for (int k = 0; k < 4; ++k) {
      const int f = free_index[tets(t, k)];
      if (f >= 0) ++inc_start[f + 1];
    }
  for (int f = 0; f < nfree; ++f) inc_start[f + 1] += inc_start[f];
  inc_tet.resize(inc_start[nfree]);
  {
    std::vector<long long> fill(inc_start.begin(), inc_start.end() - 1);
    for (Eigen::Index t = 0; t < tets.rows(); ++t)
      for (int k = 0; k < 4; ++k) {
        const int f = free_index[tets(t, k)];
        if (f >= 0) inc_tet[fill[f]++] = static_cast<int>(t);
      }
  }
  // Free neighbours of each free node: deduplicated with a per-chunk stamp array before sorting
  // (a node's incident sub-tets list each neighbour many times; sorting them all cost ~3/4 of the
  // solver set-up at 10k tets).
  std::vector<std::vector<int>> lists(nfree);
  // At most 16 chunks: each one clears a stamp array of nfree entries.
  parallel_for(nfree, options.threads, [&](long long b, long long e) {
    std::vector<int> local;
    std::vector<long long> seen(nfree, -1);
    for (long long f = b; f < e; ++f) {
      local.clear();
      for (long long i = inc_start[f]; i < inc_start[f + 1]; ++i)
        for (int k = 0; k < 4; ++k) {
          const int g = free_index[tets(inc_tet[i], k)];
          if (g >= 0 && seen[g] != f) {
            seen[g] = f;
            local.push_back(g);
          }
        }
      std::sort(local.begin(), local.end());
      lists[f] = local;
    }
  }, std::max<long long>(256, (nfree + 15) / 16));
  nb_start.assign(nfree + 1, 0);
  for (int f = 0; f < nfree; ++f) nb_start[f + 1] = nb_start[f] + static_cast<int>(lists[f].size());
  nb.resize(nb_start[nfree]);
  for (int f = 0; f < nfree; ++f) std::copy(lists[f].begin(), lists[f].end(), nb.begin() + nb_start[f]);
  lists.clear();
  lists.shrink_to_fit();

  // Column (3f + c) holds, for each neighbour g (sorted), rows 3g, 3g+1, 3g+2.
  const long long nnz = 9LL * nb_start[nfree];
  CURVEMESH_VERIFY(nnz < (1LL << 31), Stage::curving, ExitCode::curving,
                   "elasticity: " << nnz << " nonzeros exceed the 32-bit index range");
  matrix.resize(3 * nfree, 3 * nfree);
  matrix.resizeNonZeros(nnz);
  int* outer = matrix.outerIndexPtr();
  int* inner = matrix.innerIndexPtr();
  for (int f = 0; f < nfree; ++f) {
    const int deg = nb_start[f + 1] - nb_start[f];
    for (int c = 0; c < 3; ++c) {
      const int start = 9 * nb_start[f] + 3 * c * deg;
      outer[3 * f + c] = start;
      for (int k = 0; k < deg; ++k)
        for (int r = 0; r < 3; ++r) inner[start + 3 * k + r] = 3 * nb[nb_start[f] + k] + r;
    }
  }
  outer[3 * nfree] = static_cast<int>(nnz);
}

void ElasticitySolver::Impl::assemble(const Points& nodes, const Points& prescribed, Eigen::VectorXd* rhs) {
  const int nfree = static_cast<int>(free_nodes.size());
  double lambda, mu;
  lame_coefficients(options.young, options.poisson, &lambda, &mu);
  double mean_volume = 1.0;
  if (options.stiffness != Stiffness::uniform && tets.rows() > 0) {
    double sum = 0;
    for (Eigen::Index t = 0; t < tets.rows(); ++t) {
      const Eigen::RowVector3d x0 = nodes.row(tets(t, 0));
      sum += std::abs((nodes.row(tets(t, 1)) - x0).cross(nodes.row(tets(t, 2)) - x0).dot(nodes.row(tets(t, 3)) - x0)) / 6.0;
    }
    mean_volume = sum / static_cast<double>(tets.rows());
  }
  rhs->setZero(3 * nfree);
  double* values = matrix.valuePtr();
  const int* outer = matrix.outerIndexPtr();
  parallel_for(nfree, options.threads, [&](long long b, long long e) {
    for (long long f = b; f < e; ++f) {
      const int node = free_nodes[f];
      const int* nbf = nb.data() + nb_start[f];
      const int deg = nb_start[f + 1] - nb_start[f];
      for (int c = 0; c < 3; ++c) std::fill(values + outer[3 * f + c], values + outer[3 * f + c] + 3 * deg, 0.0);
      for (long long i = inc_start[f]; i < inc_start[f + 1]; ++i) {
        const int t = inc_tet[i];
        // The current shape, or the reference shape when the current one is flat or inverted
        // (a valid curved element can have a tangled control net; its stiffness still has to be
        // positive definite).
        auto edge_matrix = [&](const Points& x) {
          Eigen::Matrix3d m;
          for (int k = 0; k < 3; ++k) m.row(k) = x.row(tets(t, k + 1)) - x.row(tets(t, 0));
          return m;
        };
        Eigen::Matrix3d jac = edge_matrix(nodes);
        double det = jac.determinant();
        if (reference.rows() > 0 && !(det > reference_fraction * reference_det(t))) {
          jac = edge_matrix(reference);
          det = reference_det(t);
        }
        CURVEMESH_VERIFY(det > 0, Stage::curving, ExitCode::curving,
                         "elasticity: element " << t << " has non-positive volume " << det / 6.0);
        // Rows of jac are edge vectors; grad of barycentric k+1 = column k of jac^{-1}.
        const Eigen::Matrix3d inv = jac.inverse();
        Eigen::Matrix<double, 4, 3> g;
        for (int k = 0; k < 3; ++k) g.row(k + 1) = inv.col(k).transpose();
        g.row(0) = -(g.row(1) + g.row(2) + g.row(3));
        const double vol = det / 6.0;
        // inverse_volume: E_K = E * mean / vol, so E_K * vol = E * mean.
        const double scale = options.stiffness == Stiffness::inverse_volume        ? mean_volume
                             : options.stiffness == Stiffness::inverse_sqrt_volume ? std::sqrt(mean_volume * vol)
                                                                                   : vol;
        const double factor = stiffness_factor.empty() ? 1.0 : stiffness_factor[t];
        const double lam = lambda * scale * factor, m = mu * scale * factor;
        int la = 0;
        while (tets(t, la) != node) ++la;
        const Eigen::RowVector3d ga = g.row(la);
        for (int lb = 0; lb < 4; ++lb) {
          const Eigen::RowVector3d gb = g.row(lb);
          // K_ba(r, c) = λ gb_r ga_c + μ ga_r gb_c + μ (ga.gb) δ_rc, times the volume scale.
          Eigen::Matrix3d kba = lam * gb.transpose() * ga + m * ga.transpose() * gb;
          kba.diagonal().array() += m * ga.dot(gb);
          const int other = tets(t, lb);
          const int fb = free_index[other];
          if (fb >= 0) {
            const int k = static_cast<int>(std::lower_bound(nbf, nbf + deg, fb) - nbf);
            for (int c = 0; c < 3; ++c)
              for (int r = 0; r < 3; ++r) values[outer[3 * f + c] + 3 * k + r] += kba(r, c);
          } else {
            const Eigen::RowVector3d u = prescribed.row(other);
            for (int c = 0; c < 3; ++c) (*rhs)(3 * f + c) -= kba.col(c).dot(u.transpose());
          }
        }
      }
    }
  });
}

ElasticitySolver::ElasticitySolver(const Tets& tets, int num_nodes, const std::vector<char>& fixed,
                                   const ElasticityOptions& options)
    : impl_(std::make_unique<Impl>()) {
  CURVEMESH_VERIFY(static_cast<int>(fixed.size()) == num_nodes, Stage::curving, ExitCode::curving,
                   "elasticity: fixed has " << fixed.size() << " entries for " << num_nodes << " nodes");
  CURVEMESH_VERIFY(options.poisson >= 0 && options.poisson < 0.5 && options.young > 0, Stage::curving,
                   ExitCode::usage, "elasticity: need E > 0 and 0 <= poisson < 0.5");
  Impl& s = *impl_;
  s.options = options;
  s.tets = tets;
  s.num_nodes = num_nodes;
  s.free_index.assign(num_nodes, -1);
  for (int i = 0; i < num_nodes; ++i)
    if (!fixed[i]) {
      s.free_index[i] = static_cast<int>(s.free_nodes.size());
      s.free_nodes.push_back(i);
    }
  s.build_pattern();
  const int dofs = 3 * static_cast<int>(s.free_nodes.size());
  s.use_cholmod = options.solver == LinearSolver::cholmod ||
                  (options.solver == LinearSolver::automatic && dofs <= options.cholmod_max_dofs);
}

ElasticitySolver::~ElasticitySolver() = default;

void ElasticitySolver::set_reference_shape(const Points& reference, double fraction) {
  CURVEMESH_VERIFY(reference.rows() == impl_->num_nodes && fraction >= 0 && fraction < 1, Stage::curving,
                   ExitCode::curving, "elasticity: reference shape does not match the mesh");
  Impl& s = *impl_;
  s.reference = reference;
  s.reference_fraction = fraction;
  s.reference_det.resize(s.tets.rows());
  for (Eigen::Index t = 0; t < s.tets.rows(); ++t) {
    const Eigen::RowVector3d x0 = reference.row(s.tets(t, 0));
    Eigen::Matrix3d m;
    for (int k = 0; k < 3; ++k) m.row(k) = reference.row(s.tets(t, k + 1)) - x0;
    s.reference_det(t) = m.determinant();
  }
}

void ElasticitySolver::set_stiffness_factors(std::vector<double> factors) {
  Impl& s = *impl_;
  CURVEMESH_VERIFY(factors.empty() || static_cast<Eigen::Index>(factors.size()) == s.tets.rows(), Stage::curving,
                   ExitCode::curving,
                   "elasticity: " << factors.size() << " stiffness factors for " << s.tets.rows() << " tets");
  for (double f : factors)
    CURVEMESH_VERIFY(f > 0 && std::isfinite(f), Stage::curving, ExitCode::curving,
                     "elasticity: stiffness factor " << f << " must be positive and finite");
  s.stiffness_factor = std::move(factors);
}

int ElasticitySolver::free_dofs() const { return 3 * static_cast<int>(impl_->free_nodes.size()); }

namespace {

// Preconditioned CG with 3x3 block-Jacobi on a full symmetric column-major matrix whose free node
// f owns columns 3f..3f+2 (the diagonal block is at neighbour rank `diag_rank[f]`). Each output
// entry is computed by one thread in a fixed order and the dot products are reduced per fixed
// chunk, so the result does not depend on the thread count.
int block_jacobi_cg(const SparseMatrix& a, const std::vector<int>& diag_pos, const Eigen::VectorXd& b,
                    Eigen::VectorXd& x, double tolerance, int max_iterations, int threads, double* error) {
  const Eigen::Index n = a.cols(), nodes = n / 3;
  std::vector<Eigen::Matrix3d> inv(nodes);
  const int* outer = a.outerIndexPtr();
  const double* val = a.valuePtr();
  for (Eigen::Index f = 0; f < nodes; ++f) {
    Eigen::Matrix3d d;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) d(r, c) = val[outer[3 * f + c] + diag_pos[f] + r];
    inv[f] = d.inverse();
  }
  const int* inner = a.innerIndexPtr();
  auto matvec = [&](const Eigen::VectorXd& v, Eigen::VectorXd& y) {
    parallel_for(n, threads, [&](long long lo, long long hi) {
      for (long long j = lo; j < hi; ++j) {
        double sum = 0;
        for (int k = outer[j]; k < outer[j + 1]; ++k) sum += val[k] * v[inner[k]];
        y[j] = sum;
      }
    }, 512);
  };
  // Dot products: 64 segments fixed by n, their sums added in order.
  auto dot = [&](const Eigen::VectorXd& u, const Eigen::VectorXd& v) {
    constexpr int kChunks = 64;
    auto segment_dot = [&](long long c, long long) {
      const Eigen::Index s = n * c / kChunks, e = n * (c + 1) / kChunks;
      return u.segment(s, e - s).dot(v.segment(s, e - s));
    };
    return parallel_reduce(kChunks, threads, 0.0, segment_dot, std::plus<double>(), 1);
  };
  auto precondition = [&](const Eigen::VectorXd& r, Eigen::VectorXd& z) {
    parallel_for(nodes, threads, [&](long long lo, long long hi) {
      for (long long f = lo; f < hi; ++f) z.segment<3>(3 * f) = inv[f] * r.segment<3>(3 * f);
    }, 2048);
  };
  Eigen::VectorXd r(n), z(n), p(n), q(n);
  matvec(x, q);
  r = b - q;
  const double bnorm = std::sqrt(dot(b, b));
  if (bnorm == 0) {
    x.setZero();
    *error = 0;
    return 0;
  }
  precondition(r, z);
  p = z;
  double rz = dot(r, z);
  int it = 0;
  double res = std::sqrt(dot(r, r)) / bnorm;
  while (res > tolerance && it < max_iterations) {
    matvec(p, q);
    const double alpha = rz / dot(p, q);
    x += alpha * p;
    r -= alpha * q;
    res = std::sqrt(dot(r, r)) / bnorm;
    ++it;
    if (res <= tolerance) break;
    precondition(r, z);
    const double rz_new = dot(r, z);
    p = z + (rz_new / rz) * p;
    rz = rz_new;
  }
  *error = res;
  return it;
}

}  // namespace

void ElasticitySolver::Impl::iterate(Eigen::VectorXd& x, double tolerance, ElasticitySolveStats& stats) {
  Stopwatch watch;
  if (options.cg_preconditioner == CgPreconditioner::block_jacobi) {
    std::vector<int> diag_pos(free_nodes.size());
    for (size_t f = 0; f < free_nodes.size(); ++f) {
      const int* nbf = nb.data() + nb_start[f];
      const int deg = nb_start[f + 1] - nb_start[f];
      diag_pos[f] = 3 * static_cast<int>(std::lower_bound(nbf, nbf + deg, static_cast<int>(f)) - nbf);
    }
    stats.cg_iterations += block_jacobi_cg(matrix, diag_pos, rhs, x, tolerance, options.cg_max_iterations,
                                           options.threads, &stats.cg_error);
    stats.solve_seconds += watch.seconds();
    CURVEMESH_VERIFY(stats.cg_error <= tolerance || stats.cg_error < 1e-3, Stage::curving, ExitCode::curving,
                     "elasticity: CG did not converge (residual " << stats.cg_error << ")");
    return;
  }
  auto run = [&](auto& cg) {
    cg.setTolerance(tolerance);
    cg.setMaxIterations(options.cg_max_iterations);
    cg.compute(matrix);
    stats.factor_seconds += watch.seconds();
    watch = Stopwatch();
    x = cg.solveWithGuess(rhs, x);
    stats.solve_seconds += watch.seconds();
    stats.cg_iterations += static_cast<int>(cg.iterations());
    stats.cg_error = cg.error();
    CURVEMESH_VERIFY(cg.info() == Eigen::Success || cg.error() < 1e3 * tolerance, Stage::curving, ExitCode::curving,
                     "elasticity: CG did not converge (residual " << cg.error() << ")");
  };
  if (options.cg_preconditioner == CgPreconditioner::incomplete_cholesky) {
    Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper,
                             Eigen::IncompleteCholesky<double, Eigen::Lower, Eigen::AMDOrdering<int>>> cg;
    run(cg);
  } else {
    Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper, Eigen::DiagonalPreconditioner<double>> cg;
    run(cg);
  }
}

Points ElasticitySolver::solve(const Points& nodes, const Points& prescribed, ElasticitySolveStats* stats,
                               const Points* guess, double tolerance) {
  Impl& s = *impl_;
  CURVEMESH_VERIFY(nodes.rows() == s.num_nodes && prescribed.rows() == s.num_nodes, Stage::curving,
                   ExitCode::curving, "elasticity: node arrays do not match the mesh");
  ElasticitySolveStats local;
  local.free_dofs = free_dofs();
  local.nonzeros = s.matrix.nonZeros();
  local.used_cholmod = s.use_cholmod;
  Points displacement = prescribed;
  for (int f : s.free_nodes) displacement.row(f).setZero();
  s.assembled = true;
  if (s.free_nodes.empty()) {
    if (stats) *stats = local;
    return displacement;
  }
  Stopwatch watch;
  s.assemble(nodes, prescribed, &s.rhs);
  local.assembly_seconds = watch.seconds();
  Eigen::VectorXd x;
  if (s.rhs.squaredNorm() == 0) {
    x.setZero(s.rhs.size());
  } else if (s.use_cholmod) {
    watch = Stopwatch();
    if (!s.analyzed) {
      s.cholmod = std::make_unique<Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower>>();
      s.cholmod->analyzePattern(s.matrix);
      s.analyzed = true;
    }
    s.cholmod->factorize(s.matrix);
    CURVEMESH_VERIFY(s.cholmod->info() == Eigen::Success, Stage::curving, ExitCode::curving,
                     "elasticity: CHOLMOD factorisation failed (matrix not positive definite)");
    local.factor_seconds = watch.seconds();
    watch = Stopwatch();
    x = s.cholmod->solve(s.rhs);
    local.solve_seconds = watch.seconds();
  } else {
    x.setZero(s.rhs.size());
    if (guess)
      for (size_t f = 0; f < s.free_nodes.size(); ++f) x.segment<3>(3 * f) = guess->row(s.free_nodes[f]).transpose();
    s.iterate(x, tolerance > 0 ? tolerance : s.options.cg_tolerance, local);
  }
  for (size_t f = 0; f < s.free_nodes.size(); ++f) displacement.row(s.free_nodes[f]) = x.segment<3>(3 * f).transpose();
  if (stats) *stats = local;
  return displacement;
}

Points ElasticitySolver::refine(const Points& displacement, double tolerance, ElasticitySolveStats* stats) {
  Impl& s = *impl_;
  CURVEMESH_VERIFY(s.assembled, Stage::curving, ExitCode::curving, "elasticity: refine before any solve");
  CURVEMESH_VERIFY(displacement.rows() == s.num_nodes, Stage::curving, ExitCode::curving,
                   "elasticity: displacement does not match the mesh");
  ElasticitySolveStats local;
  local.free_dofs = free_dofs();
  local.nonzeros = s.matrix.nonZeros();
  local.used_cholmod = s.use_cholmod;
  Points out = displacement;
  if (!s.use_cholmod && !s.free_nodes.empty() && s.rhs.squaredNorm() > 0) {
    Eigen::VectorXd x(s.rhs.size());
    for (size_t f = 0; f < s.free_nodes.size(); ++f) x.segment<3>(3 * f) = displacement.row(s.free_nodes[f]).transpose();
    s.iterate(x, tolerance, local);
    for (size_t f = 0; f < s.free_nodes.size(); ++f) out.row(s.free_nodes[f]) = x.segment<3>(3 * f).transpose();
  }
  if (stats) *stats = local;
  return out;
}

}  // namespace curvemesh
