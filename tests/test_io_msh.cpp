// Gmsh MSH writers and reader: checked with Gmsh's own reader (python3-gmsh), meshio, exact
// round trips, and Gmsh-generated P2 meshes.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/io/msh.h"
#include "io_test_support.h"

namespace fs = std::filesystem;
using namespace curvemesh;
using io::testing::run_python;

namespace {

const char* kGmshCounts = R"(
import sys, gmsh
gmsh.initialize(["-v", "0"])
gmsh.option.setNumber("General.Terminal", 0)
for i, path in enumerate(sys.argv[1:]):
    gmsh.open(path)
    p = "%d:" % i
    tags, coords, _ = gmsh.model.mesh.getNodes()
    print(p + "nodes", len(tags))
    types, etags, enodes = gmsh.model.mesh.getElements()
    for t, e in zip(types, etags):
        print(p + "type%d" % t, len(e))
    print(p + "phys2", len(gmsh.model.getPhysicalGroups(2)))
    print(p + "phys3", len(gmsh.model.getPhysicalGroups(3)))
    for dim, tag in gmsh.model.getPhysicalGroups(2):
        ents = gmsh.model.getEntitiesForPhysicalGroup(dim, tag)
        n = sum(len(gmsh.model.mesh.getElements(dim, e)[1][0]) for e in ents)
        print(p + "group_%s" % gmsh.model.getPhysicalName(dim, tag), n)
    for t in (4, 11):
        if t in types:
            loc, w = gmsh.model.mesh.getIntegrationPoints(t, "Gauss4")
            jac, det, pts = gmsh.model.mesh.getJacobians(t, loc)
            print(p + "mindet", min(det))
gmsh.finalize()
)";

const char* kMeshioCounts = R"(
import sys, meshio
for i, path in enumerate(sys.argv[1:]):
    m = meshio.read(path)
    print("%d:nodes" % i, len(m.points))
    for c in m.cells:
        print("%d:cells_%s" % (i, c.type), len(c.data))
)";

std::map<std::string, double> parse_counts(const std::string& out) {
  std::map<std::string, double> r;
  std::istringstream in(out);
  std::string key;
  double value;
  while (in >> key >> value) r[key] += value;
  return r;
}

int distinct_count(const Tags& t) {
  std::vector<int> v(t.data(), t.data() + t.size());
  std::sort(v.begin(), v.end());
  return static_cast<int>(std::unique(v.begin(), v.end()) - v.begin());
}

void expect_same(const io::VolumeMeshData& a, const io::VolumeMeshData& b) {
  EXPECT_EQ(a.order, b.order);
  ASSERT_EQ(a.nodes.rows(), b.nodes.rows());
  EXPECT_TRUE(a.nodes == b.nodes) << "node coordinates differ";
  EXPECT_TRUE(a.tets == b.tets);
  EXPECT_TRUE(a.tet_region == b.tet_region);
  EXPECT_TRUE(a.triangles == b.triangles);
  EXPECT_TRUE(a.triangle_face == b.triangle_face);
}

// Opens every file with Gmsh (one python run) and checks counts, groups and Jacobians.
void check_with_gmsh(const std::vector<std::string>& paths,
                     const std::vector<const io::VolumeMeshData*>& meshes) {
  const auto r = run_python(kGmshCounts, paths);
  ASSERT_EQ(r.status, 0) << r.output;
  const auto all = parse_counts(r.output);
  for (size_t i = 0; i < paths.size(); ++i) {
    SCOPED_TRACE(paths[i]);
    std::map<std::string, double> c;
    const std::string prefix = std::to_string(i) + ":";
    for (const auto& [k, v] : all)
      if (k.rfind(prefix, 0) == 0) c[k.substr(prefix.size())] = v;
    const io::VolumeMeshData& d = *meshes[i];
    EXPECT_EQ(c["nodes"], d.nodes.rows());
    EXPECT_EQ(c[d.order == 2 ? "type11" : "type4"], d.tets.rows());
    EXPECT_EQ(c[d.order == 2 ? "type9" : "type2"], d.triangles.rows());
    EXPECT_EQ(c["phys2"], distinct_count(d.triangle_face));
    EXPECT_EQ(c["phys3"], distinct_count(d.tet_region));
    for (int f = 1; f <= 7; ++f)
        EXPECT_EQ(c["group_face_" + std::to_string(f)], (d.triangle_face.array() == f).count()) << f;
    EXPECT_GT(c["mindet"], 0.0) << "Gmsh sees an inverted element (node order?)";
  }
}

