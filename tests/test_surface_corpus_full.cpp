// mesh_surface over every file of the real CAD corpus (bad_* excluded) at the default size:
// the output contract and the angle targets (ctest label `slow`). Skips without the corpus.
#include "surface_corpus_support.h"

#include "curvemesh/core/file_name.h"

namespace {

using surface_corpus::Expect;

// Files not listed meet the default targets (>= 99% of triangles at >= 20 degrees, >= 10 worst).
// Listed: the smallest angle the CAD forces (tiny edges, sharp corners, helical thread ends).
const std::vector<Expect> kExceptions = {
    {"as1_assembly_18solids.stp", 1.0, 5.0},
    {"block_533f.stp", 1.0, 0.5},         // 0.8 deg on face 514: a flat cap relaxed off its edge
    {"box_sides_10solids.step", 1.0, 5.0},
    {"crankshaft_fillets.stp", 1.0, 2.0},
    {"hammer_45f.iges", 1.0, 3.0, 1e-4},  // sewn at 1e-4 x diagonal
    {"impeller_laufrad.stp", 1.0, 5.0},
    {"m6_screw_thread.step", 1.0, 0.5},   // thread run-out: near-degenerate B-spline corners
    {"model1_trimmed_28f.igs", 1.0, 10.0},
    {"periodic_bspline.step", 1.0, 10.0},
    {"rocket_nurbs_249f.stp", 1.5, 1.0},  // 2.7e-4 x diagonal edges
    {"solid56_tiny_edges.step", 1.0, 1.0},  // 4e-5 x diagonal edges
    {"t20_bspline_part.step", 1.0, 2.0},
    {"wing_fuselage_2solids.step", 1.0, 2.0},
};

std::vector<Expect> corpus() {
  namespace fs = std::filesystem;
  const fs::path dir(CURVEMESH_CAD_REAL_DIR);
  if (!fs::is_directory(dir)) return {Expect{"<absent>"}};
  std::vector<Expect> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const std::string ext = curvemesh::lower_extension(e.path().string());
    if (name.rfind("bad_", 0) == 0) continue;
    if (ext != ".step" && ext != ".stp" && ext != ".igs" && ext != ".iges") continue;
    Expect x{name};
    for (const Expect& k : kExceptions)
      if (k.file == name) x = k;
    out.push_back(x);
  }
  std::sort(out.begin(), out.end(), [](const Expect& a, const Expect& b) { return a.file < b.file; });
  return out;
}

class SurfaceCorpusFull : public ::testing::TestWithParam<Expect> {};

TEST_P(SurfaceCorpusFull, MeshesAtDefaultSize) {
  if (GetParam().file == "<absent>") GTEST_SKIP() << "corpus folder absent: " << CURVEMESH_CAD_REAL_DIR;
  surface_corpus::mesh_and_check(GetParam());
}

INSTANTIATE_TEST_SUITE_P(CadReal, SurfaceCorpusFull, ::testing::ValuesIn(corpus()),
                         [](const auto& info) { return surface_corpus::test_name(info.param.file); });

}  // namespace
