// curvemesh-check on hand-made MSH 4.1 files: exit codes (0 valid, 1 invalid, 2 usage,
// 3 unreadable), the JSON report's quality keys (the same as curvemesh's), the linear-mesh path,
// and --plot (SVG checked with Python's xml.etree, PNG via rsvg-convert when present).
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.h"

namespace fs = std::filesystem;
using curvemesh::testing::CommandResult;
using curvemesh::testing::run_command;
using curvemesh::testing::shell_quote;

namespace {

std::string check_binary() { return std::string(CURVEMESH_BINARY_DIR) + "/bin/curvemesh-check"; }

fs::path work_dir(const std::string& name) {
  const fs::path dir = fs::path(CURVEMESH_BINARY_DIR) / "test_check_cli" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

CommandResult check(const std::string& args) { return run_command(shell_quote(check_binary()) + " " + args); }

using Node = std::array<double, 3>;

// The unit corner tet (positive orientation) with straight P2 nodes, in Gmsh / internal order:
// corners 0..3, then edges (0,1) (1,2) (2,0) (3,0) (3,2) (3,1).
std::vector<Node> straight_tet10(const Node& shift = {0, 0, 0}) {
  std::vector<Node> c{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const int edges[6][2] = {{0, 1}, {1, 2}, {2, 0}, {3, 0}, {3, 2}, {3, 1}};
  std::vector<Node> n = c;
  for (const auto& e : edges)
    n.push_back({(c[e[0]][0] + c[e[1]][0]) / 2, (c[e[0]][1] + c[e[1]][1]) / 2, (c[e[0]][2] + c[e[1]][2]) / 2});
  for (auto& p : n)
    for (int k = 0; k < 3; ++k) p[k] += shift[k];
  return n;
}

// MSH 4.1 ASCII with one volume entity holding `tets` elements of `per` nodes (type 11 or 4);
// element e uses nodes [e*per, (e+1)*per).
std::string msh41(const std::vector<Node>& nodes, int per) {
  std::ostringstream s;
  s.precision(17);
  const std::size_t n = nodes.size(), ne = n / per;
  s << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";
  s << "$Entities\n0 0 0 1\n1 -10 -10 -10 10 10 10 0 0\n$EndEntities\n";
  s << "$Nodes\n1 " << n << " 1 " << n << "\n3 1 0 " << n << "\n";
  for (std::size_t i = 1; i <= n; ++i) s << i << "\n";
  for (const auto& p : nodes) s << p[0] << " " << p[1] << " " << p[2] << "\n";
  s << "$EndNodes\n$Elements\n1 " << ne << " 1 " << ne << "\n3 1 " << (per == 10 ? 11 : 4) << " " << ne << "\n";
  for (std::size_t e = 0; e < ne; ++e) {
    s << e + 1;
    for (int k = 0; k < per; ++k) s << " " << e * per + k + 1;
    s << "\n";
  }
  s << "$EndElements\n";
  return s.str();
}

fs::path write(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

// Moving the (0,1) mid-node to (0.1, 0.1, 0.1) makes d x / d xi_1 at corner 0 equal to
// e_1 + 4 (-0.4, 0.1, 0.1): det J(corner 0) = 1 - 1.6 < 0, an exact (certified) inversion.
std::vector<Node> inverted_tet10() {
  auto n = straight_tet10();
  n[4] = {0.1, 0.1, 0.1};
  return n;
}

// A gently curved but valid tet: the (0,1) mid-node bulges out by 0.1.
std::vector<Node> curved_valid_tet10() {
  auto n = straight_tet10();
  n[4] = {0.5, -0.1, 0.0};
  return n;
}

TEST(CheckCli, ExitCodes) {
  const fs::path dir = work_dir("codes");
  const auto valid = write(dir / "valid.msh", msh41(curved_valid_tet10(), 10));
  const auto inverted = write(dir / "inverted.msh", msh41(inverted_tet10(), 10));
  const auto garbage = write(dir / "garbage.msh", "this is not a mesh\n\x01\x02\x03\n");

  auto r = check(shell_quote(valid.string()));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("1 tets: 1 valid, 0 invalid, 0 undecided"), std::string::npos) << r.output;

  r = check(shell_quote(inverted.string()));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("0 valid, 1 invalid"), std::string::npos) << r.output;

  r = check(shell_quote(garbage.string()));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  r = check(shell_quote((dir / "missing.msh").string()));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  r = check("");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = check(shell_quote(valid.string()) + " --no-such-option");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = check(shell_quote(valid.string()) + " --plot " + shell_quote((dir / "hist.txt").string()));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = check(shell_quote(valid.string()) + " --report " + shell_quote((dir / "no_dir" / "r.json").string()));
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_FALSE(fs::exists(dir / "no_dir"));
}

TEST(CheckCli, LinearTetsAreCheckedAsStraight) {
  const fs::path dir = work_dir("linear");
  auto corners = straight_tet10();
  corners.resize(4);
  auto second = straight_tet10({2, 0, 0});
  std::swap(second[1], second[2]);  // negative orientation: an inverted straight tet
  corners.insert(corners.end(), second.begin(), second.begin() + 4);
  const auto file = write(dir / "linear.msh", msh41(corners, 4));
  const auto r = check(shell_quote(file.string()) + " --report " + shell_quote((dir / "r.json").string()));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("straight"), std::string::npos) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(dir / "r.json"));
  EXPECT_EQ(j["mesh"]["order"], 1);
  EXPECT_EQ(j["quality"]["certified_valid"], 1);
  EXPECT_EQ(j["quality"]["certified_invalid"], 1);
  EXPECT_EQ(j["invalid_elements"], nlohmann::json::array({1}));
  EXPECT_DOUBLE_EQ(j["quality"]["histogram"]["(0.9,1]"].get<double>(), 1);
}

