// The pipeline's local refinements on real models (skipped without ../shared/cad-real).
#include <gtest/gtest.h>

#include <filesystem>

#include "curvemesh/curving/targets.h"
#include "curvemesh/pipeline/pipeline.h"

namespace curvemesh {
namespace {

std::string corpus_file(const std::string& name) { return std::string(CURVEMESH_CAD_REAL_DIR) + "/" + name; }

// Default options on corpus file `name`; false (the test skips) when the corpus is absent.
bool corpus_options(const std::string& name, PipelineOptions* options) {
  options->input = corpus_file(name);
  return std::filesystem::exists(options->input);
}

// Every element certified valid and every boundary node on the CAD.
void expect_certified_on_cad(const PipelineResult& r) {
  ASSERT_TRUE(r.quality && r.fidelity && r.curving);
  EXPECT_TRUE(r.curving->report.converged);
  EXPECT_EQ(r.quality->certified_valid, r.volume.tets.rows());
  EXPECT_LT(r.fidelity->max_node_distance_rel, 1e-9);
}

// At 0.1 x its diagonal the surface of periodic_bspline.step intersects itself (TetGen crashed on
// it); the pipeline meshes it again refined at those triangles, and the curved mesh is certified
// and on the CAD.
TEST(PipelineRefinement, SelfIntersectingSurfaceIsRefinedAway) {
  PipelineOptions options;
  if (!corpus_options("periodic_bspline.step", &options)) GTEST_SKIP() << "no " << options.input;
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
  expect_certified_on_cad(r);
}

// hammer_45f.iges's elastic loop crawls (it stalled at 8, 12 and 18 segments per circle, 50
// iterations each); the loop stops after its budget, and the repair brings the thousands of boundary
// nodes it left short onto the CAD, every element certified.
TEST(PipelineRefinement, TheRepairFinishesWhatTheLoopLeaves) {
  PipelineOptions options;
  if (!corpus_options("hammer_45f.iges", &options)) GTEST_SKIP() << "no " << options.input;
  options.cad.sew_tolerance_rel = 1e-4;
  const PipelineResult r = run_pipeline(options, silent_log());
  expect_certified_on_cad(r);
  const CurvingReport& c = r.curving->report;
  EXPECT_NE(c.stop_reason, StopReason::converged);
  EXPECT_LE(c.iterations, options.curving.max_iterations);
  EXPECT_GT(c.repaired_nodes, 1000);
  EXPECT_EQ(c.repaired_nodes, c.repair_targets);
  EXPECT_EQ(c.relaxed_edges, 0);
}

// t20_bspline_part.step has CAD vertices where a face's two curves meet tangentially (cusps). At
// the parametric mid-nodes the curved triangles there fold (the curving holds 20 edges back); slid
// along the CAD they do not, and the curved mesh is certified with every boundary node on the CAD.
TEST(PipelineRefinement, CuspFoldsAreSlidAlongTheCad) {
  PipelineOptions options;
  if (!corpus_options("t20_bspline_part.step", &options)) GTEST_SKIP() << "no " << options.input;
  PipelineOptions linear = options;
  linear.order = 1;
  const PipelineResult straight = run_pipeline(linear, silent_log());
  const BoundaryTargets parametric = compute_boundary_targets(straight.volume, straight.cad, silent_log());
  const std::vector<double> before = boundary_triangle_jacobian_ratios(straight.volume, parametric);
  int folded_at_cusps = 0;
  for (size_t f = 0; f < before.size(); ++f) {
    if (before[f] > 0) continue;
    for (int k = 0; k < 3; ++k) {
      const int v = straight.volume.boundary_triangles(f, k);
      if (straight.volume.vertex_on.dim(v) == 0 &&
          face_corner_angle_deg(straight.cad, straight.volume.boundary_face(f), straight.volume.vertex_on.entity(v)) < 1e-3)
        ++folded_at_cusps;
    }
  }
  EXPECT_GT(folded_at_cusps, 0) << "no fold at a cusp: this test needs another case";
  BoundaryTargets slid = parametric;
  const SlideStats stats = slide_folding_targets(straight.volume, straight.cad, SlideOptions{}, &slid);
  EXPECT_GT(stats.folded_before, 0);
  EXPECT_EQ(stats.folded_after, 0);
  for (double r : boundary_triangle_jacobian_ratios(straight.volume, slid)) EXPECT_GT(r, 0);
  for (Eigen::Index b = 0; b < slid.edges.rows(); ++b) {
    const Eigen::Vector3d p = slid.midpoints.row(b).transpose();
    const double d = slid.dim(b) == 1 ? project_to_edge(straight.cad, slid.entity(b), p).distance
                                      : project_to_face(straight.cad, slid.entity(b), p).distance;
    EXPECT_LT(d, 1e-9 * straight.cad.info.bbox_diagonal) << "target " << b << " off its CAD entity";
  }
  const PipelineResult r = run_pipeline(options, silent_log());
  expect_certified_on_cad(r);
  ASSERT_TRUE(r.curving);
  EXPECT_EQ(r.curving->report.relaxed_edges, 0);
  EXPECT_GT(r.curving->report.slid_targets, 0);
}

// At 0.15 x its diagonal t20's loop slows down and holds 20 more edges back at thin (not folded)
// corners; sliding the thin triangles' mid-nodes too, the second curving converges on the CAD.
TEST(PipelineRefinement, ThinCornersAreSlidAtACoarseSize) {
  PipelineOptions options;
  if (!corpus_options("t20_bspline_part.step", &options)) GTEST_SKIP() << "no " << options.input;
  options.default_size_fraction = 0.15;
  const PipelineResult r = run_pipeline(options, silent_log());
  expect_certified_on_cad(r);
  ASSERT_TRUE(r.curving);
  EXPECT_EQ(r.curving->report.relaxed_edges, 0);
  EXPECT_GT(r.curving->report.slid_targets, 0);
}

}  // namespace
}  // namespace curvemesh
