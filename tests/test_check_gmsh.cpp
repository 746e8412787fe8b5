// curvemesh-check against Gmsh's own verdict: Gmsh meshes corpus files at order 2, 3, 4 (one thread,
// fixed options), then Plugin(AnalyseMeshQuality) (tests/check_gmsh_quality.py, Debian's
// python3-gmsh) and curvemesh-check each say which tets have min det J <= 0. The sets must be
// equal wherever curvemesh-check decided (undecided tets are reported, not compared).
// Skips when the corpus, gmsh or /usr/bin/python3 with the gmsh module is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "cli_support.h"

namespace fs = std::filesystem;
using curvemesh::testing::run_command;
using curvemesh::testing::shell_quote;

namespace {

const std::string kCorpus = CURVEMESH_CAD_REAL_DIR;
const std::string kGmsh = "/usr/bin/gmsh";
const std::string kPython = "/usr/bin/python3";  // Debian's, where python3-gmsh lives (not pyenv's)

std::string check_binary() { return std::string(CURVEMESH_BINARY_DIR) + "/bin/curvemesh-check"; }
std::string gmsh_script() { return std::string(CURVEMESH_SOURCE_DIR) + "/tests/check_gmsh_quality.py"; }

std::string skip_reason() {
  if (!fs::is_directory(kCorpus)) return "corpus " + kCorpus + " absent";
  if (!fs::exists(kGmsh)) return "gmsh absent";
  if (run_command(kPython + " -c 'import gmsh'").exit_code != 0) return "python3-gmsh absent";
  return "";
}

fs::path work_dir(const std::string& name) {
  const fs::path dir = fs::path(CURVEMESH_BINARY_DIR) / "test_check_gmsh" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Gmsh's mesh of `cad` of order `order` with a fixed option set (one thread: deterministic);
// `optimize` is Mesh.HighOrderOptimize (0: none, 2: elastic + optimisation).
void gmsh_mesh(const std::string& cad, const fs::path& out, int order, int optimize, const std::string& format = "msh41",
               bool binary = false) {
  const std::string command = kGmsh + " " + shell_quote(cad) + " -3 -order " + std::to_string(order) +
                              " -nt 1 -v 1 -format " + format + (binary ? " -bin" : "") +
                              " -setnumber Mesh.Algorithm 6 -setnumber Mesh.Algorithm3D 1"
                              " -setnumber Mesh.HighOrderOptimize " + std::to_string(optimize) +
                              " -setnumber Mesh.RandomSeed 1 -o " + shell_quote(out.string());
  const auto r = run_command(command);
  ASSERT_EQ(r.exit_code, 0) << command << "\n" << r.output;
  ASSERT_TRUE(fs::exists(out)) << r.output;
}

void gmsh_p2(const std::string& cad, const fs::path& out, const std::string& format = "msh41", bool binary = false) {
  gmsh_mesh(cad, out, 2, 0, format, binary);
}

struct Verdict {
  long tets = 0;
  std::set<long> negative;
};

Verdict gmsh_verdict(const fs::path& msh) {
  const auto r = run_command(kPython + " " + shell_quote(gmsh_script()) + " " + shell_quote(msh.string()));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // The JSON is the last line (Gmsh may print warnings before it).
  const std::size_t start = r.output.rfind("{\"tets\"");
  EXPECT_NE(start, std::string::npos) << r.output;
  Verdict v;
  if (start == std::string::npos) return v;
  const auto j = nlohmann::json::parse(r.output.substr(start));
  v.tets = j["tets"];
  for (long t : j["negative"]) v.negative.insert(t);
  return v;
}

nlohmann::json check_report(const fs::path& msh, const std::string& extra, int* exit_code) {
  const fs::path report = msh.parent_path() / (msh.stem().string() + "_check.json");
  const auto r = run_command(shell_quote(check_binary()) + " " + shell_quote(msh.string()) + " -q --report " +
                             shell_quote(report.string()) + " " + extra);
  *exit_code = r.exit_code;
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.output;
  std::ifstream in(report);
  EXPECT_TRUE(in.good()) << r.output;
  return in.good() ? nlohmann::json::parse(in) : nlohmann::json::object();
}

struct Agreement {
  long gmsh_negative = 0, invalid = 0, undecided = 0;
};

// curvemesh-check's invalid tets of `msh` (of order `order`) must be Gmsh's negative ones,
// wherever curvemesh-check decided.
Agreement expect_agreement(const fs::path& msh, const std::string& label, int order) {
  const Verdict gmsh = gmsh_verdict(msh);
  int code = -1;
  const auto report = check_report(msh, "", &code);
  EXPECT_TRUE(report.contains("quality"));
  EXPECT_GT(gmsh.tets, 0);
  if (!report.contains("quality")) return {};
  EXPECT_EQ(report["mesh"]["tetrahedra"].get<long>(), gmsh.tets);
  EXPECT_EQ(report["mesh"]["order"].get<int>(), order);

  std::set<long> invalid, undecided;
  for (long t : report["invalid_elements"]) invalid.insert(t);
  for (long t : report["undecided_elements"]) undecided.insert(t);
  EXPECT_EQ(static_cast<long>(invalid.size()), report["quality"]["certified_invalid"].get<long>());
  EXPECT_EQ(static_cast<long>(undecided.size()), report["quality"]["undecided"].get<long>());
  EXPECT_EQ(code, invalid.empty() && undecided.empty() ? 0 : 1);

  // Compare where we decided.
  std::set<long> gmsh_decided;
  for (long t : gmsh.negative)
    if (!undecided.count(t)) gmsh_decided.insert(t);
  EXPECT_EQ(invalid, gmsh_decided) << label;
  std::printf("[agreement] %-28s P%d tets %6ld  gmsh neg %4zu  ours invalid %4zu  undecided %zu  certify %.3f s\n",
              label.c_str(), order, gmsh.tets, gmsh.negative.size(), invalid.size(), undecided.size(),
              report["timings_s"]["certify"].get<double>());
  return {static_cast<long>(gmsh.negative.size()), static_cast<long>(invalid.size()),
          static_cast<long>(undecided.size())};
}

class GmshAgreement : public ::testing::TestWithParam<const char*> {};

TEST_P(GmshAgreement, InvalidTetsAreExactlyGmshNegativeJacobians) {
  if (const auto why = skip_reason(); !why.empty()) GTEST_SKIP() << why;
  const std::string file = GetParam();
  const std::string cad = kCorpus + "/" + file;
  if (!fs::exists(cad)) GTEST_SKIP() << cad << " absent";
  const fs::path dir = work_dir(fs::path(file).stem().string());
  const fs::path msh = dir / "gmsh_p2.msh";
  ASSERT_NO_FATAL_FAILURE(gmsh_p2(cad, msh));

  const Agreement a = expect_agreement(msh, file, 2);
  RecordProperty("gmsh_negative", static_cast<int>(a.gmsh_negative));
  RecordProperty("check_invalid", static_cast<int>(a.invalid));
  RecordProperty("check_undecided", static_cast<int>(a.undecided));
}

// Files that Gmsh 4.8 meshes in about a second or two each; the MANIFEST lists several with
// negative Jacobians at default size.
INSTANTIATE_TEST_SUITE_P(Corpus, GmshAgreement,
                         ::testing::Values("tet.step", "sphere_revolved.step", "torus_single_face.stp",
                                           "box_cyl_hole.stp", "screw_occt.step", "cube_cylinder_2solids.step",
                                           "t20_bspline_part.step", "m6_screw_thread.step",
                                           "crankshaft_fillets.stp"),
                         [](const auto& info) {
                           std::string name = fs::path(info.param).stem().string();
                           std::replace_if(name.begin(), name.end(), [](char c) { return !std::isalnum(c); }, '_');
                           return name;
                         });

// P3 and P4 (types 29, 30 with 21, 23 triangles): Gmsh's unoptimised meshes of the torus sample and
// a corpus file have invalid tets (checked), and curvemesh-check finds exactly Gmsh's; Gmsh's
// optimised P3 torus has fewer (none with Gmsh 4.8) and the verdicts still agree.
struct HighOrderCase {
  const char* cad;  // "samples/<file>" or a corpus file
  int order;
};

void PrintTo(const HighOrderCase& c, std::ostream* os) { *os << c.cad << " P" << c.order; }

class GmshHighOrderAgreement : public ::testing::TestWithParam<HighOrderCase> {};

TEST_P(GmshHighOrderAgreement, InvalidTetsAreExactlyGmshNegativeJacobians) {
  if (const auto why = skip_reason(); !why.empty()) GTEST_SKIP() << why;
  const HighOrderCase c = GetParam();
  const std::string name = c.cad;
  const std::string cad = name.rfind("samples/", 0) == 0 ? std::string(CURVEMESH_SAMPLES_DIR) + name.substr(7)
                                                         : kCorpus + "/" + name;
  if (!fs::exists(cad)) GTEST_SKIP() << cad << " absent";
  const fs::path dir = work_dir(fs::path(name).stem().string() + "_p" + std::to_string(c.order));
  ASSERT_NO_FATAL_FAILURE(gmsh_mesh(cad, dir / "raw.msh", c.order, 0));
  const Agreement raw = expect_agreement(dir / "raw.msh", name, c.order);
  EXPECT_GT(raw.gmsh_negative, 0) << "no invalid tet to agree on";
  // --cad measures P1/P2 boundaries only: a usage error (exit 2), one line, no report.
  const fs::path report = dir / "cad.json";
  const auto r = run_command(shell_quote(check_binary()) + " " + shell_quote((dir / "raw.msh").string()) + " --cad " +
                             shell_quote(cad) + " --report " + shell_quote(report.string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--cad measures P1 and P2 meshes only"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(report));
  if (c.order == 3 && name.rfind("samples/", 0) == 0) {  // Gmsh's optimiser takes ~15 s here (minutes at P4)
    ASSERT_NO_FATAL_FAILURE(gmsh_mesh(cad, dir / "optimized.msh", c.order, 2));
    const Agreement optimized = expect_agreement(dir / "optimized.msh", name + " optimised", c.order);
    EXPECT_LT(optimized.gmsh_negative, raw.gmsh_negative);
  }
}

INSTANTIATE_TEST_SUITE_P(SampleAndCorpus, GmshHighOrderAgreement,
                         ::testing::Values(HighOrderCase{"samples/torus.step", 3}, HighOrderCase{"samples/torus.step", 4},
                                           HighOrderCase{"box_cyl_hole.stp", 3}, HighOrderCase{"box_cyl_hole.stp", 4}),
                         [](const auto& info) {
                           std::string name = fs::path(info.param.cad).stem().string();
                           std::replace_if(name.begin(), name.end(), [](char c) { return !std::isalnum(c); }, '_');
                           return name + "_P" + std::to_string(info.param.order);
                         });

// The same mesh written by Gmsh as binary MSH 2.2 gives the same invalid set as MSH 4.1 ASCII.
TEST(CheckGmsh, BinaryMsh22GivesTheSameVerdict) {
  if (const auto why = skip_reason(); !why.empty()) GTEST_SKIP() << why;
  const std::string cad = kCorpus + "/torus_single_face.stp";
  if (!fs::exists(cad)) GTEST_SKIP() << cad << " absent";
  const fs::path dir = work_dir("formats");
  ASSERT_NO_FATAL_FAILURE(gmsh_p2(cad, dir / "ascii41.msh"));
  ASSERT_NO_FATAL_FAILURE(gmsh_p2(cad, dir / "binary22.msh", "msh22", true));
  int code41 = -1, code22 = -1;
  const auto a = check_report(dir / "ascii41.msh", "", &code41);
  const auto b = check_report(dir / "binary22.msh", "", &code22);
  EXPECT_EQ(b["mesh"]["msh_version"].get<double>(), 2.2);
  EXPECT_TRUE(b["mesh"]["binary"].get<bool>());
  EXPECT_EQ(a["invalid_elements"], b["invalid_elements"]);
  // ASCII keeps ~16 digits of Gmsh's doubles, binary all of them: counts equal, values close.
  for (const char* key : {"certified_valid", "certified_invalid", "undecided", "histogram"})
    EXPECT_EQ(a["quality"][key], b["quality"][key]) << key;
  for (const char* key : {"min_scaled_jacobian", "mean_scaled_jacobian", "min_det_ratio"})
    EXPECT_NEAR(a["quality"][key].get<double>(), b["quality"][key].get<double>(), 1e-9) << key;
  EXPECT_EQ(code41, code22);
}

// --cad on a Gmsh mesh (Gmsh's own entity numbering): boundary nodes lie on the nearest CAD face,
// and on a sphere the curved faces are much closer to the CAD than the straight ones.
TEST(CheckGmsh, NearestFaceFidelityOfGmshSphere) {
  if (const auto why = skip_reason(); !why.empty()) GTEST_SKIP() << why;
  const std::string cad = kCorpus + "/sphere_revolved.step";
  if (!fs::exists(cad)) GTEST_SKIP() << cad << " absent";
  const fs::path dir = work_dir("fidelity");
  ASSERT_NO_FATAL_FAILURE(gmsh_p2(cad, dir / "sphere.msh"));
  int code = -1;
  const auto report = check_report(dir / "sphere.msh", "--cad " + shell_quote(cad) + " --threads 2", &code);
  ASSERT_TRUE(report.contains("geometry")) << report.dump(2);
  const auto& g = report["geometry"];
  EXPECT_LT(g["max_boundary_node_distance_rel"].get<double>(), 1e-6);
  const double curved = g["max_curved_face_deviation_rel"], straight = g["max_straight_face_deviation_rel"];
  EXPECT_GT(straight, 1e-3);  // chord error of a coarse sphere
  EXPECT_LT(curved, 0.25 * straight);
  EXPECT_LT(g["mean_curved_face_deviation_rel"].get<double>(), g["mean_straight_face_deviation_rel"].get<double>());
}

}  // namespace
