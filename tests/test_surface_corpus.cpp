// mesh_surface over a fast subset of the real CAD corpus (one file per difficulty: primitives
// with seams and poles, periodic B-splines, pcurve/curve gaps and a tiny trailing edge, narrow
// thread flanks and plate sides, sewn IGES): the output contract and the angle targets.
// The whole corpus runs in test_surface_corpus_full (slow). Skips without the corpus.
#include "surface_corpus_support.h"

namespace {

using surface_corpus::Expect;

// Angle targets: >= 99% of triangles at >= 20 degrees, >= 10 degrees worst, except where the
// CAD forces slivers (figures measured with the tiny edge or sharp corner named).
const std::vector<Expect> kFiles = {
    {"tet.step"},
    {"sphere_revolved.step"},
    {"torus_single_face.stp"},
    {"box_cyl_hole.stp"},
    {"screw_occt.step"},
    {"cube_cylinder_2solids.step"},
    {"cube_6bspline_faces.igs"},
    {"naca0012_wing_in_box.stp"},
    {"periodic_bspline.step", 1.0, 10.0},
    {"thin_plate_interface.step"},              // 4.76 mm plate sides: thin-face caps
    {"model1_trimmed_28f.igs", 1.0, 10.0},
    {"t20_bspline_part.step", 1.0, 2.0},         // sharp B-spline corners
    {"wing_fuselage_2solids.step", 1.0, 2.0},    // 4e-5 x diagonal trailing edge
};

class SurfaceCorpus : public ::testing::TestWithParam<Expect> {};

TEST_P(SurfaceCorpus, MeshesAtDefaultSize) { surface_corpus::mesh_and_check(GetParam()); }

INSTANTIATE_TEST_SUITE_P(CadReal, SurfaceCorpus, ::testing::ValuesIn(kFiles),
                         [](const auto& info) { return surface_corpus::test_name(info.param.file); });

}  // namespace
