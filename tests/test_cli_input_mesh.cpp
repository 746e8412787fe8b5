// End-to-end runs of `curvemesh part.step --mesh linear.msh -o curved.msh`: a Gmsh mesh is curved,
// certified and written with the input's tets and groups, the same for any --threads; a mesh
// that does not lie on the CAD fails with exit 3, one error line and no output file.
// Skips when gmsh is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "curvemesh/io/msh.h"
#include "gmsh_mesh_support.h"

namespace curvemesh::testing {
namespace {

std::string sample(const std::string& name) { return std::string(CURVEMESH_SAMPLES_DIR) + "/" + name; }

struct MeshRun {
  CommandResult result;
  nlohmann::json report;
};

MeshRun curvemesh_on_mesh(const std::string& step, const std::string& mesh, const std::string& out,
                      const std::string& options) {
  const std::string report = out + ".json";
  MeshRun run;
  run.result = run_command(curvemesh_binary() + " " + shell_quote(step) + " --mesh " + shell_quote(mesh) + " -o " +
                           shell_quote(out) + " --report " + shell_quote(report) + " " + options);
  if (std::filesystem::exists(report)) run.report = nlohmann::json::parse(read_text(report));
  return run;
}

TEST(CliInputMesh, AGmshMeshIsCurvedWithItsTetsAndGroupsWhateverTheThreads) {
  if (!have_gmsh()) GTEST_SKIP() << kGmshBinary << " absent";
  const std::string dir = gmsh_work_dir("cli");
  write_text(dir + "/in.geo", "SetFactory(\"OpenCASCADE\");\nMerge \"" + sample("sphere_in_box.step") +
                                  "\";\nPhysical Surface(\"outer\", 50) = {1, 2, 3, 4, 5, 6};\n"
                                  "Physical Surface(\"ball\", 60) = {7};\nPhysical Volume(\"gap\", 9) = {1};\n");
  ASSERT_EQ(gmsh_linear(dir + "/in.geo", dir + "/in.msh", "msh41", true).exit_code, 0);
  const io::MshReadResult in = io::read_msh(dir + "/in.msh");
  const MeshRun one = curvemesh_on_mesh(sample("sphere_in_box.step"), dir + "/in.msh", dir + "/one.msh", "--threads 1");
  const MeshRun two = curvemesh_on_mesh(sample("sphere_in_box.step"), dir + "/in.msh", dir + "/two.msh", "--threads 2 -v");
  ASSERT_EQ(one.result.exit_code, 0) << one.result.output;
  ASSERT_EQ(two.result.exit_code, 0) << two.result.output;
  EXPECT_TRUE(read_text(dir + "/one.msh") == read_text(dir + "/two.msh")) << "--threads 1 and 2 differ";
  const auto& r = one.report;
  EXPECT_EQ(r["volume_from"], "input mesh");
  EXPECT_EQ(r["input_mesh"]["format"], "msh 4.1 binary");
  EXPECT_EQ(r["quality"]["certified_valid"].get<long>(), in.mesh.tets.rows());
  EXPECT_LT(r["geometry"]["max_boundary_node_distance_rel"].get<double>(), 1e-9);
  EXPECT_EQ(r["timings_s"]["surface"].get<double>(), 0.0);
  EXPECT_GT(r["timings_s"]["volume"].get<double>(), 0.0);
  EXPECT_NE(two.result.output.find("volume: from"), std::string::npos) << two.result.output;

  const io::MshReadResult out = io::read_msh(dir + "/one.msh");
  EXPECT_EQ(out.mesh.order, 2);
  EXPECT_EQ(out.mesh.tets.rows(), in.mesh.tets.rows());
  const std::set<int> regions(out.mesh.tet_region.data(), out.mesh.tet_region.data() + out.mesh.tet_region.size());
  const std::set<int> faces(out.mesh.triangle_face.data(), out.mesh.triangle_face.data() + out.mesh.triangle_face.size());
  EXPECT_EQ(regions, (std::set<int>{9}));
  EXPECT_EQ(faces, (std::set<int>{50, 60}));
  // The input's group names are carried to every format that names groups.
  std::set<std::tuple<int, int, std::string>> names;
  for (const io::MshPhysicalName& p : out.physical_names) names.insert({p.dim, p.tag, p.name});
  EXPECT_EQ(names, (std::set<std::tuple<int, int, std::string>>{{2, 50, "outer"}, {2, 60, "ball"}, {3, 9, "gap"}}));
  const MeshRun inp = curvemesh_on_mesh(sample("sphere_in_box.step"), dir + "/in.msh", dir + "/one.inp", "--threads 2");
  ASSERT_EQ(inp.result.exit_code, 0) << inp.result.output;
  const std::string deck = read_text(dir + "/one.inp");
  for (const char* line : {"ELSET=gap\n", "NSET=outer\n", "NSET=ball\n", "*SURFACE, NAME=ball, TYPE=ELEMENT"})
    EXPECT_NE(deck.find(line), std::string::npos) << line;
  EXPECT_EQ(deck.find("solid_9"), std::string::npos);
}

TEST(CliInputMesh, AMeshOfAnotherShapeFailsWithExit3AndNoOutput) {
  if (!have_gmsh()) GTEST_SKIP() << kGmshBinary << " absent";
  const std::string dir = gmsh_work_dir("cli_wrong");
  ASSERT_EQ(gmsh_linear(sample("torus.step"), dir + "/torus.msh", "msh22").exit_code, 0);
  const MeshRun run = curvemesh_on_mesh(sample("bracket.step"), dir + "/torus.msh", dir + "/out.msh", "");
  EXPECT_EQ(run.result.exit_code, 3) << run.result.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out.msh"));
  EXPECT_NE(run.result.output.find("curvemesh: error [volume]"), std::string::npos) << run.result.output;
  EXPECT_EQ(run.report["error"]["exit_code"], 3);

  const MeshRun missing = curvemesh_on_mesh(sample("bracket.step"), dir + "/none.msh", dir + "/out.msh", "");
  EXPECT_EQ(missing.result.exit_code, 3) << missing.result.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out.msh"));
}

}  // namespace
}  // namespace curvemesh::testing
