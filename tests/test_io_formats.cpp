// VTU, Abaqus, UNV and Medit writers (+ Medit reader) and the write_mesh dispatch, checked with
// real readers: meshio (vtu, inp, mesh) and Gmsh (unv).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "curvemesh/core/error.h"
#include "curvemesh/io/formats.h"
#include "curvemesh/io/node_ordering.h"
#include "curvemesh/io/write_mesh.h"
#include "io_test_support.h"

namespace fs = std::filesystem;
using namespace curvemesh;
using io::testing::run_python;

namespace {

std::map<std::string, double> parse_counts(const std::string& out) {
  std::map<std::string, double> r;
  std::istringstream in(out);
  std::string key;
  double value;
  while (in >> key >> value) r[key] += value;
  return r;
}

// meshio: counts per cell type, sums of cell data, and for every tetra/tetra10 the corner
// orientation (VTK corner order = ours) and, for tetra10, the distance of each VTK edge node
// (edges 01 12 20 03 13 23) to its edge's straight midpoint relative to the edge length.
const char* kMeshioCheck = R"(
import sys, meshio, numpy as np
m = meshio.read(sys.argv[1])
p = m.points
print("nodes", len(p))
edges = [(0,1),(1,2),(2,0),(0,3),(1,3),(2,3)]
for i, c in enumerate(m.cells):
    print("cells_" + c.type, len(c.data))
    if c.type in ("tetra", "tetra10"):
        t = c.data
        a, b, cc, d = (p[t[:, k]] for k in range(4))
        vol = np.einsum("ij,ij->i", np.cross(b - a, cc - a), d - a)
        print("min_volume", vol.min())
        if c.type == "tetra10":
            worst = 0.0
            for e, (u, v) in enumerate(edges):
                mid = 0.5 * (p[t[:, u]] + p[t[:, v]])
                rel = np.linalg.norm(p[t[:, 4 + e]] - mid, axis=1) / np.linalg.norm(p[t[:, v]] - p[t[:, u]], axis=1)
                worst = max(worst, rel.max())
            print("worst_mid", worst)
    for name, data in m.cell_data.items():
        print("sum_%s_%s" % (name, c.type), int(np.sum(data[i])))
)";

const char* kGmshUnvCheck = R"(
import sys, gmsh
gmsh.initialize(["-v", "0"])
gmsh.option.setNumber("General.Terminal", 0)
gmsh.open(sys.argv[1])
tags, coords, _ = gmsh.model.mesh.getNodes()
print("nodes", len(tags))
types, etags, enodes = gmsh.model.mesh.getElements()
for t, e in zip(types, etags):
    print("type%d" % t, len(e))
for t in (4, 11):
    if t in types:
        loc, w = gmsh.model.mesh.getIntegrationPoints(t, "Gauss4")
        jac, det, pts = gmsh.model.mesh.getJacobians(t, loc)
        print("mindet", min(det))
gmsh.finalize()
)";

io::VolumeMeshData quadratic() { return io::to_volume_mesh_data(io::testing::cube_quadratic_mesh(2)); }
io::VolumeMeshData linear() { return io::to_volume_mesh_data(io::testing::cube_tet_mesh(2)); }

long sum_where(const Tags& tags) { return tags.sum(); }

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(IoFormats, VtuReadByMeshioWithPositiveQuadraticTets) {
  if (!io::testing::python_has("meshio")) GTEST_SKIP() << "python3 meshio not importable";
  const std::string dir = io::testing::temp_dir("vtu");
  for (const io::VolumeMeshData& d : {quadratic(), linear()}) {
    SCOPED_TRACE(d.order);
    const std::string path = dir + "/m" + std::to_string(d.order) + ".vtu";
    io::write_vtu(path, d);
    const auto r = run_python(kMeshioCheck, {path});
    ASSERT_EQ(r.status, 0) << r.output;
    auto c = parse_counts(r.output);
    const std::string tet = d.order == 2 ? "tetra10" : "tetra", tri = d.order == 2 ? "triangle6" : "triangle";
    EXPECT_EQ(c["nodes"], d.nodes.rows());
    EXPECT_EQ(c["cells_" + tet], d.tets.rows());
    EXPECT_EQ(c["cells_" + tri], d.triangles.rows());
    EXPECT_GT(c["min_volume"], 0.0);
    EXPECT_EQ(c["sum_region_" + tet], sum_where(d.tet_region));
    EXPECT_EQ(c["sum_cad_face_" + tri], sum_where(d.triangle_face));
    EXPECT_EQ(c["sum_cad_face_" + tet], 0);
    if (d.order == 2) {
      EXPECT_LT(c["worst_mid"], 0.2) << "VTK edge nodes not on their edges";
    }
  }
  fs::remove_all(dir);
}

