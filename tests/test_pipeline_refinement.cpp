// The pipeline's local refinements on real models (skipped without ../shared/cad-real).
#include <gtest/gtest.h>

#include <filesystem>

#include "curvemesh/pipeline/pipeline.h"

namespace curvemesh {
namespace {

std::string corpus_file(const std::string& name) { return std::string(CURVEMESH_CAD_REAL_DIR) + "/" + name; }

// At 0.1 x its diagonal the surface of periodic_bspline.step intersects itself (TetGen crashed on
// it); the pipeline meshes it again refined at those triangles, and the curved mesh is certified
// and on the CAD.
TEST(PipelineRefinement, SelfIntersectingSurfaceIsRefinedAway) {
  const std::string path = corpus_file("periodic_bspline.step");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  PipelineOptions options;
  options.input = path;
  options.default_size_fraction = 0.1;
  const PipelineResult plain_surface = [&] {
    PipelineOptions linear = options;
    linear.order = 1;
    return run_pipeline(linear, silent_log());
  }();
  EXPECT_TRUE(self_intersecting_triangles(plain_surface.surface, plain_surface.cad).empty());
  SurfaceOptions raw;
  raw.size = plain_surface.size;
  EXPECT_FALSE(self_intersecting_triangles(mesh_surface(plain_surface.cad, raw, silent_log()), plain_surface.cad).empty())
      << "the unrefined surface no longer intersects itself: this test needs another case";
  const PipelineResult r = run_pipeline(options, silent_log());
  ASSERT_TRUE(r.quality && r.fidelity && r.curving);
  EXPECT_EQ(r.quality->certified_valid, r.volume.tets.rows());
  EXPECT_LT(r.fidelity->max_node_distance_rel, 1e-9);
}

// hammer_45f.iges stalled at 8, 12 and 18 segments per circle; the first retry, refined at the
// element that limited the step, converges on the CAD.
TEST(PipelineRefinement, RetryRefinesAtTheLimitingElement) {
  const std::string path = corpus_file("hammer_45f.iges");
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  PipelineOptions options;
  options.input = path;
  options.cad.sew_tolerance_rel = 1e-4;
  const PipelineResult r = run_pipeline(options, silent_log());
  ASSERT_TRUE(r.quality && r.fidelity && r.curving);
  EXPECT_EQ(r.attempts, 2);
  EXPECT_TRUE(r.curving->report.converged);
  EXPECT_EQ(r.quality->certified_valid, r.volume.tets.rows());
  EXPECT_LT(r.fidelity->max_node_distance_rel, 1e-9);
}

}  // namespace
}  // namespace curvemesh
