// End-to-end runs of the CLI on the project's samples: the mesh is written, certified, read back
// by Gmsh with one physical group per CAD face, and the same input gives the same file.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_support.h"
#include "io_test_support.h"

namespace curvemesh::testing {
namespace {

using io::testing::python_has;
using io::testing::run_python;
using io::testing::temp_dir;

std::string sample(const std::string& name) { return std::string(CURVEMESH_SAMPLES_DIR) + "/" + name; }

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct SampleRun {
  CommandResult result;
  std::string mesh;
  nlohmann::json report;
};

SampleRun run_sample(const std::string& name, const std::string& options, const std::string& tag) {
  const std::string dir = temp_dir("cli_run_" + tag);
  SampleRun run;
  run.mesh = dir + "/out.msh";
  run.result = run_command(curvemesh_binary() + " " + shell_quote(sample(name)) + " -o " + shell_quote(run.mesh) +
                           " --report " + shell_quote(dir + "/report.json") + " " + options);
  // A failed run writes its report too (with an "error" object).
  if (std::ifstream(dir + "/report.json").good()) run.report = nlohmann::json::parse(read_file(dir + "/report.json"));
  return run;
}

// Counts read by Gmsh's own reader: "<nodes> <tet10> <tri6> <tet4> <tri3> <dim-2 physical groups>".
std::string gmsh_counts(const std::string& mesh) {
  const char* script = R"(
import sys, gmsh
gmsh.initialize(); gmsh.option.setNumber("General.Terminal", 0)
gmsh.open(sys.argv[1])
tags, _, _ = gmsh.model.mesh.getNodes()
types, element_tags, _ = gmsh.model.mesh.getElements()
def count(t):
    return sum(len(tt) for ty, tt in zip(types, element_tags) if ty == t)
print(len(tags), count(11), count(9), count(4), count(2), len(gmsh.model.getPhysicalGroups(2)))
gmsh.finalize()
)";
  return run_python(script, {mesh}).output;
}

TEST(CliRun, DefaultSampleCurvedCertifiedAndReadByGmsh) {
  const SampleRun run = run_sample("bracket.step", "", "bracket");
  ASSERT_EQ(run.result.exit_code, 0) << run.result.output;
  const auto& r = run.report;
  for (const char* key : {"input", "units", "cad", "surface", "mesh", "curving", "quality", "geometry", "timings_s"})
    EXPECT_TRUE(r.contains(key)) << key;
  EXPECT_EQ(r["mesh"]["order"], 2);
  EXPECT_TRUE(r["curving"]["converged"].get<bool>());
  const long tets = r["mesh"]["tetrahedra"];
  EXPECT_GT(tets, 100);
  EXPECT_EQ(r["quality"]["certified_valid"].get<long>(), tets);
  EXPECT_EQ(r["quality"]["certified_invalid"].get<long>(), 0);
  EXPECT_EQ(r["quality"]["undecided"].get<long>(), 0);
  EXPECT_LT(r["geometry"]["max_boundary_node_distance_rel"].get<double>(), 1e-9);
  for (const char* stage :
       {"cad", "surface", "volume", "curving", "quality", "write", "total", "quality_certify", "quality_fidelity"})
    EXPECT_GE(r["timings_s"][stage].get<double>(), 0.0) << stage;
  EXPECT_LE(r["timings_s"]["quality_certify"].get<double>() + r["timings_s"]["quality_fidelity"].get<double>(),
            r["timings_s"]["quality"].get<double>() * (1 + 1e-12));

  if (!python_has("gmsh")) GTEST_SKIP() << "python3-gmsh not installed";
  std::istringstream counts(gmsh_counts(run.mesh));
  long nodes = 0, tet10 = 0, tri6 = 0, tet4 = 0, tri3 = 0, face_groups = 0;
  ASSERT_TRUE(counts >> nodes >> tet10 >> tri6 >> tet4 >> tri3 >> face_groups) << gmsh_counts(run.mesh);
  EXPECT_EQ(nodes, r["mesh"]["nodes"].get<long>());
  EXPECT_EQ(tet10, tets);
  EXPECT_EQ(tri6, r["mesh"]["boundary_triangles"].get<long>());
  EXPECT_EQ(tet4 + tri3, 0);
  EXPECT_EQ(face_groups, r["cad"]["faces"].get<long>());
}

// wing_in_box's leading edge (radius ~0.5 against a size of 5.7) is coarse at 8 segments per
// circle: the elastic loop slows down and stops; the repair brings thousands of boundary nodes onto
// the CAD, but not the few at folded face corners, where the surface is meshed again, refined (the
// report describes the attempt kept).
TEST(CliRun, TheRepairAndALocalRefinementPutTheWingOnTheCad) {
  const SampleRun run = run_sample("wing_in_box.step", "", "wing_retry");
  ASSERT_EQ(run.result.exit_code, 0) << run.result.output;
  const auto& r = run.report;
  EXPECT_NE(run.result.output.find("curving: the repair brought"), std::string::npos) << run.result.output;
  EXPECT_EQ(r["curving"]["relaxed_edges"].get<int>(), 0);
  EXPECT_TRUE(r["curving"]["converged"].get<bool>());
  EXPECT_EQ(r["quality"]["certified_valid"].get<long>(), r["mesh"]["tetrahedra"].get<long>());
  EXPECT_LT(r["geometry"]["max_boundary_node_distance_rel"].get<double>(), 1e-9);
  EXPECT_NE(run.result.output.find("meshing the surface again, refined at"), std::string::npos) << run.result.output;
  EXPECT_EQ(r["surface"]["kept_attempt"].get<int>(), r["surface"]["attempts"].get<int>());

  // Without retries the first attempt is the result: certified, and its only nodes off the CAD are
  // the ones it reports held back. Such a mesh is an error (exit 5) unless --allow-partial.
  const SampleRun strict = run_sample("wing_in_box.step", "--curvature-retries 0", "wing_no_retry_strict");
  const SampleRun once = run_sample("wing_in_box.step", "--curvature-retries 0 --allow-partial", "wing_no_retry");
  ASSERT_EQ(once.result.exit_code, 0) << once.result.output;
  const bool held = once.report["curving"]["relaxed_edges"].get<int>() > 0;
  EXPECT_EQ(strict.result.exit_code, held ? 5 : 0) << strict.result.output;
  if (held) EXPECT_NE(strict.result.output.find("off the CAD"), std::string::npos) << strict.result.output;
  const auto& o = once.report;
  EXPECT_EQ(o["surface"]["attempts"].get<int>(), 1);
  EXPECT_EQ(o["quality"]["certified_valid"].get<long>(), o["mesh"]["tetrahedra"].get<long>());
  EXPECT_EQ(o["curving"]["relaxed_edges"].get<int>() == 0,
            o["geometry"]["max_boundary_node_distance_rel"].get<double>() < 1e-9);
}

TEST(CliRun, LinearOrderWritesFourNodeTets) {
  const SampleRun run = run_sample("two_boxes.step", "--order 1", "linear");
  ASSERT_EQ(run.result.exit_code, 0) << run.result.output;
  EXPECT_EQ(run.report["mesh"]["order"], 1);
  EXPECT_FALSE(run.report.contains("curving"));
  if (!python_has("gmsh")) GTEST_SKIP() << "python3-gmsh not installed";
  std::istringstream counts(gmsh_counts(run.mesh));
  long nodes = 0, tet10 = 0, tri6 = 0, tet4 = 0, tri3 = 0, face_groups = 0;
  ASSERT_TRUE(counts >> nodes >> tet10 >> tri6 >> tet4 >> tri3 >> face_groups);
  EXPECT_EQ(tet4, run.report["mesh"]["tetrahedra"].get<long>());
  EXPECT_EQ(tet10 + tri6, 0);
  EXPECT_EQ(face_groups, run.report["cad"]["faces"].get<long>());
}

TEST(CliRun, SameInputSameMeshWhateverTheThreads) {
  const SampleRun one = run_sample("torus.step", "--threads 1", "det1");
  const SampleRun two = run_sample("torus.step", "--threads 2", "det2");
  ASSERT_EQ(one.result.exit_code, 0) << one.result.output;
  ASSERT_EQ(two.result.exit_code, 0) << two.result.output;
  const std::string a = read_file(one.mesh), b = read_file(two.mesh);
  EXPECT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "meshes differ between --threads 1 and --threads 2";
}

TEST(CliRun, OptimisationRaisesTheWorstElementAndKeepsTheBoundaryOnTheCad) {
  const SampleRun off = run_sample("sphere_in_box.step", "--optimize off", "opt_off");
  const SampleRun on = run_sample("sphere_in_box.step", "", "opt_on");
  ASSERT_EQ(off.result.exit_code, 0) << off.result.output;
  ASSERT_EQ(on.result.exit_code, 0) << on.result.output;
  const double before = off.report["quality"]["min_scaled_jacobian"].get<double>();
  const double after = on.report["quality"]["min_scaled_jacobian"].get<double>();
  EXPECT_GT(after, before);
  EXPECT_EQ(on.report["quality"]["certified_invalid"].get<long>() + on.report["quality"]["undecided"].get<long>(), 0);
  EXPECT_LT(on.report["geometry"]["max_boundary_node_distance_rel"].get<double>(), 1e-9);
  EXPECT_GT(on.report["optimize"]["moved_nodes"].get<long>(), 0);
  // The report's coefficient bound is a lower bound of the certified scaled Jacobian.
  EXPECT_LE(on.report["optimize"]["min_scaled_jacobian_after"].get<double>(), after + 1e-12);
  EXPECT_FALSE(off.report.contains("optimize"));
}

TEST(CliRun, QuietPrintsNothingAndVerbosePrintsTimings) {
  const SampleRun quiet = run_sample("two_boxes.step", "-q", "quiet");
  ASSERT_EQ(quiet.result.exit_code, 0) << quiet.result.output;
  EXPECT_EQ(quiet.result.output, "");
  const SampleRun verbose = run_sample("two_boxes.step", "-v", "verbose");
  ASSERT_EQ(verbose.result.exit_code, 0);
  for (const char* stage : {"cad", "surface", "volume", "curving", "quality", "write"})
    EXPECT_NE(verbose.result.output.find(std::string(stage) + " "), std::string::npos) << stage;
  EXPECT_NE(verbose.result.output.find("timings [s]"), std::string::npos);
}

}  // namespace
}  // namespace curvemesh::testing