TEST(IoFormats, AbaqusReadByMeshioAndSurfacesMatchTriangles) {
  const std::string dir = io::testing::temp_dir("inp");
  const io::VolumeMeshData d = quadratic();
  const std::string path = dir + "/m.inp";
  io::write_abaqus(path, d);
  if (io::testing::python_has("meshio")) {
    const auto r = run_python(kMeshioCheck, {path});
    ASSERT_EQ(r.status, 0) << r.output;
    auto c = parse_counts(r.output);
    EXPECT_EQ(c["nodes"], d.nodes.rows());
    EXPECT_EQ(c["cells_tetra10"], d.tets.rows());
    EXPECT_GT(c["min_volume"], 0.0);
    EXPECT_LT(c["worst_mid"], 0.2) << "C3D10 edge nodes not on their edges";
  }
  // Parse the element-based surfaces back: each (element, S<k>) must be exactly one boundary
  // triangle of that CAD face, and every triangle must be listed once.
  std::map<std::string, std::vector<int>> elsets;
  std::map<int, std::vector<std::pair<std::string, int>>> surfaces;  // face -> (elset, label)
  std::istringstream in(slurp(path));
  std::string line, current_elset;
  int current_surface = 0;
  while (std::getline(in, line)) {
    if (line.rfind("*ELSET, ELSET=", 0) == 0) {
      current_elset = line.substr(14);
      current_surface = 0;
    } else if (line.rfind("*SURFACE, NAME=face_", 0) == 0) {
      current_surface = std::stoi(line.substr(20));
      current_elset.clear();
    } else if (line[0] == '*') {
      current_elset.clear();
      current_surface = 0;
    } else if (!current_elset.empty()) {
      std::istringstream ids(line);
      std::string id;
      while (std::getline(ids, id, ',')) elsets[current_elset].push_back(std::stoi(id));
    } else if (current_surface) {
      const auto comma = line.find(',');
      surfaces[current_surface].push_back({line.substr(0, comma), std::stoi(line.substr(line.find('S', comma) + 1))});
    }
  }
  std::multiset<std::pair<int, std::array<int, 3>>> listed, expected;
  for (const auto& [face, entries] : surfaces)
    for (const auto& [elset, label] : entries)
      for (int e : elsets.at(elset)) {
        std::array<int, 3> tri;
        for (int k = 0; k < 3; ++k) tri[k] = d.tets(e - 1, io::kAbaqusTetFace[label - 1][k]);
        std::sort(tri.begin(), tri.end());
        listed.insert({face, tri});
      }
  for (int f = 0; f < d.triangles.rows(); ++f) {
    std::array<int, 3> tri = {d.triangles(f, 0), d.triangles(f, 1), d.triangles(f, 2)};
    std::sort(tri.begin(), tri.end());
    expected.insert({d.triangle_face(f), tri});
  }
  EXPECT_EQ(listed, expected);
  EXPECT_EQ(surfaces.size(), 7u);
  fs::remove_all(dir);
}

TEST(IoFormats, AbaqusRejectsTriangleWithoutTet) {
  const std::string dir = io::testing::temp_dir("inp_bad");
  io::VolumeMeshData d = linear();
  // Corners 0 and 1 of the grid with the opposite corner: not a face of any tet.
  d.triangles.row(0) << 0, 1, static_cast<int>(d.nodes.rows()) - 1;
  EXPECT_THROW(io::write_abaqus(dir + "/m.inp", d), Error);
  EXPECT_FALSE(fs::exists(dir + "/m.inp"));
  fs::remove_all(dir);
}