#define SKIP_WITHOUT_PYTHON_GMSH() \
  if (!io::testing::python_has("gmsh")) GTEST_SKIP() << "python3 gmsh not importable"

struct Variant {
  io::MshVersion version;
  bool binary;
  const char* name;
};
const Variant kVariants[] = {{io::MshVersion::v41, false, "41a"},
                             {io::MshVersion::v41, true, "41b"},
                             {io::MshVersion::v22, false, "22a"},
                             {io::MshVersion::v22, true, "22b"}};

}  // namespace

TEST(IoMsh, Msh41LinearReadByGmsh) {
  const std::string dir = io::testing::temp_dir("msh41_lin");
  SKIP_WITHOUT_PYTHON_GMSH();
  const TetMesh mesh = io::testing::cube_tet_mesh(2);
  io::write_msh41(dir + "/lin.msh", mesh);
  const io::VolumeMeshData d = io::to_volume_mesh_data(mesh);
  check_with_gmsh({dir + "/lin.msh"}, {&d});
  fs::remove_all(dir);
}

TEST(IoMsh, Msh41QuadraticReadByGmsh) {
  const std::string dir = io::testing::temp_dir("msh41_quad");
  SKIP_WITHOUT_PYTHON_GMSH();
  const QuadraticTetMesh mesh = io::testing::cube_quadratic_mesh(2);
  io::write_msh41(dir + "/quad.msh", mesh);
  const io::VolumeMeshData d = io::to_volume_mesh_data(mesh);
  check_with_gmsh({dir + "/quad.msh"}, {&d});
  fs::remove_all(dir);
}

TEST(IoMsh, EveryVariantReadByGmsh) {
  SKIP_WITHOUT_PYTHON_GMSH();
  const std::string dir = io::testing::temp_dir("msh_variants");
  const io::VolumeMeshData meshes[2] = {io::to_volume_mesh_data(io::testing::cube_tet_mesh(2)),
                                        io::to_volume_mesh_data(io::testing::cube_quadratic_mesh(2))};
  std::vector<std::string> paths;
  std::vector<const io::VolumeMeshData*> expected;
  for (const auto& d : meshes)
    for (const Variant& v : kVariants) {
      paths.push_back(dir + "/" + v.name + "_" + std::to_string(d.order) + ".msh");
      io::write_msh(paths.back(), d, {v.version, v.binary});
      expected.push_back(&d);
    }
  check_with_gmsh(paths, expected);
  fs::remove_all(dir);
}

TEST(IoMsh, ReadByMeshio) {
  if (!io::testing::python_has("meshio")) GTEST_SKIP() << "python3 meshio not importable";
  const std::string dir = io::testing::temp_dir("msh_meshio");
  const io::VolumeMeshData d = io::to_volume_mesh_data(io::testing::cube_quadratic_mesh(2));
  std::vector<std::string> paths;
  for (const Variant& v : kVariants) {
    paths.push_back(dir + "/" + v.name + ".msh");
    io::write_msh(paths.back(), d, {v.version, v.binary});
  }
  const auto r = run_python(kMeshioCounts, paths);
  ASSERT_EQ(r.status, 0) << r.output;
  auto c = parse_counts(r.output);
  for (size_t i = 0; i < paths.size(); ++i) {
    SCOPED_TRACE(paths[i]);
    const std::string p = std::to_string(i) + ":";
    EXPECT_EQ(c[p + "nodes"], d.nodes.rows());
    EXPECT_EQ(c[p + "cells_tetra10"], d.tets.rows());
    EXPECT_EQ(c[p + "cells_triangle6"], d.triangles.rows());
  }
  fs::remove_all(dir);
}

