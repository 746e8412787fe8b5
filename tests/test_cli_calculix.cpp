// CalculiX (ccx) solves on the .inp curvemesh writes, for every cad-sample and for corpus files
// (rotated parts, several solids, several units). The load case has an exact solution whatever
// the shape: a uniform temperature rise of a body held only against rigid motion (a 3-2-1
// support per connected part) expands it freely, u = alpha dT (x - x_A) + a small rotation, with
// no stress. Quadratic isoparametric tets reproduce that linear field exactly, so ccx must find
// it to round-off at every node and integration point; and ccx's own volume of the curved
// elements must be as close to the CAD's as the straight-sided mesh's, or closer. Skips when ccx
// is missing (scripts/install-deps.sh --test installs calculix-ccx) or the corpus is absent.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.h"
#include "freecad_test_support.h"

namespace curvemesh::testing {
namespace {

struct CcxCase {
  std::string name;     // test name
  std::string path;     // input CAD file
  std::string options;  // curvemesh options
};

std::vector<CcxCase> cases() {
  const std::string samples = CURVEMESH_SAMPLES_DIR, corpus = CURVEMESH_CAD_REAL_DIR;
  const std::string coarse = "--relative-size 0.2";
  std::vector<CcxCase> list;
  for (const char* s : {"bracket", "cylinder_hole", "sphere_in_box", "torus", "two_boxes", "wing_in_box"})
    list.push_back({std::string("sample_") + s, samples + "/" + s + ".step", coarse});
  // box_cyl_hole at its default size: its rotated nodes (1.2246467991473533e-17) once broke ccx.
  list.push_back({"box_cyl_hole_default", corpus + "/box_cyl_hole.stp", ""});
  list.push_back({"cube_6bspline_rotated", corpus + "/cube_6bspline_faces.igs", coarse});
  list.push_back({"cube_cylinder_2solids_m", corpus + "/cube_cylinder_2solids.step", coarse});
  list.push_back({"torus_single_face", corpus + "/torus_single_face.stp", coarse});
  list.push_back({"sphere_revolved", corpus + "/sphere_revolved.step", coarse});
  list.push_back({"tet_cm", corpus + "/tet.step", coarse});
  list.push_back({"naca0012_wing_in_box_m", corpus + "/naca0012_wing_in_box.stp", coarse});
  return list;
}

/// What the test needs of our .inp: node coordinates by id, the element sets of the solids and the
/// nodes of each element.
struct Deck {
  std::map<int, Eigen::Vector3d> nodes;
  std::vector<std::string> solids;
  std::vector<std::vector<int>> elements;
};

Deck read_deck(const std::string& path) {
  Deck deck;
  std::istringstream in(read_text(path));
  std::string line;
  enum { other, nodes, elements } block = other;
  while (std::getline(in, line)) {
    if (line[0] == '*') {
      block = line.rfind("*NODE", 0) == 0 ? nodes : line.rfind("*ELEMENT", 0) == 0 ? elements : other;
      if (block == elements) deck.solids.push_back(line.substr(line.find("ELSET=") + 6));
      continue;
    }
    std::istringstream fields(line);
    char comma;
    if (block == nodes) {
      int id;
      Eigen::Vector3d p;
      fields >> id >> comma >> p(0) >> comma >> p(1) >> comma >> p(2);
      deck.nodes[id] = p;
    } else if (block == elements) {
      int id, node;
      fields >> id;
      deck.elements.emplace_back();
      while (fields >> comma >> node) deck.elements.back().push_back(node);
    }
  }
  return deck;
}

/// The node sets of the connected parts of the mesh (separate solids float apart).
std::vector<std::vector<int>> connected_parts(const Deck& deck) {
  std::map<int, int> parent;
  for (const auto& [id, p] : deck.nodes) parent[id] = id;
  std::function<int(int)> root = [&](int v) { return parent[v] == v ? v : parent[v] = root(parent[v]); };
  for (const auto& element : deck.elements)
    for (int node : element) parent[root(node)] = root(element[0]);
  std::map<int, std::vector<int>> parts;
  for (const auto& [id, p] : deck.nodes) parts[root(id)].push_back(id);
  std::vector<std::vector<int>> list;
  for (auto& [r, nodes] : parts) list.push_back(std::move(nodes));
  return list;
}

/// A 3-2-1 support: node a fixed in x, y, z; node b in two axes, node c in one, chosen so that
/// they stop every rigid rotation (the best conditioned choice) and nothing else.
struct Support {
  int a = 0, b = 0, c = 0;
  int b_axes[2] = {0, 0};
  int c_axis = 0;
};

Eigen::Matrix3d cross_matrix(const Eigen::Vector3d& d) {
  Eigen::Matrix3d m;
  m << 0, -d(2), d(1), d(2), 0, -d(0), -d(1), d(0), 0;
  return m;
}

Support choose_support(const Deck& deck, const std::vector<int>& part) {
  Support s;
  s.a = part.front();
  const Eigen::Vector3d pa = deck.nodes.at(s.a);
  double far = -1;
  for (int id : part)
    if ((deck.nodes.at(id) - pa).norm() > far) far = (deck.nodes.at(id) - pa).norm(), s.b = id;
  const Eigen::Vector3d ab = (deck.nodes.at(s.b) - pa).normalized();
  far = -1;
  for (int id : part) {
    const Eigen::Vector3d d = deck.nodes.at(id) - pa;
    const double off_line = (d - d.dot(ab) * ab).norm();
    if (off_line > far) far = off_line, s.c = id;
  }
  // Rotation omega moves node p by omega x (p - a) = -[p - a]x omega: each fixed axis is a row.
  const Eigen::Matrix3d rb = -cross_matrix(deck.nodes.at(s.b) - pa), rc = -cross_matrix(deck.nodes.at(s.c) - pa);
  double best = -1;
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j)
      for (int k = 0; k < 3; ++k) {
        Eigen::Matrix3d m;
        m << rb.row(i), rb.row(j), rc.row(k);
        if (std::abs(m.determinant()) > best) {
          best = std::abs(m.determinant());
          s.b_axes[0] = i, s.b_axes[1] = j, s.c_axis = k;
        }
      }
  return s;
}

constexpr double kYoung = 1000, kAlpha = 1e-3;  // a temperature rise of 1: strain 1e-3, stress scale 1

std::string job_deck(const Deck& deck, const std::vector<Support>& supports) {
  std::ostringstream job;
  job << "*INCLUDE, INPUT=mesh.inp\n*MATERIAL, NAME=M\n*ELASTIC\n" << kYoung << ", 0.3\n*EXPANSION\n"
      << kAlpha << "\n";
  for (const auto& solid : deck.solids) job << "*SOLID SECTION, ELSET=" << solid << ", MATERIAL=M\n";
  job << "*INITIAL CONDITIONS, TYPE=TEMPERATURE\nNALL, 0.\n*BOUNDARY\n";
  for (const Support& s : supports)
    job << s.a << ", 1, 3\n"
        << s.b << ", " << s.b_axes[0] + 1 << ", " << s.b_axes[0] + 1 << "\n"
        << s.b << ", " << s.b_axes[1] + 1 << ", " << s.b_axes[1] + 1 << "\n"
        << s.c << ", " << s.c_axis + 1 << ", " << s.c_axis + 1 << "\n";
  job << "*STEP\n*STATIC\n*TEMPERATURE\nNALL, 1.\n*NODE PRINT, NSET=NALL\nU\n";
  for (const auto& solid : deck.solids)
    job << "*EL PRINT, ELSET=" << solid << "\nS\n*EL PRINT, ELSET=" << solid << ", TOTALS=ONLY\nEVOL\n";
  job << "*END STEP\n";
  return job.str();
}

/// What ccx printed into the .dat file.
struct Solution {
  std::map<int, Eigen::Vector3d> displacement;
  int stress_points = 0;
  double max_abs_stress = 0;
  double volume = 0;
};

Solution read_dat(const std::string& path) {
  Solution s;
  std::istringstream in(read_text(path));
  std::string line;
  enum { other, displacements, stresses, volume } block = other;
  while (std::getline(in, line)) {
    if (line.find("displacements") != std::string::npos) {
      block = displacements;
    } else if (line.find("stresses") != std::string::npos) {
      block = stresses;
    } else if (line.find("total volume") != std::string::npos) {
      block = volume;
    } else {
      std::istringstream fields(line);
      if (block == displacements) {
        int node;
        Eigen::Vector3d u;
        if (fields >> node >> u(0) >> u(1) >> u(2)) s.displacement[node] = u;
      } else if (block == stresses) {
        int element, point;
        double sigma[6];
        if (fields >> element >> point >> sigma[0] >> sigma[1] >> sigma[2] >> sigma[3] >> sigma[4] >> sigma[5]) {
          ++s.stress_points;
          for (double v : sigma) s.max_abs_stress = std::max(s.max_abs_stress, std::abs(v));
        }
      } else if (block == volume) {
        double v;
        if (fields >> v) {
          s.volume += v;
          block = other;
        }
      }
    }
  }
  return s;
}

class CalculixOnOurInp : public ::testing::TestWithParam<CcxCase> {};

TEST_P(CalculixOnOurInp, FreeThermalExpansionIsExactAndVolumeIsTheCads) {
  const CcxCase& c = GetParam();
  if (!have_program("ccx")) GTEST_SKIP() << "ccx not installed (apt-get install calculix-ccx)";
  if (!std::filesystem::exists(c.path)) GTEST_SKIP() << c.path << " absent";
  const std::string dir = fresh_temp_dir("ccx_" + c.name);
  const auto mesh = run_command(curvemesh_binary() + " " + shell_quote(c.path) + " -o " +
                                shell_quote(dir + "/mesh.inp") + " --report " + shell_quote(dir + "/report.json") +
                                " -q " + c.options);
  ASSERT_EQ(mesh.exit_code, 0) << mesh.output;
  const auto report = nlohmann::json::parse(read_text(dir + "/report.json"));
  const Deck deck = read_deck(dir + "/mesh.inp");
  ASSERT_EQ(static_cast<long>(deck.nodes.size()), report["mesh"]["nodes"].get<long>());
  ASSERT_EQ(static_cast<int>(deck.elements.size()), report["mesh"]["tetrahedra"].get<int>());

  const auto parts = connected_parts(deck);
  std::vector<Support> supports;
  for (const auto& part : parts) supports.push_back(choose_support(deck, part));
  std::ofstream(dir + "/job.inp") << job_deck(deck, supports);
  const auto ccx = run_ccx(dir, "job");
  ASSERT_EQ(ccx.exit_code, 0) << ccx.output;
  EXPECT_EQ(ccx.output.find("*ERROR"), std::string::npos) << ccx.output;
  EXPECT_EQ(lower(ccx.output).find("nonpositive jacobian"), std::string::npos) << ccx.output;
  const Solution solution = read_dat(dir + "/job.dat");

  // Free expansion: no stress at any of the 4 integration points of any C3D10.
  EXPECT_EQ(solution.stress_points, 4 * static_cast<int>(deck.elements.size()));
  EXPECT_LT(solution.max_abs_stress, 1e-6 * kYoung * kAlpha);
  // Every node moves by alpha (x - x_a) plus a rotation, which is orthogonal to x - x_a (ccx
  // prints 7 digits).
  ASSERT_EQ(solution.displacement.size(), deck.nodes.size());
  double worst = 0;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const Eigen::Vector3d pa = deck.nodes.at(supports[k].a);
    for (int id : parts[k]) {
      const Eigen::Vector3d d = deck.nodes.at(id) - pa;
      if (d.squaredNorm() == 0) continue;
      worst = std::max(worst,
                       std::abs((solution.displacement.at(id) - kAlpha * d).dot(d)) / (kAlpha * d.squaredNorm()));
    }
  }
  EXPECT_LT(worst, 1e-5) << "ccx's displacement is not the free expansion (" << parts.size() << " parts)";

  // ccx integrates the curved elements: their volume is the CAD's, closer than the straight mesh.
  const double cad = report["cad"]["volume"].get<double>();
  const double straight = report["mesh"]["linear_volume"].get<double>();
  EXPECT_LT(std::abs(solution.volume - cad), 1e-2 * cad) << "ccx volume " << solution.volume << ", CAD " << cad;
  EXPECT_LE(std::abs(solution.volume - cad), std::abs(straight - cad) + 1e-6 * cad)  // 7 digits printed
      << "ccx volume " << solution.volume << ", straight-sided " << straight << ", CAD " << cad;
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(SamplesAndCorpus, CalculixOnOurInp, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<CcxCase>& info) { return info.param.name; });

}  // namespace
}  // namespace curvemesh::testing
