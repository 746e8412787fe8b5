// Round trips through real consumers of our files: FreeCAD 0.20 (Fem.read of .inp and .unv)
// and CalculiX (a linear static analysis on our .inp). Skips when freecadcmd / ccx are missing
// (scripts/install-deps.sh --test installs them).
//
// FreeCAD stores tets in SMESH's order: corners n1..n4, then edges (1,2) (2,3) (3,1) (1,4) (2,4)
// (3,4), with the corners of a valid element turning the OTHER way than Abaqus's:
// ((n2-n1) x (n3-n1)) . (n4-n1) < 0. Evidence: FreeCAD's own C3D10 writer writes SMESH nodes as
// 2,1,3,4,5,7,6,9,8,10 (femtest/data/mesh/tetra10_mesh.inp), and the reference tetra10 of
// femtest/app/test_mesh.py has that negative triple product. The UNV test also writes FreeCAD's
// mesh back with FreeCAD's writer and lets CalculiX check it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <sstream>

#include "curvemesh/io/write_mesh.h"
#include "freecad_test_support.h"
#include "io_test_support.h"

namespace {

using curvemesh::QuadraticTetMesh;
using namespace curvemesh::testing;
using curvemesh::io::testing::cube_quadratic_mesh;
using curvemesh::io::testing::quarter_turned;
using curvemesh::io::testing::temp_dir;

/// SMESH quadratic tet: edge k joins corners kSmeshTetEdge[k] (0-based), node 4+k.
constexpr int kSmeshTetEdge[6][2] = {{0, 1}, {1, 2}, {2, 0}, {0, 3}, {1, 3}, {2, 3}};
/// SMESH quadratic triangle: edge k joins corners (k, k+1 mod 3), node 3+k.

constexpr const char* kDumpScript = R"PY(
import Fem
m = Fem.read(PATH)
print("#CM# COUNT %d %d %d %d" % (m.NodeCount, m.VolumeCount, m.FaceCount, m.GroupCount))
def coords(e):
    out = []
    for n in m.getElementNodes(e):
        p = m.getNodeById(n)
        out.append("%.17g %.17g %.17g" % (p.x, p.y, p.z))
    return " ".join(out)
for v in m.Volumes:
    print("#CM# V %d %d %s" % (v, len(m.getElementNodes(v)), coords(v)))
for f in m.Faces:
    print("#CM# F %d %d %s" % (f, len(m.getElementNodes(f)), coords(f)))
for g in m.Groups:
    print("#CM# G %s %s %s" % (m.getGroupName(g), m.getGroupElementType(g),
                             " ".join(str(e) for e in m.getGroupElements(g))))
if EXPORT:
    m.write(EXPORT)
)PY";

struct FreecadElement {
  int id = 0;
  std::vector<Eigen::RowVector3d> points;
};

struct FreecadMesh {
  int nodes = -1, volumes = -1, faces = -1, groups = -1;
  std::vector<FreecadElement> volume, face;
  std::map<std::string, std::pair<std::string, std::vector<int>>> group;  // name -> (type, ids)
};

FreecadMesh parse_dump(const std::string& output) {
  FreecadMesh m;
  for (const auto& line : tagged_lines(output, "#CM# ")) {
    std::istringstream in(line);
    std::string kind;
    in >> kind;
    if (kind == "COUNT") {
      in >> m.nodes >> m.volumes >> m.faces >> m.groups;
    } else if (kind == "V" || kind == "F") {
      FreecadElement e;
      int n = 0;
      in >> e.id >> n;
      for (int k = 0; k < n; ++k) {
        Eigen::RowVector3d p;
        in >> p(0) >> p(1) >> p(2);
        e.points.push_back(p);
      }
      (kind == "V" ? m.volume : m.face).push_back(e);
    } else if (kind == "G") {
      std::string name, type;
      in >> name >> type;
      auto& g = m.group[name];
      g.first = type;
      int id;
      while (in >> id) g.second.push_back(id);
    }
  }
  return m;
}

FreecadMesh freecad_read(const std::string& dir, const std::string& path, const std::string& export_path = "") {
  const std::string script = "PATH = '" + path + "'\nEXPORT = '" + export_path + "'\n" + kDumpScript;
  const auto run = run_freecad(dir, script);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  return parse_dump(run.output);
}

/// Our node at point p (exact up to print round-off), or -1.
int find_node(const QuadraticTetMesh& mesh, const Eigen::RowVector3d& p) {
  for (Eigen::Index v = 0; v < mesh.nodes.rows(); ++v)
    if ((mesh.nodes.row(v) - p).norm() < 1e-12) return static_cast<int>(v);
  return -1;
}

