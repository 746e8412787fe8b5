// --units: the mesh is written in the CAD file's unit by default, or converted to mm, m or in;
// the report says which. Coordinates are read back with Gmsh's own reader.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_support.h"
#include "io_test_support.h"

namespace curvemesh::testing {
namespace {

using io::testing::gmsh_node_coordinates;
using io::testing::python_has;
using io::testing::temp_dir;

const std::string kSample = std::string(CURVEMESH_SAMPLES_DIR) + "/two_boxes.step";  // in mm

struct UnitRun {
  CommandResult result;
  std::string mesh;
  nlohmann::json report;
};

UnitRun run_units(const std::string& dir, const std::string& name, const std::string& options) {
  UnitRun run;
  run.mesh = dir + "/" + name + ".msh";
  const std::string report = dir + "/" + name + ".json";
  run.result = run_command(curvemesh_binary() + " " + shell_quote(kSample) + " -o " + shell_quote(run.mesh) +
                           " --report " + shell_quote(report) + " -q " + options);
  if (std::ifstream(report).good()) run.report = nlohmann::json::parse(read_text(report));
  return run;
}

TEST(CliUnits, MetresAndMillimetresDifferByExactlyAThousand) {
  const std::string dir = temp_dir("cli_units");
  const std::string coarse = "--relative-size 0.3 ";
  const UnitRun m = run_units(dir, "m", coarse + "--units m"), mm = run_units(dir, "mm", coarse + "--units mm"),
                in = run_units(dir, "in", coarse + "--units in"), file = run_units(dir, "file", coarse);
  for (const UnitRun* run : {&m, &mm, &in, &file}) ASSERT_EQ(run->result.exit_code, 0) << run->result.output;

  // The report names the unit of the written mesh; the CAD facts stay in the file's (mm).
  EXPECT_EQ(m.report["units"], "mm");
  EXPECT_EQ(m.report["mesh"]["units"], "m");
  EXPECT_EQ(m.report["mesh"]["scale_from_file"].get<double>(), 1e-3);
  EXPECT_EQ(mm.report["mesh"]["units"], "mm");
  EXPECT_EQ(mm.report["mesh"]["scale_from_file"].get<double>(), 1.0);
  EXPECT_EQ(in.report["mesh"]["units"], "in");
  EXPECT_EQ(file.report["mesh"]["units"], "mm");
  EXPECT_EQ(m.report["cad"]["bbox_diagonal"], mm.report["cad"]["bbox_diagonal"]);
  EXPECT_DOUBLE_EQ(mm.report["mesh"]["size"].get<double>(), 1000 * m.report["mesh"]["size"].get<double>());
  EXPECT_DOUBLE_EQ(mm.report["mesh"]["linear_volume"].get<double>(),
                   1e9 * m.report["mesh"]["linear_volume"].get<double>());
  // The file's own unit is no conversion at all: the same bytes.
  EXPECT_EQ(read_text(file.mesh), read_text(mm.mesh));

  if (!python_has("gmsh")) GTEST_SKIP() << "python3-gmsh not installed";
  const auto xm = gmsh_node_coordinates(m.mesh), xmm = gmsh_node_coordinates(mm.mesh),
             xin = gmsh_node_coordinates(in.mesh);
  ASSERT_GT(xmm.size(), 100u);
  ASSERT_EQ(xm.size(), xmm.size());
  ASSERT_EQ(xin.size(), xmm.size());
  double worst_m = 0, worst_in = 0, extent = 0;
  for (std::size_t i = 0; i < xmm.size(); ++i) {
    extent = std::max(extent, std::abs(xmm[i]));
    worst_m = std::max(worst_m, std::abs(xmm[i] - 1000 * xm[i]) / std::max(std::abs(xmm[i]), 1e-300));
    worst_in = std::max(worst_in, std::abs(xmm[i] - 25.4 * xin[i]) / std::max(std::abs(xmm[i]), 1e-300));
  }
  EXPECT_GT(extent, 10.0);           // the sample's coordinates are tens of mm
  EXPECT_LE(worst_m, 4e-16) << "m and mm coordinates differ by more than a rounding of 1000";
  EXPECT_LE(worst_in, 4e-16);
  std::filesystem::remove_all(dir);
}

// --size is in the unit of --units: 0.01 m is the 10 mm of the file, so the same mesh.
TEST(CliUnits, SizeIsInTheMeshUnit) {
  const std::string dir = temp_dir("cli_units_size");
  const UnitRun m = run_units(dir, "m", "--units m --size 0.01"), mm = run_units(dir, "mm", "--size 10");
  ASSERT_EQ(m.result.exit_code, 0) << m.result.output;
  ASSERT_EQ(mm.result.exit_code, 0) << mm.result.output;
  EXPECT_EQ(m.report["mesh"]["tetrahedra"], mm.report["mesh"]["tetrahedra"]);
  EXPECT_DOUBLE_EQ(m.report["mesh"]["size"].get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(mm.report["mesh"]["size"].get<double>(), 10.0);
  std::filesystem::remove_all(dir);
}

TEST(CliUnits, UnknownUnitIsAUsageError) {
  const std::string dir = temp_dir("cli_units_bad");
  const UnitRun bad = run_units(dir, "bad", "--units cm");
  EXPECT_EQ(bad.result.exit_code, 2) << bad.result.output;
  EXPECT_NE(bad.result.output.find("--units"), std::string::npos) << bad.result.output;
  EXPECT_FALSE(std::filesystem::exists(bad.mesh));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace curvemesh::testing
