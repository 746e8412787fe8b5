// curving/elasticity: linear elasticity (P1, isotropic) on a linear tet mesh with every listed
// node prescribed (Dirichlet), used on the control sub-mesh (paper, eq. 8). Pure mesh math.
#pragma once

#include <memory>
#include <vector>

#include "curvemesh/core/mesh.h"

namespace curvemesh {

/// How the Young modulus varies per element.
/// uniform: E_K = young everywhere (the paper).
/// inverse_volume: E_K = young * mean_volume / vol_K ("Jacobian stiffening": small elements,
///   typically the thin ones near the boundary, resist deformation and the large ones absorb it).
/// inverse_sqrt_volume: E_K = young * sqrt(mean_volume / vol_K) (in between).
/// Measured (sphere_in_box, 102k tets, band 3, CG to 1e-6): CG iterations 55 / 76 / 63 and min
/// scaled Jacobian 0.81 / 0.86 / 0.83 for uniform / inverse_volume / inverse_sqrt_volume; the
/// default inverse_volume gives the best elements for ~40% more CG iterations.
enum class Stiffness { uniform, inverse_volume, inverse_sqrt_volume };

/// Sparse solver for the SPD system on the free DOFs.
/// cholmod: CHOLMOD supernodal LLT; the symbolic factorisation is computed once and reused.
/// conjugate_gradient: Eigen CG with an incomplete Cholesky preconditioner (low memory).
/// automatic: cholmod up to `cholmod_max_dofs` free DOFs, conjugate_gradient above.
enum class LinearSolver { automatic, cholmod, conjugate_gradient };

/// Preconditioner of conjugate_gradient. block_jacobi (3x3 node blocks) runs in our own
/// threaded, deterministic PCG; the other two use Eigen's (single-threaded) ConjugateGradient.
enum class CgPreconditioner { block_jacobi, incomplete_cholesky, diagonal };

struct ElasticityOptions {
  double young = 1.0;    // E (any positive value: with pure Dirichlet data only ratios matter)
  double poisson = 0.3;  // ν in [0, 0.5); larger ν couples the components more (less compressible)
  Stiffness stiffness = Stiffness::inverse_volume;
  LinearSolver solver = LinearSolver::automatic;
  int cholmod_max_dofs = 3000;  // measured: CG wins from ~5k DOFs on (reference BLAS)
  CgPreconditioner cg_preconditioner = CgPreconditioner::block_jacobi;
  /// Relative residual |r| / |b| for conjugate_gradient. The displacement only has to be a smooth
  /// extension of the boundary data (the θ step checks validity exactly and the boundary nodes are
  /// prescribed, not solved), so a loose tolerance is enough.
  double cg_tolerance = 1e-6;
  int cg_max_iterations = 5000;
  int threads = 0;  // assembly threads; 0 = hardware concurrency. Results do not depend on it.
};

/// Lamé coefficients (λ, μ) of (E, ν): λ = Eν/((1+ν)(1-2ν)), μ = E/(2(1+ν)).
void lame_coefficients(double young, double poisson, double* lambda, double* mu);

/// What one solve did.
struct ElasticitySolveStats {
  int free_dofs = 0;
  long long nonzeros = 0;     // of the full symmetric matrix on the free DOFs
  double assembly_seconds = 0;
  double factor_seconds = 0;  // numeric factorisation (cholmod) or preconditioner setup (cg)
  double solve_seconds = 0;
  int cg_iterations = 0;      // 0 for cholmod
  double cg_error = 0;        // achieved relative residual (cg)
  bool used_cholmod = false;
};

/// Solver for repeated elasticity problems on one fixed connectivity (the nodes may move between
/// solves; the sparsity pattern and the symbolic factorisation are kept).
class ElasticitySolver {
 public:
  /// `tets`: #T by 4 over `num_nodes` nodes, positively oriented; `fixed[i]` != 0 marks node i
  /// as prescribed. Nodes used by no tet must be fixed.
  ElasticitySolver(const Tets& tets, int num_nodes, const std::vector<char>& fixed, const ElasticityOptions& options);
  ~ElasticitySolver();
  ElasticitySolver(const ElasticitySolver&) = delete;
  ElasticitySolver& operator=(const ElasticitySolver&) = delete;

  /// Displacement (#N by 3) of the nodes at positions `nodes` (#N by 3) whose fixed rows equal
  /// `prescribed` (#N by 3, other rows ignored). Throws Error(Stage::curving) if a tet has
  /// non-positive volume or the solver fails.
  /// `guess` (optional, #N by 3): initial displacement of the free nodes for conjugate_gradient.
  /// `tolerance` > 0 overrides options.cg_tolerance for this solve.
  Points solve(const Points& nodes, const Points& prescribed, ElasticitySolveStats* stats = nullptr,
               const Points* guess = nullptr, double tolerance = 0);

  /// Continues the last solve from `displacement` (#N by 3, its result) down to `tolerance`
  /// (conjugate_gradient; the same matrix and right-hand side, nothing is re-assembled). With
  /// cholmod the solution is already exact and is returned as is. Throws Error(Stage::curving)
  /// when called before any solve.
  Points refine(const Points& displacement, double tolerance, ElasticitySolveStats* stats = nullptr);

  /// From now on, a tet whose current volume is <= fraction x its volume at `reference` (#N by 3,
  /// every tet positive there) is assembled on its reference shape instead of throwing: the
  /// curving loop certifies the curved elements, not their control net, whose sub-tets may
  /// flatten or invert while the element stays valid.
  void set_reference_shape(const Points& reference, double fraction);

  /// From now on, tet t's Young modulus is multiplied by factors[t] (#T entries, each > 0; empty:
  /// all 1). The curving loop stiffens the elements that keep limiting its step.
  void set_stiffness_factors(std::vector<double> factors);

  int free_dofs() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace curvemesh