/// Mid-edge node of every edge of the mesh's tets and triangles (internal order).
std::map<std::pair<int, int>, int> mid_nodes(const QuadraticTetMesh& mesh) {
  std::map<std::pair<int, int>, int> mid;
  for (Eigen::Index t = 0; t < mesh.tets.rows(); ++t)
    for (int e = 0; e < 6; ++e)
      mid[std::minmax(mesh.tets(t, curvemesh::kTetEdge[e][0]), mesh.tets(t, curvemesh::kTetEdge[e][1]))] =
          mesh.tets(t, 4 + e);
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f)
    for (int e = 0; e < 3; ++e)
      mid[std::minmax(mesh.boundary_triangles(f, curvemesh::kTriEdge[e][0]),
                      mesh.boundary_triangles(f, curvemesh::kTriEdge[e][1]))] = mesh.boundary_triangles(f, 3 + e);
  return mid;
}

/// Checks FreeCAD's volumes against `mesh`: 10 nodes each, every tet exactly once, mid nodes on
/// the right SMESH edges, positive volume in SMESH's corner convention (summing to `volume`).
void expect_same_tets(const QuadraticTetMesh& mesh, const FreecadMesh& fc, double volume) {
  ASSERT_EQ(fc.volumes, mesh.tets.rows());
  ASSERT_EQ(static_cast<Eigen::Index>(fc.volume.size()), mesh.tets.rows());
  std::map<std::array<int, 4>, int> tet_of;
  for (Eigen::Index t = 0; t < mesh.tets.rows(); ++t) {
    std::array<int, 4> key = {mesh.tets(t, 0), mesh.tets(t, 1), mesh.tets(t, 2), mesh.tets(t, 3)};
    std::sort(key.begin(), key.end());
    tet_of[key] = static_cast<int>(t);
  }
  const auto mid = mid_nodes(mesh);
  std::vector<int> seen(mesh.tets.rows(), 0);
  double total = 0;
  for (const auto& e : fc.volume) {
    ASSERT_EQ(e.points.size(), 10u) << "FreeCAD volume " << e.id << " is not a 10-node tet";
    int node[10];
    for (int k = 0; k < 10; ++k) {
      node[k] = find_node(mesh, e.points[k]);
      ASSERT_GE(node[k], 0) << "volume " << e.id << " node " << k << " is not one of ours";
    }
    std::array<int, 4> key = {node[0], node[1], node[2], node[3]};
    std::sort(key.begin(), key.end());
    const auto it = tet_of.find(key);
    ASSERT_NE(it, tet_of.end()) << "volume " << e.id << " has corners of no tet of ours";
    ++seen[it->second];
    for (int k = 0; k < 6; ++k)
      EXPECT_EQ(node[4 + k], mid.at(std::minmax(node[kSmeshTetEdge[k][0]], node[kSmeshTetEdge[k][1]])))
          << "volume " << e.id << ": node " << 4 + k << " is not the mid node of its SMESH edge";
    const Eigen::RowVector3d a = e.points[1] - e.points[0], b = e.points[2] - e.points[0],
                             c = e.points[3] - e.points[0];
    const double smesh_volume = -a.cross(b).dot(c) / 6;  // SMESH corners turn the other way
    EXPECT_GT(smesh_volume, 0) << "volume " << e.id << " is inverted in FreeCAD";
    total += smesh_volume;
  }
  for (Eigen::Index t = 0; t < mesh.tets.rows(); ++t) EXPECT_EQ(seen[t], 1) << "tet " << t;
  EXPECT_NEAR(total, volume, 1e-9);
}

TEST(IoReaders, FreecadReadsAbaqusInp) {
  if (!have_program("freecadcmd")) GTEST_SKIP() << "freecadcmd not installed (apt-get install freecad-python3)";
  const auto dir = temp_dir("freecad_inp");
  const QuadraticTetMesh mesh = quarter_turned(cube_quadratic_mesh(2, 0.04));
  const std::string path = dir + "/cube.inp";
  curvemesh::io::write_mesh(path, mesh);
  const FreecadMesh fc = freecad_read(dir, path);
  EXPECT_EQ(fc.nodes, mesh.nodes.rows());
  expect_same_tets(mesh, fc, 1.0);
  std::filesystem::remove_all(dir);
}

