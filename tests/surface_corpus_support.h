// Shared body of the surface corpus tests: mesh one real CAD file at the pipeline's default size
// (bbox diagonal / 20, curvature refinement on) and check the output contract (closed oriented
// per solid, no self-intersection, vertices on the CAD, volume within the chordal bound) plus
// the angle targets. Skips without the corpus.
#pragma once
#include "surface_checks.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "curvemesh/core/error.h"

namespace surface_corpus {

using namespace curvemesh;

/// Quality expected of one file: pct of triangles below 20 degrees and the smallest angle.
struct Expect {
  std::string file;
  double max_pct_below_20 = 1.0;
  double min_angle_deg = 10.0;
  double sew_tolerance_rel = 1e-6;
};

inline void PrintTo(const Expect& x, std::ostream* os) { *os << x.file; }

inline std::string test_name(const std::string& file) {
  std::string n = file;
  for (char& c : n) if (!isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

inline void mesh_and_check(const Expect& x) {
  const std::string path = std::string(CURVEMESH_CAD_REAL_DIR) + "/" + x.file;
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "corpus file absent: " << path;
  CadOptions co;
  co.sew_tolerance_rel = x.sew_tolerance_rel;
  const CadModel model = load_cad(path, co, silent_log());
  SurfaceOptions o;
  o.size = model.info.bbox_diagonal / 20;
  Stopwatch clock;
  const SurfaceMesh s = mesh_surface(model, o, silent_log());
  const double seconds = clock.seconds();
  const auto r = surface_checks::check_surface(s, model, 1e-9);
  std::printf("CORPUS %-32s tris %7d  min %6.2f deg  <20: %6.3f%%  <10: %6.3f%%  dist/diag %.1e  vol err/tol %.2f  %.2f s\n",
              x.file.c_str(), r.q.triangles, r.q.min_angle_deg, r.q.pct_below_20deg, r.q.pct_below_10deg,
              r.q.max_vertex_distance / model.info.bbox_diagonal,
              std::abs(r.volume - model.info.volume) / std::max(r.volume_tolerance, 1e-300), seconds);
  if (r.q.worst_triangle >= 0 && r.q.min_angle_deg < x.min_angle_deg) {
    std::printf("  worst triangle (face %d):", s.triangle_face(r.q.worst_triangle));
    for (int i = 0; i < 3; ++i) {
      const int v = s.triangles(r.q.worst_triangle, i);
      std::printf(" [dim %d ent %d]", s.vertex_on.dim(v), s.vertex_on.entity(v));
    }
    std::printf("\n");
  }
  EXPECT_GE(r.q.min_angle_deg, x.min_angle_deg);
  EXPECT_LE(r.q.pct_below_20deg, x.max_pct_below_20);
}

}  // namespace surface_corpus