// Two tets (one valid curved, one inverted): report keys, histogram and the plot files.
class CheckPlot : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest runs the tests of this fixture in parallel processes.
    dir_ = work_dir(std::string("plot_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    auto nodes = curved_valid_tet10();
    const auto bad = inverted_tet10();
    nodes.insert(nodes.end(), bad.begin(), bad.end());
    mesh_ = write(dir_ / "two.msh", msh41(nodes, 10));
  }
  fs::path dir_, mesh_;
};

TEST_F(CheckPlot, ReportHasTheMainCliQualityKeys) {
  const auto r = check(shell_quote(mesh_.string()) + " -q --report " + shell_quote((dir_ / "r.json").string()));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const auto j = nlohmann::json::parse(std::ifstream(dir_ / "r.json"));
  std::vector<std::string> keys;
  for (const auto& [k, v] : j["quality"].items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"certified_invalid", "certified_valid", "histogram", "mean_scaled_jacobian",
                                            "min_det_ratio", "min_scaled_jacobian", "straight_nonpositive",
                                            "undecided"}));
  EXPECT_EQ(j["quality"]["certified_invalid"], 1);
  EXPECT_EQ(j["quality"]["certified_valid"], 1);
  EXPECT_EQ(j["quality"]["histogram"].size(), 11u);
  EXPECT_EQ(j["quality"]["histogram"]["<=0"], 1);
  EXPECT_LT(j["quality"]["min_scaled_jacobian"].get<double>(), 0);
  EXPECT_FALSE(j.contains("geometry"));
}

TEST_F(CheckPlot, SvgIsWellFormedWithOneBarPerBin) {
  const fs::path svg = dir_ / "hist.svg";
  const auto r = check(shell_quote(mesh_.string()) + " -q --plot " + shell_quote(svg.string()));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  ASSERT_TRUE(fs::exists(svg)) << r.output;
  // Parse with an independent XML parser and report what it sees.
  const std::string script =
      "import sys, xml.etree.ElementTree as E\n"
      "ns = '{http://www.w3.org/2000/svg}'\n"
      "root = E.parse(sys.argv[1]).getroot()\n"
      "assert root.tag == ns + 'svg', root.tag\n"
      "bars = [g for g in root.iter(ns + 'g') if g.get('class') == 'bars'][0]\n"
      "rects = bars.findall(ns + 'rect')\n"
      "texts = [t.text for t in bars.findall(ns + 'text')]\n"
      "print(len(rects), ' '.join(texts), root.find(ns + 'title').text)\n";
  const auto py = run_command("python3 -c " + shell_quote(script) + " " + shell_quote(svg.string()));
  ASSERT_EQ(py.exit_code, 0) << py.output;
  // 11 bars; text pairs (count, label); "<=0" escaped in the file, unescaped by the parser.
  EXPECT_EQ(py.output.rfind("11 1 <=0 0 (0,0.1] ", 0), 0u) << py.output;
  EXPECT_NE(py.output.find("Scaled Jacobian: two.msh"), std::string::npos) << py.output;
}

TEST_F(CheckPlot, PngThroughRsvgConvert) {
  const fs::path png = dir_ / "hist.png";
  const auto r = check(shell_quote(mesh_.string()) + " -q --plot " + shell_quote(png.string()));
  if (run_command("command -v rsvg-convert").exit_code != 0) {
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("librsvg2-bin"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(png));
    return;
  }
  EXPECT_EQ(r.exit_code, 1) << r.output;
  std::ifstream in(png, std::ios::binary);
  std::string head(24, '\0');
  in.read(head.data(), 24);
  ASSERT_TRUE(in.good()) << r.output;
  EXPECT_EQ(head.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(head.substr(12, 4), "IHDR");
  const auto be32 = [&](int at) {
    return (unsigned(static_cast<unsigned char>(head[at])) << 24) | (unsigned(static_cast<unsigned char>(head[at + 1])) << 16) |
           (unsigned(static_cast<unsigned char>(head[at + 2])) << 8) | unsigned(static_cast<unsigned char>(head[at + 3]));
  };
  EXPECT_EQ(be32(16), 760u);  // HistogramSvgOptions defaults
  EXPECT_EQ(be32(20), 420u);
  for (const auto& entry : fs::directory_iterator(dir_))  // no temporaries left next to it
    EXPECT_EQ(entry.path().filename().string().rfind(".hist.png.tmp", 0), std::string::npos);
}

}  // namespace