TEST(IoReaders, FreecadReadsUnvWithFaceGroups) {
  if (!have_program("freecadcmd")) GTEST_SKIP() << "freecadcmd not installed (apt-get install freecad-python3)";
  const auto dir = temp_dir("freecad_unv");
  const QuadraticTetMesh mesh = quarter_turned(cube_quadratic_mesh(2, 0.04));
  const std::string path = dir + "/cube.unv";
  curvemesh::io::write_mesh(path, mesh);
  const FreecadMesh fc = freecad_read(dir, path, dir + "/freecad_written.inp");
  EXPECT_EQ(fc.nodes, mesh.nodes.rows());
  expect_same_tets(mesh, fc, 1.0);

  // Boundary triangles come in as 6-node faces with ids after the tets, as written.
  ASSERT_EQ(fc.faces, mesh.boundary_triangles.rows());
  std::map<std::array<int, 3>, int> triangle_of;
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f) {
    std::array<int, 3> key = {mesh.boundary_triangles(f, 0), mesh.boundary_triangles(f, 1),
                              mesh.boundary_triangles(f, 2)};
    std::sort(key.begin(), key.end());
    triangle_of[key] = static_cast<int>(f);
  }
  const auto mid = mid_nodes(mesh);
  std::map<int, int> cad_face_of_element;  // FreeCAD face id -> CAD face
  for (const auto& e : fc.face) {
    ASSERT_EQ(e.points.size(), 6u) << "FreeCAD face " << e.id << " is not a 6-node triangle";
    int node[6];
    for (int k = 0; k < 6; ++k) ASSERT_GE(node[k] = find_node(mesh, e.points[k]), 0);
    std::array<int, 3> key = {node[0], node[1], node[2]};
    std::sort(key.begin(), key.end());
    const auto it = triangle_of.find(key);
    ASSERT_NE(it, triangle_of.end()) << "face " << e.id << " has corners of no boundary triangle";
    for (int k = 0; k < 3; ++k) EXPECT_EQ(node[3 + k], mid.at(std::minmax(node[k], node[(k + 1) % 3])));
    cad_face_of_element[e.id] = mesh.boundary_face(it->second);
  }

  // Groups (dataset 2467): one per CAD face with exactly its triangles, one per region.
  std::map<int, int> triangles_per_face, tets_per_region;
  for (Eigen::Index f = 0; f < mesh.boundary_face.size(); ++f) ++triangles_per_face[mesh.boundary_face(f)];
  for (Eigen::Index t = 0; t < mesh.tet_region.size(); ++t) ++tets_per_region[mesh.tet_region(t)];
  EXPECT_EQ(fc.groups, static_cast<int>(triangles_per_face.size() + tets_per_region.size()));
  for (const auto& [face, count] : triangles_per_face) {
    const auto g = fc.group.find("face_" + std::to_string(face));
    ASSERT_NE(g, fc.group.end()) << "no group face_" << face;
    EXPECT_EQ(g->second.first, "Face");
    ASSERT_EQ(static_cast<int>(g->second.second.size()), count) << "face_" << face;
    for (int id : g->second.second) EXPECT_EQ(cad_face_of_element.at(id), face) << "face_" << face;
  }
  std::set<int> volume_ids;
  for (const auto& e : fc.volume) volume_ids.insert(e.id);
  for (const auto& [region, count] : tets_per_region) {
    const auto g = fc.group.find("solid_" + std::to_string(region));
    ASSERT_NE(g, fc.group.end()) << "no group solid_" << region;
    EXPECT_EQ(g->second.first, "Volume");
    EXPECT_EQ(static_cast<int>(g->second.second.size()), count);
    for (int id : g->second.second) EXPECT_TRUE(volume_ids.count(id)) << "solid_" << region << " element " << id;
  }

  // FreeCAD's own CalculiX writer, fed with what FreeCAD read: ccx must accept every element.
  if (have_program("ccx")) {
    std::ofstream(dir + "/fc_job.inp") << "*INCLUDE, INPUT=freecad_written.inp\n"
                                          "*MATERIAL, NAME=STEEL\n*ELASTIC\n210000, 0.3\n"
                                          "*SOLID SECTION, ELSET=Eall, MATERIAL=STEEL\n"
                                          "*BOUNDARY\n1, 1, 3\n3, 1, 3\n7, 1, 3\n"  // cube corners
                                          "*STEP\n*STATIC\n*CLOAD\n27, 3, -100.\n"
                                          "*NODE FILE\nU\n*END STEP\n";
    const auto ccx = run_ccx(dir, "fc_job");
    EXPECT_EQ(lower(ccx.output).find("nonpositive jacobian"), std::string::npos) << ccx.output;
    EXPECT_EQ(ccx.output.find("*ERROR"), std::string::npos) << ccx.output;
    EXPECT_TRUE(std::filesystem::exists(dir + "/fc_job.frd"));
  }
  std::filesystem::remove_all(dir);
}

