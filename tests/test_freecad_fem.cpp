// FreeCAD FEM end to end (issue 17): a cad-sample meshed by the CurvedMesh macro's own function,
// a static analysis solved by FreeCAD's CalculiX workflow (femtools.ccxtools), and the same
// analysis on FreeCAD's Gmsh mesh (2nd order) as the reference. The FreeCAD side is
// tests/freecad_fem_compare.py. Skips when freecadcmd, ccx or gmsh is missing
// (scripts/install-deps.sh --test installs freecad-python3, calculix-ccx and gmsh).
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <sstream>

#include "freecad_test_support.h"

namespace {

using namespace curvemesh::testing;

using Values = std::map<std::string, std::vector<std::string>>;

/// "#CM# KEY v1 v2 ..." lines as KEY -> values.
Values parse_values(const std::string& output) {
  Values values;
  for (const auto& line : tagged_lines(output, "#CM# ")) {
    auto fields = split_fields(line);
    values[fields.key] = std::move(fields.values);
  }
  return values;
}

double number(const Values& v, const std::string& key, size_t i) {
  const auto it = v.find(key);
  return it == v.end() || it->second.size() <= i ? std::nan("") : std::stod(it->second[i]);
}

/// FreeCAD's lines that report an error: "ERROR" anywhere, or its console's "Error..." prints.
std::vector<std::string> error_lines(const std::string& output) {
  std::vector<std::string> lines;
  std::istringstream in(output);
  std::string line;
  while (std::getline(in, line))
    if (line.find("ERROR") != std::string::npos || line.find("Error") != std::string::npos) lines.push_back(line);
  return lines;
}

class FreecadFem : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* program : {"freecadcmd", "ccx", "gmsh"})
      if (!have_program(program)) GTEST_SKIP() << program << " not installed (scripts/install-deps.sh --test)";
    ASSERT_TRUE(std::filesystem::exists(curvemesh_binary())) << curvemesh_binary();
    dir_ = fresh_temp_dir(std::string("fem_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override {
    if (!dir_.empty() && !HasFailure()) std::filesystem::remove_all(dir_);
  }

  /// Runs the comparison on cad-samples/`sample` and checks everything but the figures' match.
  Values solve_both(const std::string& sample, double size_ours, double size_gmsh, double force) {
    const std::string script = std::string(CURVEMESH_SOURCE_DIR) + "/tests/freecad_fem_compare.py";
    std::ostringstream vars;
    vars << "STEP = '" << CURVEMESH_SAMPLES_DIR << "/" << sample << "'\nMACRO = '" << CURVEMESH_SOURCE_DIR
         << "/freecad/CurvedMesh.FCMacro'\nWORKDIR = '" << dir_ << "/work'\nSIZE_OURS = " << size_ours
         << "\nSIZE_GMSH = " << size_gmsh << "\nFORCE_N = " << force << "\nexec(open('" << script << "').read())\n";
    const auto run = run_freecad_with(dir_, "CURVEMESH_BIN=" + shell_quote(curvemesh_binary()), vars.str());
    output_ = run.output;
    EXPECT_EQ(run.exit_code, 0) << run.output;
    const Values v = parse_values(run.output);
    EXPECT_TRUE(v.count("DONE")) << run.output;
    // No error in FreeCAD's report, the log level included (the script turns it on).
    EXPECT_EQ(error_lines(run.output), std::vector<std::string>{}) << run.output;
    for (const std::string tag : {"OURS", "GMSH"}) {
      const double nodes = number(v, tag + "_MESH", 0), tets = number(v, tag + "_MESH", 1);
      EXPECT_GT(tets, 0) << tag;
      EXPECT_EQ(number(v, tag + "_MESH", 2), tets) << tag << ": not all tets have 10 nodes";
      EXPECT_EQ(v.count(tag + "_PREREQUISITES") ? v.at(tag + "_PREREQUISITES").at(0) : "", "ok") << tag;
      EXPECT_GT(number(v, tag + "_ELEMENT_BLOCKS", 0), 0) << tag;
      EXPECT_EQ(number(v, tag + "_ELEMENT_BLOCKS", 1), number(v, tag + "_ELEMENT_BLOCKS", 0))
          << tag << ": FreeCAD's deck has element blocks other than C3D10";
      EXPECT_EQ(number(v, tag + "_CCX", 0), 0) << tag << ": ccx exit code";
      EXPECT_EQ(number(v, tag + "_CCX", 1), 1) << tag << ": ccx did not finish its job";
      EXPECT_EQ(number(v, tag + "_CCX", 2), 0) << tag << ": nonpositive jacobian";
      EXPECT_EQ(number(v, tag + "_RESULTS", 0), 1) << tag << ": no result object";
      EXPECT_EQ(number(v, tag + "_DISPLACEMENT", 0), nodes) << tag << ": one displacement per node";
      EXPECT_EQ(number(v, tag + "_DISPLACEMENT", 1), 1) << tag << ": non-finite displacement";
    }
    // The CAD groups are kept on the mesh object, none in the FemMesh FreeCAD's writer walks.
    EXPECT_EQ(number(v, "OURS_FEMMESH_GROUPS", 0), 0);
    EXPECT_EQ(number(v, "OURS_ELEMENT_GROUPS", 0), number(v, "OURS_ELEMENT_GROUPS", 1)) << "one face_<k> per face";
    EXPECT_EQ(number(v, "OURS_ELEMENT_GROUPS", 2), number(v, "OURS_ELEMENT_GROUPS", 3)) << "one solid_<k> per solid";
    EXPECT_EQ(number(v, "OURS_GROUP_TYPES", 0), 1) << "face groups must hold boundary faces";
    EXPECT_EQ(number(v, "OURS_GROUP_TYPES", 1), 1) << "solid groups must partition the tets";
    return v;
  }

  /// Max displacements within `tolerance` of each other, relative to the Gmsh mesh's.
  void expect_same_displacement(const Values& v, double tolerance) {
    const double ours = number(v, "OURS_DISPLACEMENT", 2), gmsh = number(v, "GMSH_DISPLACEMENT", 2);
    const double relative = std::abs(ours - gmsh) / gmsh;
    std::cout << "max displacement: ours " << ours << " mm (" << number(v, "OURS_MESH", 0) << " nodes, "
              << number(v, "OURS_MESH", 1) << " tets), Gmsh " << gmsh << " mm (" << number(v, "GMSH_MESH", 0)
              << " nodes, " << number(v, "GMSH_MESH", 1) << " tets), relative difference " << relative << "\n";
    EXPECT_GT(gmsh, 0);
    EXPECT_LE(relative, tolerance) << ours << " against " << gmsh;
  }

  std::string dir_, output_;
};

// L-bracket (fillets, two holes) held by the back of its upright leg, 500 N at the end of the
// other leg; one steel material.
TEST_F(FreecadFem, BracketMaxDisplacementMatchesFreecadsGmshMesh) {
  const Values v = solve_both("bracket.step", 3, 2.4, 500);
  expect_same_displacement(v, 0.01);
}

// Two boxes sharing a face, steel and aluminium: with two materials FreeCAD's writer looks for its
// own element groups in any mesh that has groups (the macro's groups are not in the FemMesh).
TEST_F(FreecadFem, TwoMaterialsMaxDisplacementMatchesWithACleanReport) {
  const Values v = solve_both("two_boxes.step", 5, 4, 500);
  expect_same_displacement(v, 0.01);
}

}  // namespace