TEST(IoMsh, RoundTripsExactly) {
  const std::string dir = io::testing::temp_dir("msh_roundtrip");
  for (int order = 1; order <= 2; ++order) {
    const io::VolumeMeshData d = order == 1 ? io::to_volume_mesh_data(io::testing::cube_tet_mesh(2))
                                            : io::to_volume_mesh_data(io::testing::cube_quadratic_mesh(2));
    for (const Variant& v : kVariants) {
      SCOPED_TRACE(std::string(v.name) + " order " + std::to_string(order));
      const std::string path = dir + "/rt.msh";
      io::write_msh(path, d, {v.version, v.binary});
      const io::MshReadResult r = io::read_msh(path);
      EXPECT_EQ(r.binary, v.binary);
      EXPECT_DOUBLE_EQ(r.version, v.version == io::MshVersion::v41 ? 4.1 : 2.2);
      expect_same(r.mesh, d);
      EXPECT_TRUE(r.triangle_entity == d.triangle_face);
      EXPECT_TRUE(r.tet_physical == d.tet_region);
      EXPECT_EQ(r.physical_names.size(), size_t(distinct_count(d.triangle_face) + distinct_count(d.tet_region)));
      EXPECT_EQ(r.ignored_elements, 0u);
    }
  }
  fs::remove_all(dir);
}

TEST(IoMsh, QuadraticConversionRoundTrip) {
  const std::string dir = io::testing::temp_dir("msh_conv");
  const QuadraticTetMesh q = io::testing::cube_quadratic_mesh(2);
  io::write_msh41(dir + "/q.msh", q);
  const QuadraticTetMesh back = io::to_quadratic_tet_mesh(io::read_msh(dir + "/q.msh").mesh);
  EXPECT_TRUE(back.nodes == q.nodes);
  EXPECT_TRUE(back.tets == q.tets);
  EXPECT_TRUE(back.boundary_triangles == q.boundary_triangles);
  EXPECT_TRUE(back.boundary_face == q.boundary_face);
  ASSERT_EQ(back.node_dim.size(), q.nodes.rows());
  // Nodes of boundary triangles were written in (and read back from) surface blocks.
  for (int f = 0; f < q.boundary_triangles.rows(); ++f)
    for (int k = 0; k < 6; ++k) EXPECT_EQ(back.node_dim(q.boundary_triangles(f, k)), 2);
  EXPECT_THROW(io::to_tet_mesh(io::read_msh(dir + "/q.msh").mesh), Error);
  fs::remove_all(dir);
}