TEST(IoReaders, CalculixStaticAnalysisOnAbaqusInp) {
  if (!have_program("ccx")) GTEST_SKIP() << "ccx not installed (apt-get install calculix-ccx)";
  const auto dir = temp_dir("ccx_static");
  const QuadraticTetMesh mesh = cube_quadratic_mesh(2, 0.04);
  curvemesh::io::write_mesh(dir + "/cube.inp", mesh);
  // Unit cube, face_1 (x = 0) clamped through its NSET, pressure p on face_2 (x = 1) through its
  // element-based *SURFACE: a compressed bar, u_x(x = 1) ~ -p L / E.
  const double young = 210000, pressure = 10;
  std::ofstream(dir + "/job.inp") << "*INCLUDE, INPUT=cube.inp\n"
                                     "*MATERIAL, NAME=STEEL\n*ELASTIC\n"
                                  << young << ", 0.3\n"
                                  << "*SOLID SECTION, ELSET=solid_1, MATERIAL=STEEL\n"
                                     "*SOLID SECTION, ELSET=solid_2, MATERIAL=STEEL\n"
                                     "*BOUNDARY\nface_1, 1, 3\n"
                                     "*STEP\n*STATIC\n*DSLOAD\nface_2, P, "
                                  << pressure
                                  << "\n*NODE FILE\nU\n*NODE PRINT, NSET=face_2\nU\n*END STEP\n";
  const auto ccx = run_ccx(dir, "job");
  ASSERT_EQ(ccx.exit_code, 0) << ccx.output;
  EXPECT_EQ(lower(ccx.output).find("nonpositive jacobian"), std::string::npos) << ccx.output;
  EXPECT_EQ(ccx.output.find("*ERROR"), std::string::npos) << ccx.output;
  ASSERT_TRUE(std::filesystem::exists(dir + "/job.frd"));
  ASSERT_TRUE(std::filesystem::exists(dir + "/job.dat"));

  const auto u = read_ccx_displacements(dir + "/job.dat");
  std::set<int> face2_nodes;
  for (Eigen::Index f = 0; f < mesh.boundary_triangles.rows(); ++f)
    if (mesh.boundary_face(f) == 2)
      for (int k = 0; k < 6; ++k) face2_nodes.insert(mesh.boundary_triangles(f, k) + 1);
  ASSERT_EQ(u.size(), face2_nodes.size());
  double mean_ux = 0;
  for (const auto& d : u) {
    EXPECT_TRUE(face2_nodes.count(d.node)) << d.node;
    for (double c : d.u) EXPECT_TRUE(std::isfinite(c));
    mean_ux += d.u[0] / static_cast<double>(u.size());
  }
  const double expected = -pressure * 1.0 / young;
  EXPECT_LT(mean_ux, 0.8 * expected);  // compressed, and about as much as a free bar
  EXPECT_GT(mean_ux, 1.2 * expected);
  std::filesystem::remove_all(dir);
}

// The oracle above can fail: one tet turned inside out (corners 1 and 2 swapped, with its mid
// nodes) must make ccx report a nonpositive Jacobian.
TEST(IoReaders, CalculixRejectsAnInvertedTet) {
  if (!have_program("ccx")) GTEST_SKIP() << "ccx not installed (apt-get install calculix-ccx)";
  const auto dir = temp_dir("ccx_inverted");
  QuadraticTetMesh mesh = cube_quadratic_mesh(2, 0.04);
  const Eigen::Matrix<int, 1, 10> t = mesh.tets.row(5);
  mesh.tets.row(5) << t(0), t(2), t(1), t(3), t(6), t(5), t(4), t(7), t(9), t(8);
  curvemesh::io::write_mesh(dir + "/cube.inp", mesh);
  std::ofstream(dir + "/job.inp") << "*INCLUDE, INPUT=cube.inp\n*MATERIAL, NAME=STEEL\n*ELASTIC\n210000, 0.3\n"
                                     "*SOLID SECTION, ELSET=solid_1, MATERIAL=STEEL\n"
                                     "*SOLID SECTION, ELSET=solid_2, MATERIAL=STEEL\n"
                                     "*BOUNDARY\nface_1, 1, 3\n*STEP\n*STATIC\n*DSLOAD\nface_2, P, 10\n"
                                     "*NODE FILE\nU\n*END STEP\n";
  const auto ccx = run_ccx(dir, "job");
  EXPECT_NE(lower(ccx.output).find("nonpositive jacobian"), std::string::npos) << ccx.output;
  std::filesystem::remove_all(dir);
}

}  // namespace
