// --order 3 on CAD models: certified meshes with their boundary nodes on the CAD, read back by Gmsh,
// closer to the CAD than P2 on the same linear mesh; boundary-only P3 curving inverts where the
// loop does not; and a few corpus files (skipped without ../shared/cad-real).
#include <gtest/gtest.h>

#include <filesystem>

#include "curvemesh/io/write_mesh.h"
#include "curvemesh/pipeline/pipeline.h"
#include "io_test_support.h"

namespace curvemesh {
namespace {

PipelineOptions order_options(const std::string& input, int order) {
  PipelineOptions o;
  o.input = input;
  o.order = order;
  o.threads = 2;
  return o;
}

std::string sample(const std::string& name) { return std::string(CURVEMESH_SAMPLES_DIR) + "/" + name; }

// Every element certified, and every boundary node the curving did not hold back within 1e-9 x
// diagonal of its CAD entity, by an unseeded projection (not the report's own measure).
void expect_certified_on_cad(const PipelineResult& r, bool all_on_cad) {
  ASSERT_TRUE(r.high_order && r.quality && r.certification);
  const HighOrderTetMesh& m = r.high_order->mesh;
  EXPECT_EQ(r.quality->certified_valid, m.tets.rows());
  EXPECT_EQ(r.certification->status.size(), static_cast<size_t>(m.tets.rows()));
  const std::vector<int>& held = r.high_order->report.relaxed_nodes;
  if (all_on_cad) EXPECT_TRUE(held.empty()) << held.size() << " nodes held back";
  const double diagonal = r.cad.info.bbox_diagonal;
  double worst = 0;
  long checked = 0;
  for (Eigen::Index i = 0; i < m.nodes.rows(); ++i) {
    if (m.node_dim(i) < 1 || m.node_dim(i) > 2 || std::binary_search(held.begin(), held.end(), static_cast<int>(i)))
      continue;
    const Eigen::Vector3d p = m.nodes.row(i).transpose();
    const double d = m.node_dim(i) == 1 ? project_to_edge(r.cad, m.node_entity(i), p).distance
                                        : project_to_face(r.cad, m.node_entity(i), p).distance;
    worst = std::max(worst, d);
    ++checked;
  }
  EXPECT_GT(checked, 0);
  EXPECT_LE(worst, 1e-9 * diagonal);
}

TEST(PipelineOrderP, SphereInBoxP3IsCertifiedOnTheCadWhereBoundaryOnlyInverts) {
  PipelineOptions options = order_options(sample("sphere_in_box.step"), 3);
  options.size = 8;  // coarse: the thin layer on the sphere folds with the boundary nodes alone
  options.curving.mode = CurveMode::boundary_only;
  const PipelineResult naive = run_pipeline_unchecked(options, silent_log());
  ASSERT_TRUE(naive.quality);
  EXPECT_GT(naive.quality->certified_invalid + naive.quality->undecided, 0);
  options.curving.mode = CurveMode::elastic;
  const PipelineResult r = run_pipeline_unchecked(options, silent_log());
  expect_certified_on_cad(r, true);
  EXPECT_EQ(r.high_order->mesh.tets.cols(), 20);
  EXPECT_EQ(r.high_order->mesh.tets.rows(), naive.high_order->mesh.tets.rows());  // the same linear mesh

  // Gmsh reads the file back: 20-node tets (type 29) and 10-node triangles (type 21).
  if (!io::testing::python_has("gmsh")) GTEST_SKIP() << "python3-gmsh absent";
  const std::string path = io::testing::temp_dir("order_p_sphere") + "/p3.msh";
  io::write_mesh(path, io::to_volume_mesh_data(r.high_order->mesh));
  const char* script = R"(
import sys, gmsh
gmsh.initialize(["-v", "0"])
gmsh.option.setNumber("General.Terminal", 0)
gmsh.open(sys.argv[1])
types, tags, _ = gmsh.model.mesh.getElements()
count = {int(t): len(x) for t, x in zip(types, tags)}
print(count.get(29, 0), count.get(21, 0), len(gmsh.model.mesh.getNodes()[0]))
gmsh.finalize()
)";
  std::ostringstream expected;
  expected << r.high_order->mesh.tets.rows() << " " << r.high_order->mesh.boundary_triangles.rows() << " "
           << r.high_order->mesh.nodes.rows() << "\n";
  EXPECT_EQ(io::testing::run_python(script, {path}).output, expected.str());
}

// The same linear mesh at orders `low` and `high`, unoptimised: the higher order is certified on
// the CAD and its faces' max and mean distance to it are below `factor` x the lower order's.
PipelineResult expect_closer_to_the_cad(const std::string& input, int low, int high, double factor) {
  PipelineOptions options = order_options(input, low);
  options.optimize = false;
  const PipelineResult lower = run_pipeline(options, silent_log());
  options.order = high;
  PipelineResult higher = run_pipeline(options, silent_log());
  expect_certified_on_cad(higher, true);
  EXPECT_TRUE(lower.fidelity && higher.fidelity);
  if (!lower.fidelity || !higher.fidelity) return higher;
  EXPECT_EQ(lower.volume.tets, higher.volume.tets);
  EXPECT_LT(higher.fidelity->max_curved_deviation, factor * lower.fidelity->max_curved_deviation);
  EXPECT_LT(higher.fidelity->mean_curved_deviation_rel, factor * lower.fidelity->mean_curved_deviation_rel);
  return higher;
}

TEST(PipelineOrderP, P3FacesAreCloserToTheCadThanP2) {
  const PipelineResult p3 = expect_closer_to_the_cad(sample("torus.step"), 2, 3, 0.5);
  // --threads does not change the mesh.
  PipelineOptions options = order_options(sample("torus.step"), 3);
  options.optimize = false;
  options.threads = 1;
  EXPECT_EQ(run_pipeline(options, silent_log()).high_order->mesh.nodes, p3.high_order->mesh.nodes);
}

// P4's face nodes follow all its curved edge nodes (edge_blend): on the torus its faces are many
// times closer than P3's (43x measured; face nodes from a quadratic through the middle edge nodes
// only gave 1.0x).
TEST(PipelineOrderP, P4FacesAreCloserToTheCadThanP3) { expect_closer_to_the_cad(sample("torus.step"), 3, 4, 0.1); }

TEST(PipelineOrderP, CorpusFilesAtP3AreCertifiedOnTheCad) {
  for (const char* name : {"sphere_revolved.step", "torus_single_face.stp", "box_cyl_hole.stp",
                           "cube_cylinder_2solids.step", "thin_plate_interface.step"}) {
    const std::string path = std::string(CURVEMESH_CAD_REAL_DIR) + "/" + name;
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
    SCOPED_TRACE(name);
    expect_certified_on_cad(run_pipeline(order_options(path, 3), silent_log()), true);
  }
}

// wing_in_box at P3: the loop leaves boundary nodes short of the CAD at the thin trailing edge;
// the repair, the surface retry at their face corners and the order-p optimiser give a certified
// mesh with every boundary node on the CAD (run_pipeline throws otherwise).
TEST(PipelineOrderP, WingInBoxP3IsCertifiedWithEveryNodeOnTheCad) {
  const PipelineResult r = run_pipeline(order_options(sample("wing_in_box.step"), 3), silent_log());
  expect_certified_on_cad(r, true);
  ASSERT_TRUE(r.optimization);
  EXPECT_GE(r.optimization->min_quality_after, r.optimization->min_quality_before);
  EXPECT_GE(r.quality->min_scaled_jacobian, r.optimization->min_quality_after - 1e-12);
}

// The order-p optimiser moves nodes (torus P3: two elements below the target) and its mesh does not
// depend on --threads.
TEST(PipelineOrderP, OptimisedP3MeshIsTheSameForOneAndTwoThreads) {
  PipelineOptions options = order_options(sample("torus.step"), 3);
  const PipelineResult two = run_pipeline(options, silent_log());
  ASSERT_TRUE(two.optimization);
  EXPECT_GT(two.optimization->moved_nodes, 0);
  options.threads = 1;
  EXPECT_EQ(run_pipeline(options, silent_log()).high_order->mesh.nodes, two.high_order->mesh.nodes);
}

// The optimiser slides boundary nodes along the CAD and keeps the curved faces between them as
// close to it as the curving left them: on the same linear mesh, no boundary triangle of the
// optimised P3 sphere-in-box deviates more than the unoptimised mesh's worst (the unguarded slides
// made the max 12x larger, 1.1e-6 -> 1.3e-5 x diagonal), and the worst element is still raised.
TEST(PipelineOrderP, OptimiserKeepsTheP3FacesAsCloseToTheCad) {
  PipelineOptions options = order_options(sample("sphere_in_box.step"), 3);
  options.optimize = false;
  const PipelineResult off = run_pipeline(options, silent_log());
  options.optimize = true;
  const PipelineResult on = run_pipeline(options, silent_log());
  expect_certified_on_cad(on, true);
  ASSERT_TRUE(off.fidelity && on.fidelity && on.optimization && off.quality && on.quality);
  const HighOrderTetMesh &a = off.high_order->mesh, &b = on.high_order->mesh;
  ASSERT_EQ(a.boundary_triangles, b.boundary_triangles);  // the same linear mesh and boundary
  long slid = 0;
  for (Eigen::Index i = 0; i < a.nodes.rows(); ++i) slid += a.node_dim(i) > 0 && a.node_dim(i) < 3 && a.nodes.row(i) != b.nodes.row(i);
  EXPECT_GT(slid, 0) << "no boundary node moved: nothing tested";
  EXPECT_LE(on.fidelity->max_curved_deviation, 1.01 * off.fidelity->max_curved_deviation);
  EXPECT_GT(on.quality->min_scaled_jacobian, off.quality->min_scaled_jacobian);
}

// Order 4 generalises: a certified P4 mesh of 35-node tets on the CAD.
TEST(PipelineOrderP, TorusP4IsCertifiedOnTheCad) {
  const PipelineResult r = run_pipeline(order_options(sample("torus.step"), 4), silent_log());
  expect_certified_on_cad(r, true);
  EXPECT_EQ(r.high_order->mesh.tets.cols(), 35);
}

TEST(PipelineOrderP, RefusesOrdersAndInputsItCannotDo) {
  for (int order : {0, 5}) {
    try {
      run_pipeline(order_options(sample("torus.step"), order), silent_log());
      ADD_FAILURE() << "order " << order << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::usage);
    }
  }
  PipelineOptions options = order_options(sample("torus.step"), 3);
  options.input_mesh = sample("torus.step");  // refused before it is read
  EXPECT_THROW(run_pipeline(options, silent_log()), Error);
}

}  // namespace
}  // namespace curvemesh