TEST(IoFormats, UnvReadByGmsh) {
  if (!io::testing::python_has("gmsh")) GTEST_SKIP() << "python3 gmsh not importable";
  const std::string dir = io::testing::temp_dir("unv");
  for (const io::VolumeMeshData& d : {quadratic(), linear()}) {
    SCOPED_TRACE(d.order);
    const std::string path = dir + "/m" + std::to_string(d.order) + ".unv";
    io::write_unv(path, d);
    const auto r = run_python(kGmshUnvCheck, {path});
    ASSERT_EQ(r.status, 0) << r.output;
    auto c = parse_counts(r.output);
    EXPECT_EQ(c["nodes"], d.nodes.rows());
    EXPECT_EQ(c[d.order == 2 ? "type11" : "type4"], d.tets.rows());
    EXPECT_EQ(c[d.order == 2 ? "type9" : "type2"], d.triangles.rows());
    EXPECT_GT(c["mindet"], 0.0) << "Gmsh sees an inverted element (UNV node order?)";
  }
  // Groups: one per CAD face with exactly its triangles.
  const std::string text = slurp(dir + "/m2.unv");
  const io::VolumeMeshData d = quadratic();
  for (int f = 1; f <= 7; ++f) {
    const auto at = text.find("\nface_" + std::to_string(f) + "\n");
    ASSERT_NE(at, std::string::npos) << f;
    const auto line_start = text.rfind('\n', at - 1) + 1;
    std::istringstream header(text.substr(line_start, at - line_start));
    long v, count = 0;
    for (int k = 0; k < 8 && header >> v; ++k) count = v;
    EXPECT_EQ(count, (d.triangle_face.array() == f).count()) << f;
  }
  fs::remove_all(dir);
}

TEST(IoFormats, MeditLinearReadByMeshioAndRoundTrip) {
  const std::string dir = io::testing::temp_dir("medit_lin");
  const io::VolumeMeshData d = linear();
  io::write_medit(dir + "/m.mesh", d);
  if (io::testing::python_has("meshio")) {
    const auto r = run_python(kMeshioCheck, {dir + "/m.mesh"});
    ASSERT_EQ(r.status, 0) << r.output;
    auto c = parse_counts(r.output);
    EXPECT_EQ(c["nodes"], d.nodes.rows());
    EXPECT_EQ(c["cells_tetra"], d.tets.rows());
    EXPECT_EQ(c["cells_triangle"], d.triangles.rows());
    EXPECT_GT(c["min_volume"], 0.0);
    EXPECT_EQ(c["sum_medit:ref_triangle"], sum_where(d.triangle_face));
  }
  const io::VolumeMeshData back = io::read_medit(dir + "/m.mesh");
  EXPECT_EQ(back.order, 1);
  EXPECT_TRUE(back.nodes == d.nodes);
  EXPECT_TRUE(back.tets == d.tets);
  EXPECT_TRUE(back.triangles == d.triangles);
  EXPECT_TRUE(back.tet_region == d.tet_region);
  EXPECT_TRUE(back.triangle_face == d.triangle_face);
  fs::remove_all(dir);
}

TEST(IoFormats, MeditQuadraticRoundTripAndHeader) {
  const std::string dir = io::testing::temp_dir("medit_p2");
  const io::VolumeMeshData d = quadratic();
  io::write_medit(dir + "/m.mesh", d);
  const std::string text = slurp(dir + "/m.mesh");
  EXPECT_NE(text.find("Order 2\n"), std::string::npos);
  const int corners = static_cast<int>(io::testing::cube_tet_mesh(2).vertices.rows());
  EXPECT_NE(text.find("NumberOfP1Dofs " + std::to_string(corners) + "\n"), std::string::npos);
  const io::VolumeMeshData back = io::read_medit(dir + "/m.mesh");
  EXPECT_EQ(back.order, 2);
  EXPECT_TRUE(back.nodes == d.nodes);
  EXPECT_TRUE(back.tets == d.tets);
  EXPECT_TRUE(back.triangles == d.triangles);
  EXPECT_TRUE(back.tet_region == d.tet_region);
  EXPECT_TRUE(back.triangle_face == d.triangle_face);

  // A file declaring another node order (here Gmsh's) through TetrahedraP2Ordering.
  std::ostringstream gm;
  gm << "MeshVersionFormatted 2\nDimension 3\nVertices\n" << d.nodes.rows() << "\n";
  for (int v = 0; v < d.nodes.rows(); ++v) gm << d.nodes(v, 0) << ' ' << d.nodes(v, 1) << ' ' << d.nodes(v, 2) << " 0\n";
  gm << "TetrahedraP2Ordering\n10\n2 0 0 0\n0 2 0 0\n0 0 2 0\n0 0 0 2\n1 1 0 0\n0 1 1 0\n1 0 1 0\n"
        "1 0 0 1\n0 0 1 1\n0 1 0 1\nTetrahedraP2\n" << d.tets.rows() << "\n";
  for (int t = 0; t < d.tets.rows(); ++t) {
    for (int k = 0; k < 10; ++k) gm << d.tets(t, k) + 1 << ' ';
    gm << d.tet_region(t) << "\n";
  }
  gm << "End\n";
  { std::ofstream(dir + "/gmsh_order.mesh") << gm.str(); }
  const io::VolumeMeshData reordered = io::read_medit(dir + "/gmsh_order.mesh");
  EXPECT_TRUE(reordered.tets == d.tets);
  fs::remove_all(dir);
}