TEST(IoMsh, MalformedFilesGiveInputErrors) {
  const std::string dir = io::testing::temp_dir("msh_bad");
  auto expect_input_error = [](const std::string& path) {
    try {
      io::read_msh(path);
      FAIL() << "no error for " << path;
    } catch (const Error& e) {
      EXPECT_EQ(e.stage(), Stage::io);
      EXPECT_EQ(e.code(), ExitCode::input);
    }
  };
  expect_input_error(dir + "/missing.msh");
  { std::ofstream(dir + "/garbage.msh") << "hello world\n"; }
  expect_input_error(dir + "/garbage.msh");
  io::write_msh41(dir + "/ok.msh", io::testing::cube_tet_mesh(2));
  std::string text;
  {
    std::ifstream in(dir + "/ok.msh");
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  { std::ofstream(dir + "/truncated.msh") << text.substr(0, text.size() / 2); }
  expect_input_error(dir + "/truncated.msh");
  fs::remove_all(dir);
}

// Gmsh's own P2 output (4.1 ASCII by default, with point and curve entities), 2.2 and binary.
TEST(IoMsh, ReadsGmshGeneratedQuadraticSphere) {
  if (std::system("gmsh --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "gmsh not installed";
  const std::string dir = io::testing::temp_dir("msh_gmsh_sphere");
  { std::ofstream(dir + "/s.geo") << "SetFactory(\"OpenCASCADE\");\nSphere(1) = {0, 0, 0, 1};\n"
                                     "Mesh.CharacteristicLengthMax = 0.4;\n"; }
  const std::map<std::string, std::string> runs = {
      {"default", ""}, {"v22", " -format msh22"}, {"bin", " -bin"}};
  std::map<std::string, io::MshReadResult> read;
  for (const auto& [name, flags] : runs) {
    const std::string out = dir + "/" + name + ".msh";
    const std::string cmd = "gmsh " + dir + "/s.geo -3 -order 2" + flags + " -o " + out + " > /dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    read[name] = io::read_msh(out);
  }
  const io::MshReadResult& r = read["default"];
  EXPECT_DOUBLE_EQ(r.version, 4.1);
  const io::VolumeMeshData& m = r.mesh;
  ASSERT_EQ(m.order, 2);
  ASSERT_GT(m.tets.rows(), 50);
  ASSERT_GT(m.triangles.rows(), 20);
  EXPECT_GT(r.ignored_elements, 0u);  // Gmsh also saves the points and 3-node lines
  if (io::testing::python_has("gmsh")) {
    auto c = parse_counts(run_python(kGmshCounts, {dir + "/default.msh"}).output);
    for (const char* k : {"nodes", "type11", "type9"}) c[k] = c[std::string("0:") + k];
    EXPECT_EQ(c["nodes"], m.nodes.rows());
    EXPECT_EQ(c["type11"], m.tets.rows());
    EXPECT_EQ(c["type9"], m.triangles.rows());
  }
  // Node order: each edge node is close to its edge's midpoint (a wrong order would pick the
  // midpoint of another edge); boundary nodes lie on the unit sphere.
  double worst = 0;
  for (int t = 0; t < m.tets.rows(); ++t)
    for (int e = 0; e < 6; ++e) {
      const Eigen::RowVector3d a = m.nodes.row(m.tets(t, kTetEdge[e][0]));
      const Eigen::RowVector3d b = m.nodes.row(m.tets(t, kTetEdge[e][1]));
      const Eigen::RowVector3d mid = m.nodes.row(m.tets(t, 4 + e));
      worst = std::max(worst, (mid - 0.5 * (a + b)).norm() / (b - a).norm());
    }
  EXPECT_LT(worst, 0.2);
  for (int f = 0; f < m.triangles.rows(); ++f)
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(m.nodes.row(m.triangles(f, k)).norm(), 1.0, 1e-6);
  EXPECT_EQ(distinct_count(m.triangle_face), 1);
  // The same mesh through 2.2 and binary 4.1.
  // Gmsh prints ASCII coordinates with 16 significant digits: compare those to 1e-14.
  for (const char* other : {"v22", "bin"}) {
    SCOPED_TRACE(other);
    const io::VolumeMeshData& o = read[other].mesh;
    ASSERT_EQ(o.nodes.rows(), m.nodes.rows());
    EXPECT_LT((o.nodes - m.nodes).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_TRUE(o.tets == m.tets);
    EXPECT_TRUE(o.triangles == m.triangles);
    EXPECT_TRUE(o.triangle_face == m.triangle_face);
  }
  fs::remove_all(dir);
}

// Gmsh's P3 and P4 output: 20/35-node tets and 10/15-node triangles, in Gmsh's node order (the
// internal one); the triangles' nodes lie on the sphere. A file mixing P2 and P3 tets is an input error.
TEST(IoMsh, ReadsGmshGeneratedCubicAndQuarticSpheres) {
  if (std::system("gmsh --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "gmsh not installed";
  const std::string dir = io::testing::temp_dir("msh_gmsh_sphere_p34");
  { std::ofstream(dir + "/s.geo") << "SetFactory(\"OpenCASCADE\");\nSphere(1) = {0, 0, 0, 1};\n"
                                     "Mesh.CharacteristicLengthMax = 0.5;\n"; }
  for (int order : {3, 4}) {
    SCOPED_TRACE(order);
    const std::string out = dir + "/p" + std::to_string(order) + ".msh";
    const std::string cmd = "gmsh " + dir + "/s.geo -3 -order " + std::to_string(order) + " -bin -o " + out + " > /dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const io::MshReadResult r = io::read_msh(out);
    const io::VolumeMeshData& m = r.mesh;
    ASSERT_EQ(m.order, order);
    ASSERT_GT(m.tets.rows(), 20);
    ASSERT_GT(m.triangles.rows(), 20);
    EXPECT_EQ(m.tets.cols(), order == 3 ? 20 : 35);
    EXPECT_EQ(m.triangles.cols(), order == 3 ? 10 : 15);
    for (int f = 0; f < m.triangles.rows(); ++f)
      for (int k = 0; k < m.triangles.cols(); ++k) EXPECT_NEAR(m.nodes.row(m.triangles(f, k)).norm(), 1.0, 1e-6);
    // Node 4 + k (k < order - 1) is on edge (0, 1) at k + 1 / order of the way (Gmsh's order).
    double worst = 0;
    for (int t = 0; t < m.tets.rows(); ++t) {
      const Eigen::RowVector3d a = m.nodes.row(m.tets(t, 0)), b = m.nodes.row(m.tets(t, 1));
      for (int k = 0; k + 1 < order; ++k)
        worst = std::max(worst, (m.nodes.row(m.tets(t, 4 + k)) - (a + (b - a) * (k + 1.0) / order)).norm() / (b - a).norm());
    }
    EXPECT_LT(worst, 0.2);
    if (io::testing::python_has("gmsh")) {
      auto c = parse_counts(run_python(kGmshCounts, {out}).output);
      EXPECT_EQ(c["0:nodes"], m.nodes.rows());
      EXPECT_EQ(c[order == 3 ? "0:type29" : "0:type30"], m.tets.rows());
      EXPECT_EQ(c[order == 3 ? "0:type21" : "0:type23"], m.triangles.rows());
    }
  }
  std::ostringstream mixed;  // one 10-node and one 20-node tet on the same 20 nodes
  mixed << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n20\n";
  for (int i = 1; i <= 20; ++i) mixed << i << " " << i << " " << i * i << " " << i * i * i << "\n";
  mixed << "$EndNodes\n$Elements\n2\n1 11 2 0 1";
  for (int i = 1; i <= 10; ++i) mixed << " " << i;
  mixed << "\n2 29 2 0 1";
  for (int i = 1; i <= 20; ++i) mixed << " " << i;
  mixed << "\n$EndElements\n";
  { std::ofstream(dir + "/mixed.msh") << mixed.str(); }
  try {
    io::read_msh(dir + "/mixed.msh");
    FAIL() << "no error for mixed P2/P3 tets";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::input);
    EXPECT_NE(std::string(e.what()).find("mixes 10-node and 20-node tetrahedra"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// With physical groups, Gmsh saves only the grouped elements; tags come from the groups.
TEST(IoMsh, ReadsGmshPhysicalGroups) {
  if (std::system("gmsh --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "gmsh not installed";
  const std::string dir = io::testing::temp_dir("msh_gmsh_phys");
  { std::ofstream(dir + "/b.geo") << "SetFactory(\"OpenCASCADE\");\nBox(1) = {0, 0, 0, 1, 1, 1};\n"
                                     "Physical Surface(\"wall\", 5) = {1, 2, 3, 4};\n"
                                     "Physical Surface(\"caps\", 6) = {5, 6};\n"
                                     "Physical Volume(\"body\", 9) = {1};\n"
                                     "Mesh.CharacteristicLengthMax = 0.5;\n"; }
  const std::string cmd = "gmsh " + dir + "/b.geo -3 -order 2 -o " + dir + "/b.msh > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const io::MshReadResult r = io::read_msh(dir + "/b.msh");
  EXPECT_EQ(r.ignored_elements, 0u);
  ASSERT_EQ(r.mesh.order, 2);
  ASSERT_GT(r.mesh.tets.rows(), 0);
  EXPECT_TRUE((r.mesh.tet_region.array() == 9).all());
  EXPECT_TRUE((r.mesh.triangle_face.array() == 5 || r.mesh.triangle_face.array() == 6).all());
  EXPECT_GT((r.mesh.triangle_face.array() == 6).count(), 0);
  EXPECT_TRUE(r.tet_entity.minCoeff() == 1 && r.tet_entity.maxCoeff() == 1);
  ASSERT_EQ(r.physical_names.size(), 3u);
  std::map<int, std::string> names;
  for (const auto& p : r.physical_names) names[p.tag] = p.name;
  EXPECT_EQ(names[5], "wall");
  EXPECT_EQ(names[9], "body");
  // Total boundary area of the unit box: 6 (straight faces, so the P2 corners suffice).
  double area = 0;
  for (int f = 0; f < r.mesh.triangles.rows(); ++f) {
    const Eigen::RowVector3d a = r.mesh.nodes.row(r.mesh.triangles(f, 0));
    const Eigen::RowVector3d b = r.mesh.nodes.row(r.mesh.triangles(f, 1));
    const Eigen::RowVector3d c = r.mesh.nodes.row(r.mesh.triangles(f, 2));
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  EXPECT_NEAR(area, 6.0, 1e-9);
  fs::remove_all(dir);
}
