// Curving benchmark on a structured cube (6 n^3 tets) whose top face mid-nodes are pushed in by a
// sin*sin bulge. Not part of the test suite. Build (after building curvemesh_curving):
//   g++ -O2 -std=c++17 -Iinclude -Itests -I/usr/include/eigen3 -I/usr/include/suitesparse \
//     bench/curving_bench.cpp build/libcurvemesh_curving.a build/libcurvemesh_quality.a \
//     build/libcurvemesh_core.a -lcholmod -ltbb -lpthread -o curving_bench
// Run: curving_bench n solver(cholmod|bj|cg|cgdiag|auto) [amplitude] [threads] [cg_tolerance]
#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "curvemesh/curving/curving.h"
#include "curving_test_meshes.h"

using namespace curvemesh;

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 10;
  const std::string solver = argc > 2 ? argv[2] : "auto";
  const double amplitude = argc > 3 ? std::atof(argv[3]) : 0.3 / n;
  const int threads = argc > 4 ? std::atoi(argv[4]) : 0;
  Stopwatch build;
  const TetMesh mesh = test::cube_mesh(n);
  const BoundaryTargets t = test::top_face_bulge_targets(mesh, amplitude);
  std::fprintf(stderr, "mesh: %ld tets, %ld vertices, built in %.2f s\n", (long)mesh.tets.rows(),
               (long)mesh.vertices.rows(), build.seconds());
  CurvingOptions options;
  options.threads = threads;
  options.allow_partial = true;
  if (solver == "cholmod") options.elasticity.solver = LinearSolver::cholmod;
  if (solver == "bj" || solver == "cg" || solver == "cgdiag") options.elasticity.solver = LinearSolver::conjugate_gradient;
  if (solver == "cg") options.elasticity.cg_preconditioner = CgPreconditioner::incomplete_cholesky;
  if (solver == "cgdiag") options.elasticity.cg_preconditioner = CgPreconditioner::diagonal;
  if (argc > 5) options.elasticity.cg_tolerance = std::atof(argv[5]);
  Log log;
  log.level = LogLevel::verbose;
  const CurvingResult r = curve_mesh(mesh, t, options, log);
  rusage usage;
  getrusage(RUSAGE_SELF, &usage);
  std::printf("n=%d tets=%ld subtets=%d dofs=%d solver=%s iterations=%d converged=%d total=%.2fs solve=%.2fs "
              "theta=%.2fs peak_rss=%.0fMB (%.0f B/tet)\n",
              n, (long)mesh.tets.rows(), r.report.sub_tets, r.report.free_dofs, solver.c_str(), r.report.iterations,
              r.report.converged, r.report.seconds, r.report.solve_seconds, r.report.theta_seconds,
              usage.ru_maxrss / 1024.0, usage.ru_maxrss * 1024.0 / mesh.tets.rows());
  return 0;
}