TEST(IoFormats, MeditRenumbersWhenCornersAreNotFirst) {
  const std::string dir = io::testing::temp_dir("medit_renum");
  io::VolumeMeshData d = quadratic();
  // Reverse the node numbering so mid-edge nodes come first.
  const int n = static_cast<int>(d.nodes.rows());
  io::VolumeMeshData r = d;
  for (int v = 0; v < n; ++v) r.nodes.row(n - 1 - v) = d.nodes.row(v);
  r.tets = (n - 1) - d.tets.array();
  r.triangles = (n - 1) - d.triangles.array();
  io::write_medit(dir + "/m.mesh", r);
  const io::VolumeMeshData back = io::read_medit(dir + "/m.mesh");
  ASSERT_EQ(back.tets.rows(), r.tets.rows());
  for (int t = 0; t < r.tets.rows(); ++t)
    for (int k = 0; k < 10; ++k) ASSERT_TRUE(back.nodes.row(back.tets(t, k)) == r.nodes.row(r.tets(t, k)));
  const int corners = static_cast<int>(io::testing::cube_tet_mesh(2).vertices.rows());
  EXPECT_LT(back.tets.leftCols(4).maxCoeff(), corners);
  fs::remove_all(dir);
}

TEST(IoFormats, WriteMeshDispatchesByExtension) {
  const std::string dir = io::testing::temp_dir("dispatch");
  const QuadraticTetMesh q = io::testing::cube_quadratic_mesh(2);
  const auto exts = io::supported_extensions();
  EXPECT_EQ(exts, (std::vector<std::string>{".msh", ".vtu", ".inp", ".unv", ".mesh"}));
  for (const auto& ext : exts) {
    io::write_mesh(dir + "/m" + ext, q);
    EXPECT_GT(fs::file_size(dir + "/m" + ext), 1000u) << ext;
  }
  EXPECT_EQ(slurp(dir + "/m.msh").substr(0, 20), "$MeshFormat\n4.1 0 8\n");
  EXPECT_EQ(slurp(dir + "/m.vtu").substr(0, 5), "<?xml");
  EXPECT_EQ(slurp(dir + "/m.inp").substr(0, 8), "*HEADING");
  EXPECT_EQ(slurp(dir + "/m.unv").substr(0, 12), "    -1\n  241");
  EXPECT_EQ(slurp(dir + "/m.mesh").substr(0, 22), "MeshVersionFormatted 2");
  io::WriteOptions v22;
  v22.msh = {io::MshVersion::v22, true};
  io::write_mesh(dir + "/UPPER.MSH", q, v22);
  EXPECT_EQ(slurp(dir + "/UPPER.MSH").substr(0, 20), "$MeshFormat\n2.2 1 8\n");
  io::write_mesh(dir + "/lin.inp", io::testing::cube_tet_mesh(2));
  EXPECT_NE(slurp(dir + "/lin.inp").find("TYPE=C3D4"), std::string::npos);
  for (const std::string bad : {"/m.stl", "/m", "/m.msh.bak"}) {
    try {
      io::write_mesh(dir + bad, q);
      FAIL() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.stage(), Stage::io);
      EXPECT_EQ(e.code(), ExitCode::usage);
    }
    EXPECT_FALSE(fs::exists(dir + bad));
  }
  for (const auto& ext : exts) {
    const std::string path = dir + "/missing/m" + ext;
    try {
      io::write_mesh(path, q);
      FAIL() << ext;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::input) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("cannot write " + path, 0), 0u) << e.what();
    }
    EXPECT_FALSE(fs::exists(path));
  }
  fs::remove_all(dir);
}
