// Curving benchmark on a structured cube (6 n^3 tets) whose top face mid-nodes are pushed in by a
// sin*sin bulge. Not part of the test suite. Build (after building curvemesh_curving):
//   g++ -O2 -std=c++17 -Iinclude -Itests -I/usr/include/eigen3 -I/usr/include/suitesparse \
//     bench/curving_bench.cpp build/libcurvemesh_curving.a build/libcurvemesh_quality.a \
//     build/libcurvemesh_core.a -lcholmod -lpthread -o curving_bench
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
  BoundaryTargets t;
  std::vector<std::array<int, 2>> edges;
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      int a = mesh.boundary_triangles(f, kTriEdge[k][0]), b = mesh.boundary_triangles(f, kTriEdge[k][1]);
      if (mesh.vertices(a, 2) < 1 - 1e-12 || mesh.vertices(b, 2) < 1 - 1e-12) continue;
      edges.push_back({std::min(a, b), std::max(a, b)});
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  t.edges.resize(edges.size(), 2);
  t.midpoints.resize(edges.size(), 3);
  t.dim = Tags::Constant(edges.size(), 2);
  t.entity = Tags::Ones(edges.size());
  for (size_t e = 0; e < edges.size(); ++e) {
    t.edges.row(e) << edges[e][0], edges[e][1];
    Eigen::RowVector3d m = 0.5 * (mesh.vertices.row(edges[e][0]) + mesh.vertices.row(edges[e][1]));
    m.z() -= amplitude * std::sin(M_PI * m.x()) * std::sin(M_PI * m.y());
    t.midpoints.row(e) = m;
  }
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
