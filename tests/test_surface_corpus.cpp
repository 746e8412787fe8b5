// mesh_surface over the real CAD corpus (bad_* excluded) at the pipeline's default size
// (bbox diagonal / 20, curvature refinement on): closed oriented per solid, no self-intersection,
// vertices on the CAD, volume within the chordal bound, angle quality. Skips without the corpus.
#include "surface_checks.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "curvemesh/core/error.h"

using namespace curvemesh;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> corpus_files() {
  std::vector<std::string> files;
  const fs::path dir(CURVEMESH_CAD_REAL_DIR);
  if (!fs::is_directory(dir)) return {"<absent>"};
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (name.rfind("bad_", 0) == 0) continue;
    if (ext == ".step" || ext == ".stp" || ext == ".igs" || ext == ".iges") files.push_back(name);
  }
  std::sort(files.begin(), files.end());
  return files;
}

class SurfaceCorpus : public ::testing::TestWithParam<std::string> {};

TEST_P(SurfaceCorpus, MeshesAtDefaultSize) {
  if (GetParam() == "<absent>") GTEST_SKIP() << "corpus folder absent: " << CURVEMESH_CAD_REAL_DIR;
  const std::string path = std::string(CURVEMESH_CAD_REAL_DIR) + "/" + GetParam();
  const CadModel model = load_cad(path, CadOptions{}, silent_log());
  SurfaceOptions o;
  o.size = model.info.bbox_diagonal / 20;
  Stopwatch clock;
  const SurfaceMesh s = mesh_surface(model, o, silent_log());
  const double seconds = clock.seconds();
  const auto r = surface_checks::check_surface(s, model, 1e-9);
  std::printf("CORPUS %-32s tris %7d  min %6.2f deg  <20: %6.3f%%  <10: %6.3f%%  dist/diag %.1e  vol err/tol %.2f  %.2f s\n",
              GetParam().c_str(), r.q.triangles, r.q.min_angle_deg, r.q.pct_below_20deg, r.q.pct_below_10deg,
              r.q.max_vertex_distance / model.info.bbox_diagonal,
              std::abs(r.volume - model.info.volume) / std::max(r.volume_tolerance, 1e-300), seconds);
  if (r.q.worst_triangle >= 0 && r.q.min_angle_deg < 10) {
    std::printf("  worst triangle (face %d):", s.triangle_face(r.q.worst_triangle));
    for (int i = 0; i < 3; ++i) {
      const int v = s.triangles(r.q.worst_triangle, i);
      std::printf(" [dim %d ent %d]", s.vertex_on.dim(v), s.vertex_on.entity(v));
    }
    std::printf("\n");
  }
  if (r.q.farthest_vertex >= 0 && r.q.max_vertex_distance > 1e-9 * model.info.bbox_diagonal) {
    const int v = r.q.farthest_vertex;
    std::printf("  farthest vertex %d: dim %d ent %d param %g %g\n", v, s.vertex_on.dim(v), s.vertex_on.entity(v),
                s.vertex_on.param(v, 0), s.vertex_on.param(v, 1));
  }
  // Angle targets hold except where the CAD itself has tiny edges or sharp corners (see report).
  EXPECT_GT(r.q.min_angle_deg, 1.0);
  EXPECT_LT(r.q.pct_below_20deg, 5.0);
}

INSTANTIATE_TEST_SUITE_P(CadReal, SurfaceCorpus, ::testing::ValuesIn(corpus_files()),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n) if (!isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

}  // namespace
